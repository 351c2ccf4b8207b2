//! Switch2…6, TryCatch, IfThenElse, WhileDoElse.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::rig;

#[test]
fn switch_runs_the_matching_case_or_the_default() {
    let xml = r#"<Switch3 variable="{color}" case_1="RED" case_2="GREEN" case_3="7">
                   <Note text="red"/><Note text="green"/><Note text="seven"/><Note text="default"/>
                 </Switch3>"#;
    let mut r = rig(xml);
    for (color, expect) in [("GREEN", "green"), ("7.0", "seven"), ("blue", "default")] {
        r.tree.set("color", color.to_string());
        assert_eq!(r.tick(), Success);
        assert_eq!(r.events.take(), [expect], "color {color}");
    }
}

#[test]
fn switch_halts_the_running_case_when_the_variable_changes() {
    let mut r = rig(
        r#"<Switch2 variable="{mode}" case_1="a" case_2="b"><Work name="A" msec="100"/><Work name="B" msec="100"/><Note text="d"/></Switch2>"#,
    );
    r.tree.set("mode", "a".to_string());
    assert_eq!(r.tick(), Running);
    r.tree.set("mode", "b".to_string());
    assert_eq!(r.tick(), Running);
    assert_eq!(
        r.events.take(),
        ["start A", "halted A", "cleaned A", "start B"]
    );
}

#[test]
fn try_catch_runs_the_catch_child_after_a_failure_and_fails() {
    let mut r = rig(
        r#"<TryCatch><Note text="try1"/><Flag value="false"/><Note text="never"/><Note text="catch"/></TryCatch>"#,
    );
    assert_eq!(r.tick(), Failure);
    assert_eq!(r.events.take(), ["try1", "catch"]);
    let mut ok = rig(r#"<TryCatch><Note text="try"/><Note text="catch"/></TryCatch>"#);
    assert_eq!(ok.tick(), Success);
    assert_eq!(ok.events.take(), ["try"]);
}

#[test]
fn try_catch_with_catch_on_halt_runs_the_catch_when_halted() {
    let mut r = rig(r#"<ReactiveSequence><Flag value="{go}"/>
             <TryCatch catch_on_halt="true"><Work name="w" msec="100"/><Note text="catch"/></TryCatch>
           </ReactiveSequence>"#);
    r.tree.set("go", true);
    assert_eq!(r.tick(), Running);
    r.tree.set("go", false);
    assert_eq!(r.tick(), Failure);
    assert_eq!(
        r.events.take(),
        ["start w", "halted w", "cleaned w", "catch"]
    );
}

#[test]
fn if_then_else_checks_the_condition_once() {
    let mut r = rig(
        r#"<IfThenElse><Flag value="{c}"/><Work name="then" msec="10"/><Note text="else"/></IfThenElse>"#,
    );
    r.tree.set("c", true);
    assert_eq!(r.tick(), Running);
    r.tree.set("c", false);
    r.advance_ms(10);
    assert_eq!(
        r.tick(),
        Success,
        "the branch continues although the condition changed"
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["start then", "done then", "else"]);
    let mut two = rig(r#"<IfThenElse><Flag value="false"/><Note text="then"/></IfThenElse>"#);
    assert_eq!(two.tick(), Failure);
}

#[test]
fn while_do_else_rechecks_and_halts_the_other_branch() {
    let mut r = rig(
        r#"<WhileDoElse><Flag value="{c}"/><Work name="do" msec="100"/><Work name="else" msec="100"/></WhileDoElse>"#,
    );
    r.tree.set("c", true);
    assert_eq!(r.tick(), Running);
    r.tree.set("c", false);
    assert_eq!(r.tick(), Running);
    assert_eq!(
        r.events.take(),
        ["start do", "halted do", "cleaned do", "start else"]
    );
}

#[test]
fn switch_matches_a_number_against_an_enum_name() {
    let mut r = rig(
        r#"<Switch2 variable="{c}" case_1="RED" case_2="BLUE"><Note text="red"/><Note text="blue"/><Note text="d"/></Switch2>"#,
    );
    r.tree.set("c", 2i64);
    assert_eq!(r.tick(), Success);
    assert_eq!(r.events.take(), ["blue"]);
}
