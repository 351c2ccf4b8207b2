//! A leaf that fails says why; the reason travels up to the run's result.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::{LeafContext, LeafError, NodeModel, NodeStatus, Registry, TreeOptions};
use fixture::{main_tree, rig};

#[test]
fn the_reason_of_a_leaf_inside_a_subtree_reaches_the_root() {
    let mut registry = Registry::with_builtins();
    registry
        .register_async(NodeModel::action("TopGrasp"), |_ctx: LeafContext| async {
            Err::<(), LeafError>("premature contact on the palm IR sensor at 0.04 m".into())
        })
        .unwrap();
    let xml = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
        <BehaviorTree ID="Main"><Sequence><AlwaysSuccess/><SubTree ID="PickObject"/></Sequence></BehaviorTree>
        <BehaviorTree ID="PickObject"><Fallback><AlwaysFailure/><TopGrasp/></Fallback></BehaviorTree>
      </root>"#;
    let mut tree = registry.load_str(xml, &TreeOptions::default()).unwrap();
    let outcome = futures::executor::block_on(tree.run());
    assert_eq!(outcome.status, NodeStatus::Failure);
    assert_eq!(
        outcome.reason.as_deref(),
        Some("PickObject/TopGrasp failed: premature contact on the palm IR sensor at 0.04 m")
    );
}

#[test]
fn a_leaf_without_a_message_is_named_in_the_result() {
    let mut r = rig(r#"<Sequence><Flag name="door_open" value="false"/></Sequence>"#);
    assert_eq!(r.tick(), NodeStatus::Failure);
    assert_eq!(
        r.tree.failure_reason(0).unwrap(),
        "door_open returned FAILURE"
    );
}

#[test]
fn port_errors_become_failure_reasons() {
    let mut r = rig(r#"<Work name="w" msec="{missing}"/>"#);
    assert_eq!(r.tick(), NodeStatus::Failure);
    assert_eq!(
        r.tree.failure_reason(0).unwrap(),
        "w failed: node w: input port `msec` reads blackboard entry `missing`, which is not set"
    );
}

#[test]
fn script_errors_at_run_time_fail_the_node_with_the_message() {
    let mut r = rig(r#"<Script code="y = 1"/>"#);
    assert_eq!(r.tick(), NodeStatus::Failure);
    let reason = r.tree.failure_reason(0).unwrap();
    assert!(
        reason.starts_with("Script failed: script error: The blackboard entry [y] doesn't exist"),
        "{reason}"
    );
}

#[test]
fn a_missing_resource_is_named() {
    let registry = Registry::with_builtins();
    let mut reg = registry.clone();
    reg.register_sync(
        NodeModel::action("NeedsSession"),
        |ctx: &LeafContext| -> Result<(), LeafError> {
            ctx.resource::<std::sync::Arc<String>>()?;
            Ok(())
        },
    )
    .unwrap();
    let mut tree = reg
        .load_str(&main_tree("<NeedsSession/>"), &TreeOptions::default())
        .unwrap();
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    let reason = tree.failure_reason(0).unwrap();
    assert!(
        reason.contains("resource alloc::sync::Arc<alloc::string::String> was not supplied"),
        "{reason}"
    );
}

#[test]
fn typed_inputs_are_read_before_the_leaf_starts() {
    let mut registry = Registry::with_builtins();
    registry
        .register_async_with(
            NodeModel::action("Pour")
                .input::<String>("into", "container")
                .output::<f64>("poured_l", "")
                .input_default::<f64>("volume_l", "0.2", "litres"),
            |(into, volume_l): (String, f64), ctx: LeafContext| async move {
                if volume_l > 0.5 {
                    return Err(format!("{into} holds 0.5 l, asked to pour {volume_l} l"));
                }
                ctx.output("poured_l", volume_l).map_err(|e| e.to_string())
            },
        )
        .unwrap();
    let run = |attrs: &str| {
        let xml = main_tree(&format!(r#"<Pour into="cup" poured_l="{{out}}" {attrs}/>"#));
        let mut tree = registry.load_str(&xml, &TreeOptions::default()).unwrap();
        let outcome = futures::executor::block_on(tree.run());
        (outcome, tree.get::<f64>("out").ok())
    };
    let (ok, out) = run("");
    assert_eq!(
        (ok.status, out),
        (NodeStatus::Success, Some(0.2)),
        "inputs in model order: into, volume_l"
    );
    let (too_much, _) = run(r#"volume_l="0.8""#);
    assert_eq!(
        too_much.reason.as_deref(),
        Some("Pour failed: cup holds 0.5 l, asked to pour 0.8 l")
    );
    let (unset, _) = run(r#"volume_l="{nothing}""#);
    assert_eq!(
        unset.reason.as_deref(),
        Some(
            "Pour failed: node Pour: input port `volume_l` reads blackboard entry `nothing`, which is not set"
        )
    );
}
