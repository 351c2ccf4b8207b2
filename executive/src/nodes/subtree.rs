//! SubTree: the root of an expanded subtree, which passes its child's status on. Built by
//! the loader for each `<SubTree>` element, not registered as an ID.

use interfaces::NodeStatus;

use super::{Builtin, NodeType};
use crate::tree::Tree;

pub(crate) struct SubTree;

impl NodeType for SubTree {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        Vec::new()
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        match tree.tick_only_child(id) {
            Ok((child, status)) => tree.pass_on(id, child, status),
            Err(status) => status,
        }
    }
}
