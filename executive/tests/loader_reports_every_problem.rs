//! Loading reports every problem at once, each with file:line:column and what would be valid.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use executive::TreeOptions;
use fixture::{load_error, main_tree, registry, trees_dir};

#[test]
fn every_problem_of_a_broken_file_is_reported_with_its_position() {
    let path = trees_dir().join("broken.xml");
    let err = registry()
        .load_file(&path, &TreeOptions::default())
        .unwrap_err();
    let file = path.display().to_string();
    let got: Vec<String> = err
        .diagnostics
        .iter()
        .map(|d| d.to_string().replace(&file, "broken.xml"))
        .collect();
    for line in &got {
        println!("{line}");
    }
    let expected = [
        "broken.xml:3:5: unknown node `Sequense`; did you mean `Sequence`?",
        "broken.xml:4:22: port `msec` of `Timeout` (unsigned long): `soon` is not an integer",
        "broken.xml:5:15: `Work` has no port `mesc`; did you mean `msec`? (its ports: msec, cleanup_msec, result)",
        "broken.xml:7:7: `Inverter` is a decorator and needs exactly 1 children, found 0",
        "broken.xml:8:29: script error in `code`: expected an operand, found the end of the script",
        "broken.xml:9:7: unknown subtree `Pik`; did you mean `Pick`?",
        "broken.xml:10:26: subtree `Pick` declares no port `objekt`; did you mean `object`? (declared in <TreeNodesModel>: object)",
        "broken.xml:11:7: `Repeat` is missing its required port `num_cycles` (long: repetitions, -1 for ever)",
        "broken.xml:12:7: `AlwaysSuccess` is an action and needs no children, found 1",
    ];
    assert_eq!(got, expected);
}

#[test]
fn malformed_xml_is_reported_at_its_position() {
    let got = load_error(
        "<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"M\">\n    <Sequence>\n  </BehaviorTree>\n</root>",
    );
    assert_eq!(got.len(), 1);
    assert!(
        got[0].starts_with("<string>:4:3: not well-formed XML"),
        "{got:?}"
    );
}

#[test]
fn include_cycles_are_reported() {
    let err = registry()
        .load_file(&trees_dir().join("cycle_a.xml"), &TreeOptions::default())
        .unwrap_err();
    let text = err.to_string();
    assert!(text.contains("include cycle:"), "{text}");
    assert!(
        text.contains("cycle_a.xml -> ") && text.contains("cycle_b.xml"),
        "{text}"
    );
}

#[test]
fn a_subtree_that_contains_itself_is_reported() {
    let got = load_error(
        r#"<root BTCPP_format="4" main_tree_to_execute="A">
<BehaviorTree ID="A"><SubTree ID="B"/></BehaviorTree>
<BehaviorTree ID="B"><SubTree ID="A"/></BehaviorTree>
</root>"#,
    );
    assert_eq!(
        got,
        ["<string>:3:22: subtree `A` contains itself: A -> B -> A"]
    );
}

#[test]
fn wrong_literal_types_and_output_literals_are_reported() {
    let got = load_error(&main_tree(
        r#"<Sequence><Parallel success_count="two"><Flag value="maybe"/></Parallel><LoopInt queue="1;x" value="v"><Note text="a"/></LoopInt></Sequence>"#,
    ));
    assert_eq!(
        got,
        [
            "<string>:1:83: port `success_count` of `Parallel` (long): `two` is not an integer",
            "<string>:1:101: port `value` of `Flag` (bool): `maybe` is not a bool (valid: true, false, 1, 0)",
            "<string>:1:136: port `queue` of `LoopInt` (std::vector<long, std::allocator<long> >): `x` is not an integer",
            "<string>:1:148: output port `value` of `LoopInt` must name a blackboard entry, like `{value}`; found `v`",
        ]
    );
}

#[test]
fn main_tree_must_exist_and_be_unambiguous() {
    let got = load_error(
        r#"<root BTCPP_format="4" main_tree_to_execute="Mian"><BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree></root>"#,
    );
    assert_eq!(
        got,
        [
            "<string>:1:46: main_tree_to_execute=\"Mian\" names no <BehaviorTree>; did you mean `Main`? (trees: Main)"
        ]
    );
    let got = load_error(
        r#"<root BTCPP_format="4"><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree><BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree></root>"#,
    );
    assert_eq!(
        got,
        ["<string>:1:1: several trees (A, B) and no main_tree_to_execute on <root>"]
    );
    let got = load_error(
        r#"<root BTCPP_format="3"><BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree></root>"#,
    );
    assert_eq!(
        got,
        ["<string>:1:21: BTCPP_format=\"3\" is not supported; this loader reads format \"4\""]
    );
}

#[test]
fn explicit_form_and_compact_form_load_alike() {
    let xml = main_tree(
        r#"<Control ID="Sequence"><Action ID="Note" text="a"/><Condition ID="Flag" value="true"/><Decorator ID="Inverter"><Condition ID="Flag" value="false"/></Decorator></Control>"#,
    );
    let mut r = fixture::rig_xml(&xml);
    assert_eq!(r.tick(), executive::NodeStatus::Success);
    let got = load_error(&main_tree(r#"<Condition ID="Note" text="a"/>"#));
    assert_eq!(
        got,
        ["<string>:1:48: `Note` is registered as action but written as <Condition>"]
    );
}

#[test]
fn check_validates_every_tree_of_a_library_file() {
    let summary = registry()
        .check_file(&trees_dir().join("lib/greet.xml"), &TreeOptions::default())
        .unwrap();
    assert_eq!(summary.trees, ["Greet"]);
}

#[test]
fn unknown_underscore_attributes_load_with_a_warning_naming_the_known_one() {
    // BehaviorTree.CPP ignores such attributes; mantis loads too and warns with the nearest name
    let xml = "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n\
               <BehaviorTree ID=\"Main\">\n\
               <Sequence _comment=\"why\">\n\
               <Note text=\"a\" _skipif=\"true\"/>\n\
               <SubTree ID=\"Sub\" _autoremapp=\"true\"/>\n\
               </Sequence>\n\
               </BehaviorTree>\n\
               <BehaviorTree ID=\"Sub\"><Note text=\"b\"/></BehaviorTree>\n\
               </root>";
    let mut r = fixture::rig_xml(xml);
    let warnings: Vec<String> = r
        .tree
        .load_warnings()
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(
        warnings,
        [
            "<string>:3:11: unknown attribute `_comment` ignored",
            "<string>:4:16: unknown attribute `_skipif` ignored; did you mean `_skipIf`?",
            "<string>:5:19: unknown attribute `_autoremapp` ignored; did you mean `_autoremap`?",
        ]
    );
    assert_eq!(r.tick(), executive::NodeStatus::Success);
    assert_eq!(
        r.events.take(),
        ["a", "b"],
        "the mis-cased `_skipif` is ignored"
    );
    let summary = registry()
        .check_str(xml, &TreeOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.warnings.len(), 3, "check reports them too");
}

#[test]
fn ports_of_different_types_sharing_an_entry_are_refused_at_load_naming_both() {
    // BehaviorTree.CPP refuses this when it builds the tree; without the check the second
    // port would fail mid-run when it reads the entry
    let xml = "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n\
               <BehaviorTree ID=\"Main\">\n\
               <Sequence>\n\
               <Repeat num_cycles=\"{n}\"><AlwaysSuccess/></Repeat>\n\
               <Work msec=\"{n}\"/>\n\
               <SubTree ID=\"Check\" answer=\"{n}\"/>\n\
               <Note text=\"{n}\"/>\n\
               <Repeat num_cycles=\"{n}\"><AlwaysSuccess/></Repeat>\n\
               </Sequence>\n\
               </BehaviorTree>\n\
               <BehaviorTree ID=\"Check\"><Flag value=\"{answer}\"/></BehaviorTree>\n\
               </root>";
    let got = load_error(xml);
    assert_eq!(
        got,
        [
            "<string>:5:13: blackboard entry `n` (n here) is `unsigned long` for port `msec` of `Work` but `long` for port `num_cycles` of `Repeat` at <string>:4:21; ports sharing an entry need one type",
            "<string>:11:39: blackboard entry `n` (answer here) is `bool` for port `value` of `Flag` but `long` for port `num_cycles` of `Repeat` at <string>:4:21; ports sharing an entry need one type",
        ],
        "a string port and a second port of the same type are fine"
    );
}

/// A node ID the registry lacks is marked as such (a remote process may announce it later):
/// a tree whose only problems are such IDs awaits nodes; one with any other problem does not.
#[test]
fn unknown_node_ids_are_marked_and_only_they_await_nodes() {
    let reg = registry();
    let only_unknown = r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
        <Slep msec="100"/><FetchTheMoon object="cup"/></Sequence></BehaviorTree></root>"#;
    let err = reg
        .load_str(only_unknown, &TreeOptions::default())
        .unwrap_err();
    let unknown: Vec<Option<&str>> = err
        .diagnostics
        .iter()
        .map(|d| d.unknown_node.as_deref())
        .collect();
    assert_eq!(unknown, [Some("Slep"), Some("FetchTheMoon")], "{err}");
    assert!(err.awaits_nodes(), "{err}");

    let also_broken = r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
        <Slep msec="100"/><Sleep msecs="100"/></Sequence></BehaviorTree></root>"#;
    let err = reg
        .load_str(also_broken, &TreeOptions::default())
        .unwrap_err();
    assert_eq!(err.diagnostics[0].unknown_node.as_deref(), Some("Slep"));
    assert!(err.diagnostics.len() > 1, "{err}");
    assert!(
        err.diagnostics[1..]
            .iter()
            .all(|d| d.unknown_node.is_none()),
        "{err}"
    );
    assert!(!err.awaits_nodes(), "{err}");

    // A node with children, or written as a control or decorator, is never a remote leaf.
    for tree in [
        r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sequense><Sleep msec="1"/></Sequense></BehaviorTree></root>"#,
        r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Decorator ID="Retri"/></BehaviorTree></root>"#,
    ] {
        let err = reg.load_str(tree, &TreeOptions::default()).unwrap_err();
        assert_eq!(err.diagnostics[0].unknown_node, None, "{err}");
        assert!(!err.awaits_nodes(), "{err}");
    }

    // A script of an unknown leaf is still compiled: its mistake shows, and ends the wait.
    let bad_script = r#"<root BTCPP_format="4"><BehaviorTree ID="T">
        <FetchTheMoon _skipIf="x =="/></BehaviorTree></root>"#;
    let err = reg
        .load_str(bad_script, &TreeOptions::default())
        .unwrap_err();
    assert!(
        err.diagnostics
            .iter()
            .any(|d| d.message.contains("script error")),
        "{err}"
    );
    assert!(!err.awaits_nodes(), "{err}");

    let unknown_subtree = r#"<root BTCPP_format="4"><BehaviorTree ID="T">
        <SubTree ID="Nowhere"/></BehaviorTree></root>"#;
    let err = reg
        .load_str(unknown_subtree, &TreeOptions::default())
        .unwrap_err();
    assert!(!err.awaits_nodes(), "a subtree is never announced: {err}");
}
