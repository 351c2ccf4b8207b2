//! SetBlackboard: writes `value` (a literal, or a copy of `{entry}`) to `output_key`.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::blackboard::SlotId;
use crate::model::NodeModel;
use crate::tree::Tree;
use crate::value::Value;

pub(crate) struct SetBlackboard;

/// SetBlackboard's `value`: a literal string or a copy of another entry.
#[derive(Debug)]
pub(crate) enum SetValue {
    Literal(Value),
    Copy(SlotId),
}

#[derive(Debug)]
pub(crate) struct SetBlackboardState {
    pub value: SetValue,
    pub key: SlotId,
}

impl NodeType for SetBlackboard {
    type State = SetBlackboardState;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::action("SetBlackboard")
                .input::<String>("value", "value, or {entry} to copy")
                .input::<String>("output_key", "entry to write")
                .describe("Writes a blackboard entry"),
            |c| {
                let key = c.key_port("output_key");
                let value = match c.entry_of("value", "value") {
                    Some(slot) => SetValue::Copy(slot),
                    None => SetValue::Literal(Value::str(c.attr("value").unwrap_or(""))),
                };
                Behavior::SetBlackboard(SetBlackboardState { value, key })
            },
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let s = tree.state_ref::<Self>(id);
        let key = s.key;
        let result = match &s.value {
            SetValue::Literal(v) => Ok(v.clone()),
            SetValue::Copy(slot) => tree.board.read_slot(*slot, |v| Ok(v.clone())),
        };
        match result {
            Ok(v) => {
                tree.board.shared.with(|d| d.set(key, v));
                NodeStatus::Success
            }
            Err(e) => {
                tree.fail_with(id, &e);
                NodeStatus::Failure
            }
        }
    }
}
