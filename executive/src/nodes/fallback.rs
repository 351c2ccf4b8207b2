//! Fallback: the children in order until one does not fail.

use interfaces::NodeStatus;

use super::sequence::SeqState;
use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Fallback;

impl NodeType for Fallback {
    type State = SeqState;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::control("Fallback").describe("Ticks children in order until one succeeds"),
            |_| Behavior::Fallback(SeqState::new(false)),
        )]
    }

    /// The first child that does not fail decides.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        if !matches!(tree.status_of(id), NodeStatus::Running) {
            tree.state::<Self>(id).skipped = 0;
        }
        tree.set_status(id, NodeStatus::Running);
        let n = tree.child_count(id);
        loop {
            let index = tree.state::<Self>(id).index;
            if index >= n {
                break;
            }
            let child = tree.child(id, index);
            match tree.execute(child) {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Success => {
                    tree.reset_children(id);
                    tree.state::<Self>(id).index = 0;
                    return NodeStatus::Success;
                }
                NodeStatus::Skipped => tree.state::<Self>(id).skip(),
                _ => {
                    tree.fail_from(id, child);
                    tree.state::<Self>(id).index += 1;
                }
            }
        }
        let all_skipped = tree.state::<Self>(id).finish_pass(n);
        tree.reset_children(id);
        if all_skipped {
            NodeStatus::Skipped
        } else {
            NodeStatus::Failure
        }
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).halt();
        tree.reset_children(id);
    }
}
