//! ForceFailure: FAILURE whenever the child completes.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct ForceFailure;

impl NodeType for ForceFailure {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("ForceFailure").describe("Returns FAILURE when the child completes"),
            |_| Behavior::ForceFailure(()),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        match tree.tick_only_child(id) {
            Ok((child, NodeStatus::Failure)) => tree.pass_on(id, child, NodeStatus::Failure),
            Ok(_) => {
                tree.fail_with(id, "forced FAILURE (ForceFailure)");
                NodeStatus::Failure
            }
            Err(status) => status,
        }
    }
}
