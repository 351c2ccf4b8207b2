//! Observers see every status transition (with reason and clock time) and blackboard write;
//! the run summary counts ticks, results and time running; the structure is exported.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use std::time::Duration;

use executive::NodeStatus::*;
use executive::{NodeKind, TransitionLog};
use fixture::{rig, rig_xml};

#[test]
fn every_transition_is_observed_with_the_clock_time() {
    let mut r =
        rig(r#"<Sequence><Work name="w" msec="100"/><Script code="done := true"/></Sequence>"#);
    let log = TransitionLog::new();
    r.tree.attach_observer(Box::new(log.clone()));
    r.advance_ms(5);
    r.tick();
    r.advance_ms(100);
    r.tick();
    assert_eq!(
        log.of("w"),
        [(Idle, Running), (Running, Success), (Success, Idle)]
    );
    assert_eq!(log.of("Sequence"), [(Idle, Running), (Running, Success)]);
    let t = log.transitions();
    let w_done = t
        .iter()
        .find(|t| t.path == "w" && t.status == Success)
        .unwrap();
    assert_eq!(w_done.stamp, Duration::from_millis(105));
    let writes = log.writes();
    assert_eq!(writes.len(), 1);
    assert_eq!(
        (writes[0].scope.as_str(), writes[0].key.as_str()),
        ("/", "done")
    );
    assert_eq!(writes[0].value, serde_json::json!(true));
}

#[test]
fn failure_transitions_carry_the_reason() {
    let mut r = rig(r#"<Sequence><Work name="w" result="FAILURE"/></Sequence>"#);
    let log = TransitionLog::new();
    r.tree.attach_observer(Box::new(log.clone()));
    r.tick();
    let t = log.transitions();
    let seq = t
        .iter()
        .find(|t| t.path == "Sequence" && t.status == Failure)
        .unwrap();
    assert_eq!(seq.reason.as_deref(), Some("w failed: w was told to fail"));
}

#[test]
fn the_summary_counts_ticks_results_and_running_time() {
    let mut r = rig(r#"<Repeat num_cycles="2"><Work name="w" msec="50"/></Repeat>"#);
    let mut status = r.tick();
    while status == Running {
        r.advance_ms(50);
        status = r.tick();
    }
    let summary = r.tree.summary();
    let w = summary.nodes.iter().find(|n| n.path == "w").unwrap();
    assert_eq!((w.ticks, w.successes, w.failures), (4, 2, 0));
    assert_eq!(w.running, Duration::from_millis(100));
    let text = summary.to_string();
    assert!(text.contains("w (Work)"), "{text}");
}

#[test]
fn the_structure_lists_every_node_with_kind_parent_and_ports() {
    let r = rig_xml(
        r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><Sequence name="top"><SubTree ID="Sub" goal="{g}"/></Sequence></BehaviorTree>
             <BehaviorTree ID="Sub"><Flag name="check" value="{goal}"/></BehaviorTree>
           </root>"#,
    );
    let s = r.tree.structure(7);
    assert_eq!((s.run_id, s.tree_id.as_str()), (7, "Main"));
    let kinds: Vec<(&str, &str, Option<u32>)> = s
        .nodes
        .iter()
        .map(|n| (n.path.as_str(), n.kind.as_str(), n.parent))
        .collect();
    assert_eq!(
        kinds,
        [
            ("top", "control", None),
            ("Sub", "subtree", Some(0)),
            ("Sub/check", "condition", Some(1))
        ]
    );
    assert_eq!(s.nodes[1].ports, [("goal".to_string(), "{g}".to_string())]);
    assert_eq!(r.tree.nodes()[2].kind, NodeKind::Condition);
}

#[test]
fn transitions_convert_to_monitoring_messages() {
    let mut r = rig(r#"<Flag value="false"/>"#);
    let mut seen = Vec::new();
    let (tx, rx) = std::sync::mpsc::channel();
    r.tree
        .attach_observer(Box::new(move |t: &executive::Transition<'_>| {
            let _ = tx.send(t.to_message(1, 0));
        }));
    r.tick();
    while let Ok(m) = rx.try_recv() {
        seen.push(m);
    }
    assert_eq!(seen.len(), 1);
    assert_eq!(
        (seen[0].previous, seen[0].status, seen[0].path.as_str()),
        (Idle, Failure, "Flag")
    );
}
