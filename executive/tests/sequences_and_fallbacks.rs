//! Sequence, SequenceWithMemory, ReactiveSequence, Fallback, ReactiveFallback (BehaviorTree.CPP 4.10).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::{self, *};
use fixture::rig;

#[test]
fn sequence_runs_children_in_order_and_succeeds() {
    let mut r =
        rig(r#"<Sequence><Note text="a"/><Work name="w" msec="10"/><Note text="b"/></Sequence>"#);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.events.take(), ["a", "start w"]);
    r.advance_ms(10);
    assert_eq!(r.tick(), Success);
    // the first child is not ticked again while the sequence resumes the running child
    assert_eq!(r.events.take(), ["done w", "b"]);
    assert_eq!(
        r.status("w"),
        NodeStatus::Idle,
        "children are reset when the sequence completes"
    );
}

#[test]
fn plain_sequence_restarts_from_the_first_child_after_a_failure() {
    let mut r = rig(r#"<Sequence><Note text="a"/><Work name="w" result="FAILURE"/></Sequence>"#);
    assert_eq!(r.tick(), Failure);
    assert_eq!(r.tick(), Failure);
    assert_eq!(
        r.events.take(),
        ["a", "start w", "done w", "a", "start w", "done w"]
    );
}

#[test]
fn sequence_with_memory_retries_only_the_failed_child() {
    let mut r = rig(
        r#"<SequenceWithMemory><Note text="a"/><Work name="w" result="FAILURE"/></SequenceWithMemory>"#,
    );
    // `a` succeeds on its first tick: the sequence yields RUNNING before `w`
    assert_eq!(r.tick(), Running);
    assert_eq!(r.tick(), Failure);
    assert_eq!(r.tick(), Failure);
    assert_eq!(
        r.events.take(),
        ["a", "start w", "done w", "start w", "done w"]
    );
}

#[test]
fn sequence_with_memory_yields_after_each_child_that_succeeds_on_its_first_tick() {
    let mut r = rig(r#"<SequenceWithMemory name="mem">
             <Note text="a"/><Note text="b"/><Note text="c"/>
           </SequenceWithMemory>"#);
    // BehaviorTree.CPP 4.10: RUNNING plus a wake-up after `a` and after `b`, not after the last
    assert_eq!(r.tick(), Running);
    assert!(
        r.tree.wants_retick(),
        "the yield asks for an immediate re-tick"
    );
    assert_eq!(r.events.take(), ["a"]);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.events.take(), ["b"]);
    assert_eq!(r.tick(), Success);
    assert!(!r.tree.wants_retick());
    assert_eq!(r.events.take(), ["c"]);
    assert_eq!(r.tick(), Running, "it starts over after it succeeded");
    assert_eq!(r.events.take(), ["a"]);
}

#[test]
fn sequence_with_memory_does_not_yield_after_a_child_that_was_running() {
    let mut r = rig(r#"<SequenceWithMemory>
             <Work name="w" msec="10"/><Note text="b"/><Note text="c"/>
           </SequenceWithMemory>"#);
    assert_eq!(r.tick(), Running);
    r.advance_ms(10);
    // `w` succeeds on its second tick: `b` runs in the same tick, then the sequence yields
    assert_eq!(r.tick(), Running);
    assert_eq!(r.events.take(), ["start w", "done w", "b"]);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["c"]);
}

#[test]
fn sequence_with_memory_does_not_yield_after_skipped_children() {
    let mut r = rig(r#"<SequenceWithMemory>
             <Note text="a" _skipIf="true"/><Note text="b" _skipIf="true"/><Note text="c"/>
           </SequenceWithMemory>"#);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["c"]);
}

#[test]
fn a_reactive_sequence_rechecks_its_condition_between_memory_children() {
    let mut r = rig(r#"<ReactiveSequence>
             <Note text="check"/>
             <SequenceWithMemory><Note text="a"/><Note text="b"/><Note text="c"/></SequenceWithMemory>
           </ReactiveSequence>"#);
    let mut ticks = 0;
    let status = loop {
        ticks += 1;
        let status = r.tick();
        if status != Running || ticks > 10 {
            break status;
        }
    };
    assert_eq!(status, Success);
    // three checks for three children, as BehaviorTree.CPP 4.10
    assert_eq!(r.events.take(), ["check", "a", "check", "b", "check", "c"]);
}

#[test]
fn sequence_with_memory_halted_between_children_resumes_at_the_next_one() {
    let mut r = rig(r#"<ReactiveSequence><Flag value="{go}"/>
             <SequenceWithMemory name="mem"><Note text="a"/><Note text="b"/><Note text="c"/></SequenceWithMemory>
           </ReactiveSequence>"#);
    r.tree.set("go", true);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.events.take(), ["a"]);
    r.tree.set("go", false);
    assert_eq!(
        r.tick(),
        Failure,
        "the condition fails and halts the sequence"
    );
    assert_eq!(r.status("mem"), Idle);
    r.tree.set("go", true);
    assert_eq!(r.tick(), Running);
    assert_eq!(
        r.events.take(),
        ["b"],
        "the halt kept the index: `a` is not run again"
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["c"]);
}

#[test]
fn sequence_with_memory_resumes_at_the_halted_child() {
    let mut r = rig(r#"<ReactiveSequence><Flag value="{go}"/>
             <SequenceWithMemory name="mem"><Note text="a"/><Work name="w" msec="10"/></SequenceWithMemory>
           </ReactiveSequence>"#);
    r.tree.set("go", true);
    assert_eq!(r.tick(), Running, "yield after `a`");
    assert_eq!(r.tick(), Running);
    r.tree.set("go", false);
    assert_eq!(r.tick(), Failure);
    assert_eq!(r.events.take(), ["a", "start w", "halted w", "cleaned w"]);
    r.tree.set("go", true);
    assert_eq!(r.tick(), Running);
    // BehaviorTree.CPP keeps SequenceWithMemory's index across halt: `a` is not run again
    assert_eq!(r.events.take(), ["start w"]);
}

#[test]
fn plain_sequence_starts_over_after_a_halt() {
    let mut r = rig(r#"<ReactiveSequence><Flag value="{go}"/>
             <Sequence><Note text="a"/><Work name="w" msec="10"/></Sequence>
           </ReactiveSequence>"#);
    r.tree.set("go", true);
    r.tick();
    r.tree.set("go", false);
    r.tick();
    r.tree.set("go", true);
    r.events.take();
    r.tick();
    assert_eq!(r.events.take(), ["a", "start w"]);
}

#[test]
fn fallback_stops_at_the_first_success() {
    let mut r =
        rig(r#"<Fallback><Flag value="false"/><Note text="b"/><Note text="never"/></Fallback>"#);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["b"]);
}

#[test]
fn fallback_fails_when_every_child_fails() {
    let mut r = rig(r#"<Fallback><Flag value="false"/><Flag value="false"/></Fallback>"#);
    assert_eq!(r.tick(), Failure);
}

#[test]
fn reactive_fallback_rechecks_earlier_children_and_halts_the_running_one() {
    let mut r = rig(
        r#"<ReactiveFallback><Flag value="{done}"/><Work name="w" msec="100"/></ReactiveFallback>"#,
    );
    r.tree.set("done", false);
    assert_eq!(r.tick(), Running);
    r.tree.set("done", true);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["start w", "halted w", "cleaned w"]);
}

#[test]
fn a_sequence_of_skipped_children_is_skipped() {
    let mut r = rig(
        r#"<Sequence><Note text="a" _skipIf="true"/><Note text="b" _skipIf="1 == 1"/></Sequence>"#,
    );
    assert_eq!(r.tick(), Skipped);
    assert!(r.events.take().is_empty());
}

#[test]
fn skipped_children_are_passed_over() {
    let mut r = rig(r#"<Fallback><Note text="a" _skipIf="true"/><Flag value="false"/></Fallback>"#);
    assert_eq!(r.tick(), Failure);
}
