//! AlwaysFailure: FAILURE, without a reason of its own. Also what a node that could not be
//! built does (`Behavior::unbuilt`).

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct AlwaysFailure;

impl NodeType for AlwaysFailure {
    type State = ();

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::action("AlwaysFailure").describe("Returns FAILURE"),
            |_| Behavior::AlwaysFailure(()),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        tree.fail_without_reason(id)
    }
}
