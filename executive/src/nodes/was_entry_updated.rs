//! WasEntryUpdated: SUCCESS if a blackboard entry was written since this node last ran
//! (BehaviorTree.CPP 4.10's `EntryUpdatedAction`; see `entry_updated` for what counts).

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::blackboard::SlotId;
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct WasEntryUpdated;

/// The watched entry and the write count last seen.
#[derive(Debug)]
pub(crate) struct WasEntryUpdatedState {
    pub entry: SlotId,
    pub seen: u64,
}

impl NodeType for WasEntryUpdated {
    type State = WasEntryUpdatedState;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::action("WasEntryUpdated")
                .input::<String>("entry", "the blackboard entry, `key` or `{key}`")
                .describe("SUCCESS if the entry was written since this node last ran"),
            |c| {
                Behavior::WasEntryUpdated(WasEntryUpdatedState {
                    entry: c.key_port("entry"),
                    seen: 0,
                })
            },
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let s = tree.state_ref::<Self>(id);
        let (entry, mut seen) = (s.entry, s.seen);
        let updated = tree.entry_written_since(entry, &mut seen);
        tree.state::<Self>(id).seen = seen;
        if updated {
            return NodeStatus::Success;
        }
        let key = tree.board.layout.describe(entry);
        tree.fail_with(
            id,
            &format!("entry `{key}` was not written since it last looked"),
        );
        NodeStatus::Failure
    }
}
