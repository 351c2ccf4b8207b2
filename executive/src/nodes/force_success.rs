//! ForceSuccess: SUCCESS whenever the child completes.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct ForceSuccess;

impl NodeType for ForceSuccess {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("ForceSuccess").describe("Returns SUCCESS when the child completes"),
            |_| Behavior::ForceSuccess(()),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        match tree.tick_only_child(id) {
            Ok(_) => NodeStatus::Success,
            Err(status) => status,
        }
    }
}
