//! The loaded tree as Groot2 asks for it: BehaviorTree.CPP's `WriteTreeToXML(tree,
//! add_metadata = true, add_builtin_models = true)`.
//!
//! Each subtree instance is a `<BehaviorTree ID=… _fullpath=…>` of its own, in the order
//! the subtrees were expanded (the main tree first, then depth first); a `<SubTree>` element
//! names the instance in `_fullpath`; every node carries its `_uid`, the number the status
//! buffer uses for it (the node's uid in the tree plus one, as BehaviorTree.CPP counts from 1).
//! The models of the nodes used follow in `<TreeNodesModel>`.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use executive::{NodeDescription, NodeKind, Registry, Tree, xml_escape as escape};

/// The XML, and the node uids in the order of the status buffer (subtree by subtree).
pub(crate) struct GrootTree {
    pub xml: String,
    pub status_order: Vec<u32>,
}

/// The `_uid` Groot2 knows node `uid` by.
pub(crate) fn groot_uid(uid: u32) -> u16 {
    u16::try_from(uid + 1).unwrap_or(u16::MAX)
}

/// Builds the XML of `tree`, with the models `registry` has for its nodes.
pub(crate) fn groot_tree(tree: &Tree, registry: &Registry) -> GrootTree {
    let nodes = tree.nodes();
    // The subtree instances in expansion order: `(tree ID, instance path, root uid)`.
    let mut blocks: Vec<(String, String, Option<u32>)> = vec![(
        tree.tree_id().to_string(),
        String::new(),
        (!nodes.is_empty()).then_some(0),
    )];
    for node in &nodes {
        if node.kind == NodeKind::SubTree {
            let root = tree.children(node.uid).first().copied();
            blocks.push((node.id.clone(), node.path.clone(), root));
        }
    }
    let mut xml =
        String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<root BTCPP_format=\"4\">\n");
    let mut status_order = Vec::with_capacity(nodes.len());
    for (id, path, root) in &blocks {
        let _ = writeln!(
            xml,
            "  <BehaviorTree ID=\"{}\" _fullpath=\"{}\">",
            escape(id),
            escape(path)
        );
        if let Some(root) = root {
            write_node(tree, &nodes, *root, 2, &mut xml, &mut status_order);
        }
        xml.push_str("  </BehaviorTree>\n");
    }
    xml.push_str("  <TreeNodesModel>\n");
    let ids: BTreeSet<&str> = nodes
        .iter()
        .filter(|i| i.kind != NodeKind::SubTree)
        .map(|i| i.id.as_str())
        .collect();
    for id in ids {
        if let Some(model) = registry.model(id) {
            xml.push_str(&model.to_xml());
        }
    }
    xml.push_str("  </TreeNodesModel>\n</root>\n");
    GrootTree { xml, status_order }
}

/// Writes node `uid` and, unless it is a SubTree (whose content is its own block), its
/// children; appends the written nodes to `order`.
fn write_node(
    tree: &Tree,
    nodes: &[NodeDescription],
    uid: u32,
    depth: usize,
    xml: &mut String,
    order: &mut Vec<u32>,
) {
    let Some(info) = nodes.get(uid as usize) else {
        return;
    };
    order.push(uid);
    let indent = "  ".repeat(depth);
    let _ = if info.kind == NodeKind::SubTree {
        write!(
            xml,
            "{indent}<SubTree ID=\"{}\" _fullpath=\"{}\"",
            escape(&info.id),
            escape(&info.path)
        )
    } else {
        write!(
            xml,
            "{indent}<{} name=\"{}\"",
            escape(&info.id),
            escape(&info.name)
        )
    };
    let _ = write!(xml, " _uid=\"{}\"", groot_uid(uid));
    for (name, value) in &info.ports {
        if name != "_uid" && name != "_fullpath" {
            let _ = write!(xml, " {}=\"{}\"", escape(name), escape(value));
        }
    }
    let children = if info.kind == NodeKind::SubTree {
        &[][..]
    } else {
        tree.children(uid)
    };
    if children.is_empty() {
        xml.push_str("/>\n");
        return;
    }
    xml.push_str(">\n");
    for &child in children {
        write_node(tree, nodes, child, depth + 1, xml, order);
    }
    let _ = writeln!(xml, "{indent}</{}>", escape(&info.id));
}
