//! Fallback: the children in order until one does not fail.

use interfaces::NodeStatus;

use super::sequence::{SeqState, begin_tick, current_child, end_tick};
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
        let n = begin_tick::<Self>(tree, id);
        while let Some((_, child)) = current_child::<Self>(tree, id, n) {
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
        end_tick::<Self>(tree, id, n, NodeStatus::Failure)
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).halt();
        tree.reset_children(id);
    }
}
