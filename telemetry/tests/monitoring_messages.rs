//! The engine's records as monitoring messages: the structure lists every node with its
//! kind, parent and ports; a transition keeps its path, statuses and stamp.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use executive::NodeStatus::{Failure, Idle};
use executive::{NodeKind, Registry, Transition, TreeOptions};
use telemetry::monitoring::{transition_message, tree_structure};

#[test]
fn the_structure_lists_every_node_with_kind_parent_and_ports() {
    let xml = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
             <BehaviorTree ID="Main"><Sequence name="top"><SubTree ID="Sub" goal="{g}"/></Sequence></BehaviorTree>
             <BehaviorTree ID="Sub"><AlwaysSuccess name="check"/></BehaviorTree>
           </root>"#;
    let tree = Registry::with_builtins()
        .load_str(xml, &TreeOptions::default())
        .unwrap();
    let s = tree_structure(&tree, 7);
    assert_eq!((s.run_id, s.tree_id.as_str()), (7, "Main"));
    let kinds: Vec<(&str, &str, Option<u32>)> = s
        .nodes
        .iter()
        .map(|n| (n.path.as_str(), n.kind.as_str(), n.parent))
        .collect();
    assert_eq!(
        kinds,
        [
            ("top", "control", None),
            ("Sub", "subtree", Some(0)),
            ("Sub/check", "action", Some(1))
        ]
    );
    assert_eq!(s.nodes[1].ports, [("goal".to_string(), "{g}".to_string())]);
    assert_eq!(tree.nodes()[2].kind, NodeKind::Action);
    assert_eq!((tree.children(0), tree.children(1)), (&[1][..], &[2][..]));
}

#[test]
fn transitions_convert_to_monitoring_messages() {
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
        <AlwaysFailure name="no"/>
    </BehaviorTree></root>"#;
    let mut tree = Registry::with_builtins()
        .load_str(xml, &TreeOptions::default())
        .unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    tree.attach_observer(Box::new(move |t: &Transition<'_>| {
        let _ = tx.send(transition_message(t, 1, 0));
    }));
    assert_eq!(tree.tick_once(), Failure);
    let seen: Vec<_> = rx.try_iter().collect();
    assert_eq!(seen.len(), 1);
    assert_eq!(
        (
            seen[0].previous,
            seen[0].status,
            seen[0].path.as_str(),
            seen[0].run_id
        ),
        (Idle, Failure, "no", 1)
    );
}
