//! KeepRunningUntilFailure: RUNNING while the child succeeds, FAILURE when it fails.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct KeepRunningUntilFailure;

impl NodeType for KeepRunningUntilFailure {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("KeepRunningUntilFailure")
                .describe("RUNNING while the child succeeds"),
            |_| Behavior::KeepRunningUntilFailure(()),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        tree.set_status(id, NodeStatus::Running);
        let child = tree.child(id, 0);
        match tree.execute(child) {
            NodeStatus::Success => {
                tree.halt_child(child);
                tree.retick = true;
                NodeStatus::Running
            }
            NodeStatus::Failure => {
                tree.halt_child(child);
                tree.fail_from(id, child);
                NodeStatus::Failure
            }
            other => other,
        }
    }
}
