//! Typed blackboard values (serde types included), literal conversion, JSON export.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::{LeafContext, LeafError, NodeModel, NodeStatus, Registry, TreeOptions};
use fixture::main_tree;
use interfaces::Pose;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Target {
    name: String,
    height_m: f64,
}
executive::port_value_via_serde!(Target, "Target");

fn registry() -> Registry {
    let mut r = Registry::with_builtins();
    r.register_sync(
        NodeModel::action("Perceive")
            .input::<Pose>("camera", "camera pose")
            .output::<Target>("target", "what was seen"),
        |ctx: &LeafContext| -> Result<(), LeafError> {
            let camera: Pose = ctx.input("camera")?;
            ctx.output(
                "target",
                Target {
                    name: "cup".into(),
                    height_m: camera.position[2] - 0.5,
                },
            )?;
            Ok(())
        },
    )
    .unwrap();
    r.register_sync(
        NodeModel::condition("Tall")
            .input::<Target>("target", "")
            .input_default::<f64>("min_m", "0.5", ""),
        |ctx: &LeafContext| -> Result<bool, LeafError> {
            let t: Target = ctx.input("target")?;
            Ok(t.height_m >= ctx.input::<f64>("min_m")?)
        },
    )
    .unwrap();
    r
}

#[test]
fn serde_values_travel_between_leaves_and_export_as_json() {
    let xml = main_tree(
        r#"<Sequence><Perceive camera="0;0;1.25" target="{t}"/><Tall target="{t}" min_m="0.7"/>
           <Script code="count := 3; ratio := 0.5; ok := true; label := 'cup' .. count"/></Sequence>"#,
    );
    let mut tree = registry().load_str(&xml, &TreeOptions::default()).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Success);
    assert_eq!(tree.get::<Target>("t").unwrap().name, "cup");
    assert_eq!(
        tree.blackboard_json(),
        serde_json::json!({
            "count": 3, "label": "cup3", "ok": true, "ratio": 0.5,
            "t": {"name": "cup", "height_m": 0.75}
        })
    );
}

#[test]
fn a_json_literal_parses_for_a_serde_port_and_bad_ones_are_load_errors() {
    let xml = main_tree(r#"<Tall target='{"name": "box", "height_m": 0.2}'/>"#);
    let mut tree = registry().load_str(&xml, &TreeOptions::default()).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    let err = registry()
        .load_str(
            &main_tree(r#"<Perceive camera="1;2" target="{t}"/>"#),
            &TreeOptions::default(),
        )
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("pose `1;2` has 2 numbers; expected 3 or 7"),
        "{err}"
    );
}

#[test]
fn reading_a_value_of_the_wrong_type_is_a_failure_with_the_entry_named() {
    let xml = main_tree(
        r#"<Sequence><Script code="t := 'not a target'"/><Tall target="{t}"/></Sequence>"#,
    );
    let mut tree = registry().load_str(&xml, &TreeOptions::default()).unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    let reason = tree.failure_reason(0).unwrap();
    assert!(
        reason.contains("port `target`: `not a target` is not a Target"),
        "{reason}"
    );
}
