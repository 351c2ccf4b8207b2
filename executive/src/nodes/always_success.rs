//! AlwaysSuccess: SUCCESS.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct AlwaysSuccess;

impl NodeType for AlwaysSuccess {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::action("AlwaysSuccess").describe("Returns SUCCESS"),
            |_| Behavior::AlwaysSuccess(()),
        )]
    }

    #[inline]
    fn tick(_: &mut Tree, _: u32) -> NodeStatus {
        NodeStatus::Success
    }
}
