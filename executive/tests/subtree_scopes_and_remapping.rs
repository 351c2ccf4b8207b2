//! One blackboard scope per subtree: explicit remapping, literals, `_autoremap`, `@root`,
//! defaults declared in `<TreeNodesModel>`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::NodeStatus::*;
use fixture::{rig_xml, trees_dir};

#[test]
fn a_groot2_file_with_subtrees_and_remapping_runs() {
    let xml = std::fs::read_to_string(trees_dir().join("groot2_pick_and_place.xml")).unwrap();
    let mut r = rig_xml(&xml);
    let mut status = r.tick();
    while status == Running {
        r.advance_ms(10);
        status = r.tick();
    }
    assert_eq!(status, Success);
    assert_eq!(
        r.tree.get::<i64>("attempts").unwrap(),
        2,
        "inout remap writes the parent's entry"
    );
    assert_eq!(
        r.tree.get::<String>("held").unwrap(),
        "cup",
        "output remap, literal input"
    );
    assert_eq!(
        r.tree.get::<String>("placed_on").unwrap(),
        "table_2",
        "_autoremap reads and writes the parent"
    );
    assert!(
        r.tree.value("_scratch").is_none(),
        "keys starting with _ stay private under _autoremap"
    );
    assert!(
        r.tree.value("object").is_none(),
        "a subtree's own keys do not leak to the root"
    );
    assert_eq!(
        r.events.take(),
        [
            "start Pick/Approach",
            "done Pick/Approach",
            "start Pick/Approach",
            "done Pick/Approach",
            "placed"
        ]
    );
    let paths: Vec<String> = r.tree.nodes().into_iter().map(|n| n.path).collect();
    assert!(paths.contains(&"Pick/Approach".to_string()), "{paths:?}");
}

#[test]
fn subtree_keys_are_private_without_remapping() {
    let mut r = rig_xml(
        r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><Sequence><Script code="x := 1"/><SubTree ID="Sub"/><Script code="y := x"/></Sequence></BehaviorTree>
             <BehaviorTree ID="Sub"><Script code="x := 'inner'"/></BehaviorTree>
           </root>"#,
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tree.get::<i64>("y").unwrap(), 1);
}

#[test]
fn at_keys_reach_the_root_blackboard_from_any_depth() {
    let mut r = rig_xml(
        r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><SubTree ID="Outer"/></BehaviorTree>
             <BehaviorTree ID="Outer"><SubTree ID="Inner"/></BehaviorTree>
             <BehaviorTree ID="Inner"><Sequence><Script code="@depth := 2"/><SetBlackboard value="deep" output_key="@where"/></Sequence></BehaviorTree>
           </root>"#,
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tree.get::<i64>("depth").unwrap(), 2);
    assert_eq!(r.tree.get::<String>("where").unwrap(), "deep");
}

#[test]
fn model_defaults_fill_ports_that_are_not_remapped_with_the_declared_type() {
    let mut r = rig_xml(
        r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><SubTree ID="Move" out="{result}"/></BehaviorTree>
             <BehaviorTree ID="Move"><Script code="out := speed * 2"/></BehaviorTree>
             <TreeNodesModel><SubTree ID="Move">
               <input_port name="speed" type="double" default="0.5"/><output_port name="out"/>
             </SubTree></TreeNodesModel>
           </root>"#,
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tree.get::<f64>("result").unwrap(), 1.0);
}

#[test]
fn includes_are_resolved_relative_to_the_including_file() {
    let registry = fixture::registry();
    let mut tree = registry
        .load_file(
            &trees_dir().join("main_with_include.xml"),
            &executive::TreeOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(tree.tick_once(), Success);
    assert_eq!(tree.get::<String>("greeting").unwrap(), "hello world");
}

#[test]
fn equals_remaps_a_port_to_the_entry_of_the_same_name() {
    let mut r = rig_xml(
        r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><Sequence><Script code="goal := 'door'"/><SubTree ID="Go" goal="{=}" reached="{=}"/></Sequence></BehaviorTree>
             <BehaviorTree ID="Go"><Script code="reached := goal .. ' reached'"/></BehaviorTree>
           </root>"#,
    );
    assert_eq!(r.tick(), Success);
    assert_eq!(r.tree.get::<String>("reached").unwrap(), "door reached");
}

#[test]
fn literal_subtree_values_work_as_numbers_in_scripts_and_ports() {
    // BehaviorTree.CPP stores `times="3"` as the string "3" in the subtree's blackboard; a
    // string that is a whole number takes part in arithmetic and in typed ports as that number
    let mut r = rig_xml(
        r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><SubTree ID="Count" times="3" total="{total}" joined="{joined}"/></BehaviorTree>
             <BehaviorTree ID="Count"><Sequence>
               <Script code="total := times * 2 + 1; n := 0; joined := times + '4'"/>
               <Repeat num_cycles="{times}"><Script code="n += 1"/></Repeat>
               <Script code="total := total + n - -times"/>
               <ScriptCondition code="times > 2 &amp;&amp; times == 3"/>
             </Sequence></BehaviorTree>
           </root>"#,
    );
    let mut status = r.tick();
    for _ in 0..10 {
        if status != Running {
            break;
        }
        status = r.tick();
    }
    assert_eq!(status, Success);
    assert_eq!(
        r.tree.get::<f64>("total").unwrap(),
        13.0,
        "3*2+1 + 3 repeats + 3"
    );
    assert_eq!(
        r.tree.get::<String>("joined").unwrap(),
        "34",
        "`+` of two strings still joins them"
    );
}
