//! Script and ScriptCondition nodes: BehaviorTree.CPP 4.10 typing and printing of numbers,
//! enums, operators; syntax errors found at load with their position.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use executive::Value;
use fixture::{load_error, main_tree, rig};

#[test]
fn numbers_are_typed_and_printed_like_behaviortree_cpp() {
    let mut r = rig(
        r#"<Script code="i := 7; i += 1; d := i / 2; s := 'half=' .. d; e := GREEN; b := (i &amp; 12) ^ 1; neg := -i"/>"#,
    );
    assert_eq!(r.tick(), Success);
    assert!(
        matches!(r.tree.value("i"), Some(Value::Int(8))),
        "an integer entry stays an integer"
    );
    assert!(matches!(r.tree.value("d"), Some(Value::Double(v)) if v == 4.0));
    assert_eq!(r.tree.get::<String>("s").unwrap(), "half=4.000000");
    assert_eq!(r.tree.get::<i64>("e").unwrap(), 1);
    assert_eq!(r.tree.get::<f64>("b").unwrap(), 9.0);
    assert_eq!(r.tree.get::<f64>("neg").unwrap(), -8.0);
}

#[test]
fn script_conditions_compare_and_combine() {
    let mut r = rig(
        r#"<ScriptCondition code="a := 3; a &gt; 1 &amp;&amp; a &lt;= 3 &amp;&amp; 'x' != 'y' &amp;&amp; !(a == 4)"/>"#,
    );
    assert_eq!(r.tick(), Success);
    let mut r = rig(r#"<ScriptCondition code="1 &lt; 2 &lt; 1"/>"#);
    assert_eq!(r.tick(), Failure, "chained comparisons");
}

#[test]
fn syntax_errors_are_load_errors_at_the_offending_character() {
    let got = load_error(&main_tree(r#"<Script code="a := 1;; b := (2 * 3"/>"#));
    assert_eq!(
        got,
        ["<string>:1:82: script error in `code`: expected `)`, found the end of the script"]
    );
    let got = load_error(&main_tree(r#"<AlwaysSuccess _skipIf="a = = 1"/>"#));
    assert_eq!(
        got,
        ["<string>:1:76: script error in `_skipIf`: expected an operand, found `=`"]
    );
}
