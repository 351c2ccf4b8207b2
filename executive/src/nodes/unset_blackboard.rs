//! UnsetBlackboard: removes the entry `key`.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::blackboard::SlotId;
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct UnsetBlackboard;

impl NodeType for UnsetBlackboard {
    /// The entry.
    type State = SlotId;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::action("UnsetBlackboard")
                .input::<String>("key", "entry to remove")
                .describe("Removes a blackboard entry"),
            |c| Behavior::UnsetBlackboard(c.key_port("key")),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let key = *tree.state_ref::<Self>(id);
        tree.board.shared.with(|d| d.unset(key));
        NodeStatus::Success
    }
}
