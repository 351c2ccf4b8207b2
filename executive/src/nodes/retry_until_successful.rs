//! RetryUntilSuccessful: the child up to `num_attempts` times (-1: for ever) until it
//! succeeds.

use interfaces::NodeStatus;

use super::repeat::{Counter, tick_counted};
use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::{NO_NODE, Tree};

pub(crate) struct RetryUntilSuccessful;

impl NodeType for RetryUntilSuccessful {
    type State = Counter;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("RetryUntilSuccessful")
                .describe("Runs the child again after a failure")
                .input::<i64>("num_attempts", "attempts, -1 for ever"),
            |c| {
                Behavior::RetryUntilSuccessful(Counter {
                    limit: c.arg("num_attempts"),
                    count: 0,
                })
            },
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let status = tick_counted::<Self>(tree, id, NodeStatus::Failure);
        if status == NodeStatus::Failure && tree.nodes[id as usize].failed_child == NO_NODE {
            tree.fail_with(id, "no attempts left");
        }
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).count = 0;
        tree.reset_children(id);
    }
}
