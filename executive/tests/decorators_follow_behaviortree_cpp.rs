//! Inverter, ForceSuccess/Failure, Repeat, RetryUntilSuccessful, KeepRunningUntilFailure, RunOnce.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::rig;

#[test]
fn retry_counts_attempts_and_stops_at_the_first_success() {
    let mut r = rig(r#"<RetryUntilSuccessful num_attempts="5">
             <Sequence><Script code="n += 1"/><ScriptCondition code="n >= 3"/></Sequence>
           </RetryUntilSuccessful>"#);
    r.tree.set("n", 0i64);
    let mut ticks = 1;
    let mut status = r.tick();
    while status == Running {
        status = r.tick();
        ticks += 1;
    }
    assert_eq!(status, Success);
    assert_eq!(r.tree.get::<i64>("n").unwrap(), 3, "three attempts");
    // each synchronous failed attempt yields RUNNING once, as BehaviorTree.CPP does
    assert_eq!(ticks, 3);
}

#[test]
fn retry_fails_after_its_last_attempt() {
    let mut r = rig(
        r#"<RetryUntilSuccessful num_attempts="3"><Work name="w" result="FAILURE"/></RetryUntilSuccessful>"#,
    );
    let mut status = r.tick();
    while status == Running {
        status = r.tick();
    }
    assert_eq!(status, Failure);
    assert_eq!(
        r.events
            .take()
            .iter()
            .filter(|e| e.starts_with("start"))
            .count(),
        3
    );
    assert_eq!(
        r.tree.failure_reason(0).unwrap(),
        "w failed: w was told to fail"
    );
}

#[test]
fn repeat_runs_the_child_num_cycles_times() {
    let mut r = rig(r#"<Repeat num_cycles="3"><Work name="w" msec="5"/></Repeat>"#);
    let mut status = r.tick();
    while status == Running {
        r.advance_ms(5);
        status = r.tick();
    }
    assert_eq!(status, Success);
    assert_eq!(
        r.events
            .take()
            .iter()
            .filter(|e| e.starts_with("done"))
            .count(),
        3
    );
}

#[test]
fn repeat_stops_at_the_first_failure_and_zero_cycles_succeed_at_once() {
    let mut r = rig(r#"<Repeat num_cycles="3"><Flag value="false"/></Repeat>"#);
    assert_eq!(r.tick(), Failure);
    let mut r = rig(r#"<Repeat num_cycles="0"><Note text="never"/></Repeat>"#);
    assert_eq!(r.tick(), Success);
    assert!(r.events.take().is_empty());
}

#[test]
fn inverter_and_forced_results() {
    assert_eq!(
        rig(r#"<Inverter><Flag value="true"/></Inverter>"#).tick(),
        Failure
    );
    assert_eq!(
        rig(r#"<Inverter><Flag value="false"/></Inverter>"#).tick(),
        Success
    );
    assert_eq!(
        rig(r#"<ForceSuccess><Flag value="false"/></ForceSuccess>"#).tick(),
        Success
    );
    assert_eq!(
        rig(r#"<ForceFailure><Flag value="true"/></ForceFailure>"#).tick(),
        Failure
    );
    let mut running = rig(r#"<ForceSuccess><Work msec="10"/></ForceSuccess>"#);
    assert_eq!(running.tick(), Running, "RUNNING passes through");
}

#[test]
fn keep_running_until_failure_is_running_while_the_child_succeeds() {
    let mut r = rig(
        r#"<KeepRunningUntilFailure><ScriptCondition code="(k += 1) &lt; 3"/></KeepRunningUntilFailure>"#,
    );
    r.tree.set("k", 0i64);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.tick(), Running);
    assert_eq!(r.tick(), Failure);
}

#[test]
fn run_once_skips_afterwards_or_repeats_its_first_result() {
    let mut r =
        rig(r#"<Sequence><RunOnce><Note text="once"/></RunOnce><Note text="each"/></Sequence>"#);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["once", "each", "each"]);
    let mut r = rig(r#"<RunOnce then_skip="false"><Flag value="{v}"/></RunOnce>"#);
    r.tree.set("v", false);
    assert_eq!(r.tick(), Failure);
    r.tree.set("v", true);
    assert_eq!(r.tick(), Failure, "the first result is kept");
    let mut r = rig(r#"<RunOnce><Flag value="true"/></RunOnce>"#);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tick(), Skipped);
}
