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
//! blackboard run=17 seq=0 t=0.000000 scope="/" key="n" value=0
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
//! `node` lines follow each `structure` line, one per node in uid order.

use std::io::Write;

use super::state::Event;

fn quoted(s: &str) -> String {
    serde_json::Value::from(s).to_string()
}

/// Writes the lines of one event; `lost` is the gap before a transition.
pub fn write_event(out: &mut impl Write, event: &Event, lost: u64) -> std::io::Result<()> {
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
        Event::Blackboard(b) => writeln!(
            out,
            "blackboard run={} seq={} t={:.6} scope={} key={} value={}",
            b.run_id,
            b.sequence,
            b.stamp_s,
            quoted(&b.scope),
            quoted(&b.key),
            b.value_json
        ),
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
        write_event(&mut out, &Event::Transition(t), 2).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "gap run=7 lost=2\ntransition run=7 seq=3 t=0.250000 uid=2 RUNNING->FAILURE \
             path=\"Main/Grasp \\\"cup\\\"\" reason=\"too wide\"\n"
        );
    }
}
