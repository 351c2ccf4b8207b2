//! Inverter: SUCCESS becomes FAILURE and back.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Inverter;

impl NodeType for Inverter {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("Inverter").describe("SUCCESS becomes FAILURE and back"),
            |_| Behavior::Inverter(()),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        match tree.tick_only_child(id) {
            Ok((_, NodeStatus::Success)) => {
                tree.fail_with(id, "its child succeeded (Inverter)");
                NodeStatus::Failure
            }
            Ok(_) => NodeStatus::Success,
            Err(status) => status,
        }
    }
}
