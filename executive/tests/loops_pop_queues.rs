//! LoopInt, LoopDouble, LoopString, LoopBool: one element per child run, `if_empty` at the end.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::{self, *};
use fixture::rig;

fn run(r: &mut fixture::Rig) -> (NodeStatus, usize) {
    let mut ticks = 1;
    let mut s = r.tick();
    while s == Running {
        s = r.tick();
        ticks += 1;
    }
    (s, ticks)
}

#[test]
fn loop_double_pops_each_element_then_returns_if_empty() {
    let mut r =
        rig(r#"<LoopDouble queue="1.5;2;3.25" value="{x}"><Script code="sum += x"/></LoopDouble>"#);
    r.tree.set("sum", 0.0f64);
    let (status, ticks) = run(&mut r);
    assert_eq!(status, Success);
    assert_eq!(
        ticks, 4,
        "RUNNING after each element, SUCCESS (if_empty) one tick after the last"
    );
    assert_eq!(r.tree.get::<f64>("sum").unwrap(), 6.75);
}

#[test]
fn loop_string_reads_a_blackboard_list_and_stops_at_a_failure() {
    let mut r = rig(
        r#"<LoopString queue="{names}" value="{n}"><ScriptCondition code="n != 'stop'"/></LoopString>"#,
    );
    r.tree.set(
        "names",
        vec!["a".to_string(), "stop".to_string(), "c".to_string()],
    );
    let (status, _) = run(&mut r);
    assert_eq!(status, Failure);
    assert_eq!(r.tree.get::<String>("n").unwrap(), "stop");
}

#[test]
fn an_empty_queue_returns_if_empty_at_once() {
    let mut r =
        rig(r#"<LoopInt queue="{q}" if_empty="FAILURE" value="{v}"><Note text="x"/></LoopInt>"#);
    r.tree.set("q", Vec::<i64>::new());
    assert_eq!(r.tick(), Failure);
    let mut r =
        rig(r#"<LoopBool queue="" if_empty="SKIPPED" value="{v}"><Note text="x"/></LoopBool>"#);
    assert_eq!(r.tick(), Skipped);
}

#[test]
fn loop_int_restarts_its_static_queue_on_the_next_run() {
    let mut r = rig(r#"<LoopInt queue="4;5" value="{v}"><Script code="last := v"/></LoopInt>"#);
    let (s1, _) = run(&mut r);
    let (s2, _) = run(&mut r);
    assert_eq!((s1, s2), (Success, Success));
    assert_eq!(r.tree.get::<i64>("v").unwrap(), 5);
}
