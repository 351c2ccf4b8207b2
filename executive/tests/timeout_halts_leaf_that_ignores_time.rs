//! Timeout, Delay and Sleep follow the injected clock; a leaf that never looks at time is
//! still halted by Timeout (BehaviorTree.CPP cannot use a simulated clock: its issue 781).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::rig;

#[test]
fn timeout_halts_a_leaf_that_ignores_time() {
    let mut r = rig(r#"<Timeout msec="500"><Stubborn/></Timeout>"#);
    assert_eq!(r.tick(), Running);
    assert_eq!(
        r.tree.next_deadline(),
        Some(std::time::Duration::from_millis(500))
    );
    r.advance_ms(499);
    assert_eq!(r.tick(), Running);
    r.advance_ms(1);
    assert_eq!(r.tick(), Failure);
    assert_eq!(r.events.take(), ["start Stubborn", "halted Stubborn"]);
    assert_eq!(
        r.tree.failure_reason(0).unwrap(),
        "Timeout failed: timed out after 500 ms"
    );
}

#[test]
fn timeout_passes_the_childs_result_when_in_time() {
    let mut r = rig(r#"<Timeout msec="500"><Work msec="100"/></Timeout>"#);
    r.tick();
    r.advance_ms(100);
    assert_eq!(r.tick(), Success);
    // restarts with a fresh deadline
    assert_eq!(r.tick(), Running);
    assert_eq!(
        r.tree.next_deadline(),
        Some(std::time::Duration::from_millis(600))
    );
}

#[test]
fn delay_waits_on_the_clock_before_ticking_the_child() {
    let mut r = rig(r#"<Delay delay_msec="200"><Note text="go"/></Delay>"#);
    assert_eq!(r.tick(), Running);
    r.advance_ms(199);
    assert_eq!(r.tick(), Running);
    assert!(r.events.take().is_empty());
    r.advance_ms(1);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["go"]);
}

#[test]
fn sleep_is_running_for_its_duration() {
    let mut r = rig(r#"<Sequence><Sleep msec="{t}"/><Note text="after"/></Sequence>"#);
    r.tree.set("t", 300u64);
    assert_eq!(r.tick(), Running);
    r.advance_ms(300);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["after"]);
}

#[test]
fn an_enormous_duration_does_not_overflow_the_clock() {
    // Regression: `now + Duration::from_millis(u64::MAX)` overflowed and panicked.
    let mut r = rig(
        r#"<Timeout msec="18446744073709551615"><Sleep msec="18446744073709551615"/></Timeout>"#,
    );
    assert_eq!(r.tick(), Running);
    r.advance_ms(1000);
    assert_eq!(r.tick(), Running);
}
