//! Substitution rules in BehaviorTree.CPP's JSON format replace leaves by test nodes or by
//! other IDs, so trees run without a robot.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use std::time::Duration;

use executive::{ManualClock, NodeStatus, Registry, SubstitutionRules, TreeOptions};

const TREE: &str = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <ApproachTable name="approach"/>
      <SubTree ID="Pick" name="pick"/>
      <Script code="finished := true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Pick">
    <Sequence><DetectObjects/><GraspObject name="grasp"/></Sequence>
  </BehaviorTree>
</root>"#;

const RULES: &str = r#"{
  "TestNodeConfigs": {
    "Drive": {"return_status": "SUCCESS", "async_delay": 300, "post_script": "at_table := true"},
    "Fail": {"return_status": "FAILURE", "failure_script": "why := 'no object'"}
  },
  "SubstitutionRules": {
    "approach": "Drive",
    "pick/Detect*": "AlwaysSuccess",
    "pick/grasp": "Fail"
  }
}"#;

#[test]
fn substituted_leaves_run_without_their_implementations() {
    let rules = SubstitutionRules::from_json(RULES, "rules.json").unwrap();
    let clock = ManualClock::new();
    let options = TreeOptions::default()
        .with_clock(clock.clone())
        .with_substitutions(rules);
    // ApproachTable, DetectObjects and GraspObject are not registered at all
    let mut tree = Registry::with_builtins()
        .load_str(TREE, &options)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        tree.tick_once(),
        NodeStatus::Running,
        "Drive waits async_delay on the clock"
    );
    clock.advance(Duration::from_millis(300));
    assert_eq!(tree.tick_once(), NodeStatus::Failure);
    assert!(tree.get::<bool>("at_table").unwrap());
    assert_eq!(
        tree.failure_reason(0).unwrap(),
        "pick/grasp failed: substituted test node returned FAILURE"
    );
    assert!(tree.value("finished").is_none());
}

#[test]
fn without_rules_the_unknown_leaves_are_load_errors() {
    let err = Registry::with_builtins()
        .load_str(TREE, &TreeOptions::default())
        .unwrap_err();
    let text = err.to_string();
    assert_eq!(err.diagnostics.len(), 3, "{text}");
    assert!(text.contains("unknown node `ApproachTable`"));
}

#[test]
fn a_rule_file_is_read_from_disk() {
    let dir = std::env::temp_dir().join(format!("mantis-mock-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rules.json");
    std::fs::write(&path, RULES).unwrap();
    let rules = SubstitutionRules::from_file(&path).unwrap();
    assert!(rules.lookup("pick/DetectObjects").is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}
