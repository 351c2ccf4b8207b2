//! Scripted operator messages: some are sent when the simulated clock reaches their time,
//! others answer the robot when it asks on their topic.

use interfaces::OperatorMessage;

use crate::scenario::{OperatorSpec, OperatorWhen};

/// The scenario's `[[operator]]` entries and which have been sent.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorScript {
    entries: Vec<OperatorSpec>,
    sent: Vec<bool>,
}

impl OperatorScript {
    /// A script of the entries.
    pub fn new(entries: &[OperatorSpec]) -> Self {
        OperatorScript {
            entries: entries.to_vec(),
            sent: vec![false; entries.len()],
        }
    }

    /// Timed messages due at `now_s` that were not sent yet, as `(topic, message)`; marks them sent.
    pub fn due(&mut self, now_s: f64) -> Vec<(String, OperatorMessage)> {
        let mut out = Vec::new();
        for (e, sent) in self.entries.iter().zip(self.sent.iter_mut()) {
            if let OperatorWhen::At { time_s } = e.when
                && !*sent
                && time_s <= now_s
            {
                *sent = true;
                out.push((
                    e.topic.clone(),
                    OperatorMessage {
                        from: e.from.clone(),
                        text: e.text.clone(),
                    },
                ));
            }
        }
        out
    }

    /// The answer to a question on `topic`: the next unsent `asked` entry, or the last one again.
    pub fn answer(&mut self, topic: &str) -> Option<OperatorMessage> {
        let idx: Vec<usize> = (0..self.entries.len())
            .filter(|i| {
                self.entries[*i].topic == topic && self.entries[*i].when == OperatorWhen::Asked
            })
            .collect();
        let pick = idx
            .iter()
            .copied()
            .find(|i| !self.sent[*i])
            .or_else(|| idx.last().copied())?;
        self.sent[pick] = true;
        let e = &self.entries[pick];
        Some(OperatorMessage {
            from: e.from.clone(),
            text: e.text.clone(),
        })
    }

    /// Topics the robot can ask on.
    pub fn asked_topics(&self) -> Vec<String> {
        let mut t: Vec<String> = self
            .entries
            .iter()
            .filter(|e| e.when == OperatorWhen::Asked)
            .map(|e| e.topic.clone())
            .collect();
        t.sort();
        t.dedup();
        t
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn entry(topic: &str, text: &str, when: OperatorWhen) -> OperatorSpec {
        OperatorSpec {
            topic: topic.into(),
            from: "referee".into(),
            text: text.into(),
            when,
        }
    }

    #[test]
    fn timed_messages_are_due_once_and_questions_get_answers_in_order() {
        let mut script = OperatorScript::new(&[
            entry("start", "go", OperatorWhen::At { time_s: 2.0 }),
            entry("door", "left", OperatorWhen::Asked),
            entry("door", "then right", OperatorWhen::Asked),
        ]);
        assert!(script.due(1.0).is_empty());
        let due = script.due(2.5);
        assert_eq!(due.len(), 1);
        assert_eq!((due[0].0.as_str(), due[0].1.text.as_str()), ("start", "go"));
        assert!(script.due(3.0).is_empty(), "sent once");
        assert_eq!(script.asked_topics(), vec!["door".to_owned()]);
        assert_eq!(script.answer("door").unwrap().text, "left");
        assert_eq!(script.answer("door").unwrap().text, "then right");
        assert_eq!(
            script.answer("door").unwrap().text,
            "then right",
            "the last answer repeats"
        );
        assert!(
            script.answer("start").is_none(),
            "timed topics are not answered"
        );
    }
}
