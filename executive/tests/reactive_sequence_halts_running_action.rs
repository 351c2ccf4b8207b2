//! A ReactiveSequence whose condition turns false halts the running action, awaits its
//! cleanup, and never lets two of its children run at once (BehaviorTree.CPP issue 1031).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::rig;

#[test]
fn condition_turning_false_halts_the_action_and_runs_its_cleanup() {
    let mut r = rig(
        r#"<ReactiveSequence><Flag value="{safe}"/><Work name="arm" msec="1000"/></ReactiveSequence>"#,
    );
    r.tree.set("safe", true);
    assert_eq!(r.tick(), Running);
    r.advance_ms(100);
    assert_eq!(r.tick(), Running, "the condition is re-checked every tick");
    r.tree.set("safe", false);
    assert_eq!(r.tick(), Failure);
    assert_eq!(r.events.take(), ["start arm", "halted arm", "cleaned arm"]);
    assert_eq!(r.status("arm"), Idle);
}

#[test]
fn a_new_child_starts_only_after_the_halted_childs_cleanup_finished() {
    // While `first` runs, `go_second` turns true: `second` must not start before `first`
    // is halted and its 50 ms cleanup ("stop the arm") is done.
    let mut r = rig(r#"<ReactiveSequence>
             <ReactiveFallback><Flag value="{go_second}"/><Work name="first" msec="1000" cleanup_msec="50"/></ReactiveFallback>
             <Work name="second" msec="10"/>
           </ReactiveSequence>"#);
    r.tree.set("go_second", false);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.events.take(), ["start first"]);
    r.tree.set("go_second", true);
    assert_eq!(r.tick(), Running);
    assert!(r.tree.cleanups_pending());
    assert_eq!(
        r.events.take(),
        ["halted first"],
        "second has not started: the cleanup is still running"
    );
    assert_eq!(r.tick(), Running);
    assert!(r.events.take().is_empty(), "still waiting for the cleanup");
    r.advance_ms(50);
    r.cleanups();
    assert_eq!(r.events.take(), ["cleaned first"]);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.events.take(), ["start second"]);
    r.advance_ms(10);
    assert_eq!(r.tick(), Success);
}

#[test]
fn two_children_of_a_reactive_sequence_are_never_running_together() {
    // Regression for BehaviorTree.CPP issue 1031: child 1 starts running again while child 2
    // was still RUNNING. Here the running child is halted before the sibling is ticked.
    let mut r = rig(r#"<ReactiveSequence name="rs">
             <Flag value="true"/>
             <Inverter><Flag value="{busy}"/></Inverter>
             <Work name="a" msec="20"/>
             <Work name="b" msec="1000"/>
           </ReactiveSequence>"#);
    let log = executive::TransitionLog::new();
    r.tree.attach_observer(Box::new(log.clone()));
    r.tree.set("busy", false);
    r.tick();
    r.advance_ms(20);
    r.tick(); // a done, b starts
    assert_eq!(r.events.take(), ["start a", "done a", "start b"]);
    r.tick(); // a (reset to IDLE by the running b) restarts: b must be halted first
    let events = r.events.take();
    assert_eq!(events, ["halted b", "cleaned b", "start a"]);
    let mut running = std::collections::BTreeSet::new();
    for t in log
        .transitions()
        .iter()
        .filter(|t| t.path == "a" || t.path == "b")
    {
        if t.status == Running {
            running.insert(t.path.clone());
        } else {
            running.remove(&t.path);
        }
        assert!(running.len() <= 1, "both running at once: {running:?}");
    }
}
