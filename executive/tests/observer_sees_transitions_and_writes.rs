//! Observers see every status transition (with reason and clock time) and blackboard write;
//! the run summary counts ticks, results and time running.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use std::time::Duration;

use executive::NodeStatus::*;
use executive::TransitionLog;
use fixture::rig;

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
