//! `mantis monitor --plain`: one line per event, for scripts and logs.
//!
//! The format is stable (additions only). Each line starts with a word naming the event,
//! followed by `name=value` fields; strings are JSON strings (quoted, escaped), numbers plain:
//!
//! ```text
//! alive
//! structure run=17 tree="Count" nodes=8
//! node uid=1 parent=0 kind="control" id="Sequence" path="Count/Sequence"
//! transition run=17 seq=0 t=0.000000 uid=0 IDLE->RUNNING path="Count"
//! transition run=17 seq=9 t=0.015000 uid=3 RUNNING->FAILURE path="Count/Grasp" reason="Count/Grasp failed: ..."
//! gap run=17 lost=3
//! state run=17 seq=42 t=1.200000 nodes=8
//! status uid=0 RUNNING path="Count"
//! blackboard run=17 seq=0 t=0.000000 scope="/" key="n" value=0
//! blackboard run=17 seq=1 t=0.100000 scope="/" key="image" value=[0,0,1,... bytes=860160
//! call key="mantis/cosero/planner/grasp" latency_ms=12.412 ok
//! call key="mantis/cosero/planner/grasp" latency_ms=2000.051 error="..."
//! scene frame=41 objects=3 plane=true
//! plan chosen="side" candidates=48 rejected=12
//! outcome run=17 status=SUCCESS dropped=0
//! outcome run=17 status=FAILURE dropped=0 reason="..."
//! gone
//! undecodable key="mantis/cosero/executive/status" error="..."
//! ```
//!
//! `node` lines follow each `structure` line, one per node in uid order. A monitor joining
//! a run late prints a `state` line after the structure (`seq`: the first transition it does
//! not cover, the ones before are not a gap), then a `status` line per node that is not IDLE
//! and a `blackboard` line per entry written so far. A blackboard `value` is JSON; one longer
//! than [`VALUE_LIMIT`] bytes is cut there, followed by `...` and `bytes=` with its whole
//! length (`--full` prints it whole).

use std::io::Write;

use interfaces::{BlackboardChange, NodeStatus};

use super::state::{Event, RunState};

/// Blackboard values longer than this many bytes are shortened unless `--full`.
pub const VALUE_LIMIT: usize = 120;

/// Whether blackboard values are printed whole.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Values {
    /// Cut at [`VALUE_LIMIT`] bytes.
    Shortened,
    /// Whole, however long.
    Full,
}

fn quoted(s: &str) -> String {
    serde_json::Value::from(s).to_string()
}

/// `value` cut at `limit` bytes (on a character boundary), followed by `... bytes=N`.
pub fn shortened(value: &str, limit: usize) -> std::borrow::Cow<'_, str> {
    if value.len() <= limit {
        return value.into();
    }
    let mut end = limit;
    while !value.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}... bytes={}", &value[..end], value.len()).into()
}

fn write_blackboard(
    out: &mut impl Write,
    b: &BlackboardChange,
    values: Values,
) -> std::io::Result<()> {
    let value = match values {
        Values::Full => b.value_json.as_str().into(),
        Values::Shortened => shortened(&b.value_json, VALUE_LIMIT),
    };
    writeln!(
        out,
        "blackboard run={} seq={} t={:.6} scope={} key={} value={value}",
        b.run_id,
        b.sequence,
        b.stamp_s,
        quoted(&b.scope),
        quoted(&b.key),
    )
}

/// Writes the lines of one event; `lost` is the gap before it, `state` the monitor's picture
/// after it (for the paths of a snapshot's nodes).
pub fn write_event(
    out: &mut impl Write,
    event: &Event,
    lost: u64,
    state: &RunState,
    values: Values,
) -> std::io::Result<()> {
    match event {
        Event::Alive(true) => writeln!(out, "alive"),
        Event::Alive(false) => writeln!(out, "gone"),
        Event::Structure(s) => {
            writeln!(
                out,
                "structure run={} tree={} nodes={}",
                s.run_id,
                quoted(&s.tree_id),
                s.nodes.len()
            )?;
            for n in &s.nodes {
                let parent = n.parent.map_or("-".to_owned(), |p| p.to_string());
                writeln!(
                    out,
                    "node uid={} parent={parent} kind={} id={} path={}",
                    n.uid,
                    quoted(&n.kind),
                    quoted(&n.registration_id),
                    quoted(&n.path)
                )?;
            }
            Ok(())
        }
        Event::Transition(t) => {
            if lost > 0 {
                writeln!(out, "gap run={} lost={lost}", t.run_id)?;
            }
            write!(
                out,
                "transition run={} seq={} t={:.6} uid={} {}->{} path={}",
                t.run_id,
                t.sequence,
                t.stamp_s,
                t.uid,
                t.previous,
                t.status,
                quoted(&t.path)
            )?;
            match &t.reason {
                Some(r) => writeln!(out, " reason={}", quoted(r)),
                None => writeln!(out),
            }
        }
        Event::Blackboard(b) => write_blackboard(out, b, values),
        Event::Snapshot(s) => {
            if lost > 0 {
                writeln!(out, "gap run={} lost={lost}", s.run_id)?;
            }
            writeln!(
                out,
                "state run={} seq={} t={:.6} nodes={}",
                s.run_id,
                s.next_sequence,
                s.stamp_s,
                s.status.len()
            )?;
            let path = |uid: usize| {
                state
                    .structure
                    .as_ref()
                    .and_then(|t| t.nodes.get(uid))
                    .map_or(String::new(), |n| n.path.clone())
            };
            for (uid, status) in s.status.iter().enumerate() {
                if *status != NodeStatus::Idle {
                    writeln!(out, "status uid={uid} {status} path={}", quoted(&path(uid)))?;
                }
            }
            for b in &s.blackboard {
                write_blackboard(out, b, values)?;
            }
            Ok(())
        }
        Event::Waiting(_) => Ok(()),
        Event::Outcome(o) => {
            write!(
                out,
                "outcome run={} status={} dropped={}",
                o.run_id, o.status, o.dropped_messages
            )?;
            match &o.reason {
                Some(r) => writeln!(out, " reason={}", quoted(r)),
                None => writeln!(out),
            }
        }
        Event::Scene(s) => writeln!(
            out,
            "scene frame={} objects={} plane={}",
            s.frame_sequence,
            s.objects.len(),
            s.plane.is_some()
        ),
        Event::Plan(p) => {
            let chosen = p.chosen.map_or("none", |g| g.kind.as_str());
            let rejected: u32 = p.rejected.values().sum();
            writeln!(
                out,
                "plan chosen={} candidates={} rejected={rejected}",
                quoted(chosen),
                p.candidate_count
            )
        }
        Event::Call(c) => {
            write!(
                out,
                "call key={} latency_ms={:.3}",
                quoted(&c.key),
                c.latency_ms
            )?;
            match &c.error {
                Some(e) => writeln!(out, " error={}", quoted(e)),
                None => writeln!(out, " ok"),
            }
        }
        Event::Undecodable { key, error } => {
            writeln!(
                out,
                "undecodable key={} error={}",
                quoted(key),
                quoted(error)
            )
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::{NodeStatus, NodeTransition};

    #[test]
    fn transition_lines_quote_paths_and_reasons() {
        let t = NodeTransition {
            run_id: 7,
            sequence: 3,
            stamp_s: 0.25,
            uid: 2,
            path: "Main/Grasp \"cup\"".to_owned(),
            previous: NodeStatus::Running,
            status: NodeStatus::Failure,
            reason: Some("too wide".to_owned()),
        };
        let mut out = Vec::new();
        write_event(
            &mut out,
            &Event::Transition(t),
            2,
            &RunState::default(),
            Values::Shortened,
        )
        .unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "gap run=7 lost=2\ntransition run=7 seq=3 t=0.250000 uid=2 RUNNING->FAILURE \
             path=\"Main/Grasp \\\"cup\\\"\" reason=\"too wide\"\n"
        );
    }

    /// `--plain` printed blackboard values whole: raw pixel arrays, lines up to 860 KB.
    #[test]
    fn long_blackboard_values_are_shortened_unless_full() {
        let value = format!("[{}]", vec!["255"; 1000].join(","));
        let change = interfaces::BlackboardChange {
            run_id: 1,
            sequence: 2,
            stamp_s: 0.5,
            scope: "/".to_owned(),
            key: "image".to_owned(),
            value_json: value.clone(),
        };
        let line = |values| {
            let mut out = Vec::new();
            let event = Event::Blackboard(change.clone());
            write_event(&mut out, &event, 0, &RunState::default(), values).unwrap();
            String::from_utf8(out).unwrap()
        };
        let short = line(Values::Shortened);
        assert!(short.len() < VALUE_LIMIT + 100, "{short}");
        assert!(
            short.ends_with(&format!(
                "value={}... bytes={}\n",
                &value[..VALUE_LIMIT],
                value.len()
            )),
            "{short}"
        );
        assert_eq!(
            line(Values::Full),
            format!("blackboard run=1 seq=2 t=0.500000 scope=\"/\" key=\"image\" value={value}\n")
        );
        // Short values stay as they are; a cut never splits a character.
        assert_eq!(shortened("12", VALUE_LIMIT), "12");
        assert_eq!(shortened("\"ééé\"", 2), "\"... bytes=8");
    }
}
