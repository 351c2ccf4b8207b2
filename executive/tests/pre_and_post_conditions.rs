//! `_skipIf`, `_successIf`, `_failureIf`, `_while`, `_onSuccess`, `_onFailure`, `_onHalted`,
//! `_post`, and the Precondition decorator, checked when BehaviorTree.CPP 4.10 checks them.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::rig;

#[test]
fn success_failure_and_skip_conditions_replace_the_tick() {
    let mut r = rig(
        r#"<Sequence><Note text="a" _successIf="true"/><Note text="b" _skipIf="x == 1"/><Note text="c"/></Sequence>"#,
    );
    r.tree.set("x", 1i64);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["c"]);
    let mut r = rig(r#"<Note text="a" _failureIf="true"/>"#);
    assert_eq!(r.tick(), Failure);
    assert_eq!(
        r.tree.failure_reason(0).unwrap(),
        "Note failed: its _failureIf condition is true"
    );
}

#[test]
fn skip_if_is_not_rechecked_while_the_node_runs() {
    let mut r = rig(r#"<Work name="w" msec="20" _skipIf="skip"/>"#);
    r.tree.set("skip", false);
    assert_eq!(r.tick(), Running);
    r.tree.set("skip", true);
    assert_eq!(
        r.tick(),
        Running,
        "_skipIf is only checked when the node starts"
    );
    r.advance_ms(20);
    assert_eq!(r.tick(), Success);
}

#[test]
fn while_is_rechecked_while_running_and_halts_the_node() {
    let mut r = rig(
        r#"<Sequence><Work name="w" msec="100" _while="go" _onHalted="halted := true"/><Note text="next"/></Sequence>"#,
    );
    r.tree.set("go", true);
    assert_eq!(r.tick(), Running);
    r.tree.set("go", false);
    assert_eq!(r.tick(), Success, "skipped, then the sequence goes on");
    assert_eq!(
        r.events.take(),
        ["start w", "halted w", "cleaned w", "next"]
    );
    assert!(r.tree.get::<bool>("halted").unwrap());
}

#[test]
fn post_conditions_run_on_completion() {
    let mut r = rig(r#"<Sequence>
             <Flag value="true" _onSuccess="ok := 'yes'" _post="n := 1"/>
             <Fallback><Flag value="false" _onFailure="failed := true" _post="n += 1"/><Note text="x"/></Fallback>
           </Sequence>"#);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tree.get::<String>("ok").unwrap(), "yes");
    assert!(r.tree.get::<bool>("failed").unwrap());
    assert_eq!(r.tree.get::<i64>("n").unwrap(), 2);
}

#[test]
fn precondition_checks_its_condition_only_until_the_child_starts() {
    let mut r =
        rig(r#"<Precondition if="armed" else="SKIPPED"><Work name="w" msec="20"/></Precondition>"#);
    r.tree.set("armed", false);
    assert_eq!(r.tick(), Skipped);
    r.tree.set("armed", true);
    assert_eq!(r.tick(), Running);
    r.tree.set("armed", false);
    assert_eq!(
        r.tick(),
        Running,
        "not re-checked while the child runs (4.10)"
    );
    r.advance_ms(20);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tick(), Skipped, "checked again for the next run");
}
