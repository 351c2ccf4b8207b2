//! IfThenElse: the condition (child 1) once, then the chosen branch until it completes.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct IfThenElse;

impl NodeType for IfThenElse {
    /// The child being run: 0 while the condition runs, then 1 or 2.
    type State = u32;

    fn builtins() -> Vec<Builtin> {
        vec![
            Builtin::new(
                NodeModel::control("IfThenElse")
                    .describe("If child 1 succeeds run child 2, else child 3"),
                |_| Behavior::IfThenElse(0),
            )
            .children(2, 3, "2 or 3"),
        ]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = tree.child_count(id);
        tree.set_status(id, NodeStatus::Running);
        let mut index = *tree.state::<Self>(id);
        if index == 0 {
            let cond = tree.child(id, 0);
            match tree.execute(cond) {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Success => index = 1,
                NodeStatus::Failure if n == 3 => index = 2,
                other => {
                    if other == NodeStatus::Failure {
                        tree.fail_from(id, cond);
                    }
                    tree.reset_children(id);
                    return other;
                }
            }
        }
        *tree.state::<Self>(id) = index;
        let branch = tree.child(id, index);
        let status = tree.execute(branch);
        if status == NodeStatus::Running {
            return status;
        }
        if status == NodeStatus::Failure {
            tree.fail_from(id, branch);
        }
        tree.reset_children(id);
        *tree.state::<Self>(id) = 0;
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        *tree.state::<Self>(id) = 0;
        tree.reset_children(id);
    }
}
