//! WhileDoElse: the condition on every tick; the branch that does not apply is halted.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct WhileDoElse;

impl NodeType for WhileDoElse {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![
            Builtin::new(
                NodeModel::control("WhileDoElse").describe(
                    "While child 1 succeeds run child 2, else child 3; re-checked every tick",
                ),
                |_| Behavior::WhileDoElse(()),
            )
            .children(2, 3, "2 or 3"),
        ]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = tree.child_count(id);
        tree.set_status(id, NodeStatus::Running);
        let cond = tree.child(id, 0);
        let status = match tree.execute(cond) {
            NodeStatus::Running => return NodeStatus::Running,
            NodeStatus::Success => {
                if n == 3 {
                    let other = tree.child(id, 2);
                    tree.halt_child(other);
                }
                run_branch(tree, id, 1)
            }
            NodeStatus::Failure if n == 3 => {
                let other = tree.child(id, 1);
                tree.halt_child(other);
                run_branch(tree, id, 2)
            }
            other => tree.pass_on(id, cond, other),
        };
        if status != NodeStatus::Running {
            tree.reset_children(id);
        }
        status
    }
}

fn run_branch(tree: &mut Tree, id: u32, k: u32) -> NodeStatus {
    let branch = tree.child(id, k);
    let s = tree.execute(branch);
    tree.pass_on(id, branch, s)
}
