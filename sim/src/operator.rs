//! Scripted operator messages: some are sent when the simulated clock reaches their time,
//! others answer the robot when it asks on their topic. An entry with `one_of` says one of its
//! answers, drawn with the run's seed.

use interfaces::OperatorMessage;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::scenario::{AnswerSpec, OperatorSpec, OperatorWhen};

/// Mixed into the run's seed for the draw of `one_of` answers, so it does not share a stream
/// with the placements or the errors.
const ANSWER_STREAM: u64 = 0xA5_5E12_0A1D;

/// The scenario's `[[operator]]` entries and which have been sent.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorScript {
    entries: Vec<OperatorSpec>,
    sent: Vec<bool>,
}

impl OperatorScript {
    /// A script of the entries; an entry with `one_of` says the answer drawn with `seed`.
    pub fn new(entries: &[OperatorSpec], seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ ANSWER_STREAM);
        let entries = entries
            .iter()
            .map(|e| {
                let mut e = e.clone();
                if !e.one_of.is_empty() {
                    e.text = e.one_of[rng.random_range(0..e.one_of.len())].clone();
                }
                e
            })
            .collect::<Vec<_>>();
        OperatorScript {
            sent: vec![false; entries.len()],
            entries,
        }
    }

    /// True when some entry on the answer's topic says its text in this run.
    pub fn says(&self, answer: &AnswerSpec) -> bool {
        self.entries
            .iter()
            .any(|e| e.topic == answer.topic && e.text == answer.text)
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
            one_of: Vec::new(),
            when,
        }
    }

    #[test]
    fn one_of_draws_an_answer_per_seed_and_every_answer_occurs() {
        let door = OperatorSpec {
            text: String::new(),
            one_of: vec!["east".into(), "north".into()],
            ..entry("door", "", OperatorWhen::Asked)
        };
        let mut counts = [0usize; 2];
        for seed in 0..200 {
            let mut script = OperatorScript::new(std::slice::from_ref(&door), seed);
            let again = OperatorScript::new(std::slice::from_ref(&door), seed);
            let text = script.answer("door").unwrap().text;
            assert_eq!(
                again.entries[0].text, text,
                "the same seed, the same answer"
            );
            let k = door.one_of.iter().position(|a| *a == text).unwrap();
            counts[k] += 1;
            let answer = |t: &str| AnswerSpec {
                topic: "door".into(),
                text: t.into(),
            };
            assert!(script.says(&answer(&text)));
            assert!(!script.says(&answer(&door.one_of[1 - k])));
        }
        assert!(
            counts.iter().all(|&c| c > 70),
            "both answers drawn about evenly: {counts:?}"
        );
    }

    #[test]
    fn timed_messages_are_due_once_and_questions_get_answers_in_order() {
        let mut script = OperatorScript::new(
            &[
                entry("start", "go", OperatorWhen::At { time_s: 2.0 }),
                entry("door", "left", OperatorWhen::Asked),
                entry("door", "then right", OperatorWhen::Asked),
            ],
            7,
        );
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
