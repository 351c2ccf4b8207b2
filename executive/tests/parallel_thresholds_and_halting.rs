//! Parallel (success_count, failure_count) and ParallelAll (max_failures).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::rig;

#[test]
fn parallel_succeeds_at_the_success_threshold_and_halts_the_rest() {
    let mut r = rig(r#"<Parallel success_count="2" failure_count="2">
             <Work name="fast" msec="10"/><Work name="mid" msec="20"/><Work name="slow" msec="100" cleanup_msec="0"/>
           </Parallel>"#);
    assert_eq!(r.tick(), Running);
    r.advance_ms(10);
    assert_eq!(r.tick(), Running);
    r.advance_ms(10);
    assert_eq!(r.tick(), Success);
    let events = r.events.take();
    assert!(events.contains(&"halted slow".to_string()), "{events:?}");
    assert!(!events.contains(&"done slow".to_string()));
    assert_eq!(r.status("slow"), Idle);
}

#[test]
fn parallel_fails_when_success_becomes_impossible() {
    let mut r = rig(r#"<Parallel success_count="-1" failure_count="3">
             <Work name="a" msec="50"/><Flag value="false"/><Work name="c" msec="50"/>
           </Parallel>"#);
    // success_count -1 means all three: one failure makes it impossible
    assert_eq!(r.tick(), Failure);
    assert_eq!(
        r.events.take(),
        ["start a", "halted a", "cleaned a"],
        "c is never started"
    );
}

#[test]
fn parallel_fails_at_the_failure_threshold() {
    let mut r = rig(r#"<Parallel success_count="1" failure_count="2">
             <Flag value="false"/><Flag value="false"/><Work name="w" msec="50"/>
           </Parallel>"#);
    assert_eq!(r.tick(), Failure);
}

#[test]
fn parallel_with_more_threshold_than_children_fails_with_a_reason() {
    let mut r =
        rig(r#"<Parallel success_count="3"><Flag value="true"/><Flag value="true"/></Parallel>"#);
    assert_eq!(r.tick(), Failure);
    assert!(
        r.tree
            .failure_reason(0)
            .unwrap()
            .contains("fewer than its thresholds")
    );
}

#[test]
fn parallel_all_waits_for_every_child_and_counts_failures() {
    let mut r = rig(r#"<ParallelAll max_failures="2">
             <Work name="a" msec="10" result="FAILURE"/><Work name="b" msec="20"/><Flag value="true"/>
           </ParallelAll>"#);
    assert_eq!(r.tick(), Running);
    r.advance_ms(10);
    assert_eq!(r.tick(), Running, "a failed, b still runs");
    r.advance_ms(10);
    assert_eq!(r.tick(), Success, "one failure is below max_failures=2");
    let mut r = rig(r#"<ParallelAll><Flag value="false"/><Flag value="true"/></ParallelAll>"#);
    assert_eq!(r.tick(), Failure, "default max_failures=1");
}
