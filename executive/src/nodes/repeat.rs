//! Repeat: the child `num_cycles` times (-1: for ever) while it succeeds; the counted loop
//! that RetryUntilSuccessful shares.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType, PortArg, Stored};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Repeat;

/// Repeat's and RetryUntilSuccessful's limit and count.
#[derive(Debug)]
pub(crate) struct Counter {
    pub limit: PortArg<i64>,
    pub count: i64,
}

impl NodeType for Repeat {
    type State = Counter;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("Repeat")
                .describe("Runs the child num_cycles times while it succeeds")
                .input::<i64>("num_cycles", "repetitions, -1 for ever"),
            |c| {
                Behavior::Repeat(Counter {
                    limit: c.arg("num_cycles"),
                    count: 0,
                })
            },
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        tick_counted::<Self>(tree, id, NodeStatus::Success)
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).count = 0;
        tree.reset_children(id);
    }
}

/// Runs the child while it returns `counting` (Repeat: SUCCESS, RetryUntilSuccessful:
/// FAILURE), at most `limit` times; returns `counting` when the limit is reached, else the
/// child's other status. A cycle that completed within one tick yields RUNNING and asks for
/// an immediate tick, as BehaviorTree.CPP does, so an endless Repeat stays interruptible.
pub(crate) fn tick_counted<N: Stored<State = Counter>>(
    tree: &mut Tree,
    id: u32,
    counting: NodeStatus,
) -> NodeStatus {
    let limit = tree.state::<N>(id).limit.clone();
    let limit = match limit.read(&tree.board) {
        Ok(l) => l,
        Err(e) => {
            tree.fail_with(id, &e);
            return NodeStatus::Failure;
        }
    };
    let mut go_on = tree.state::<N>(id).count < limit || limit == -1;
    tree.set_status(id, NodeStatus::Running);
    let child = tree.child(id, 0);
    while go_on {
        let prev = tree.status_of(child);
        let status = tree.execute(child);
        match status {
            NodeStatus::Running => return NodeStatus::Running,
            NodeStatus::Skipped => {
                tree.halt_child(child);
                return NodeStatus::Skipped;
            }
            s if s == counting => {
                let count = &mut tree.state::<N>(id).count;
                *count += 1;
                go_on = *count < limit || limit == -1;
                tree.halt_child(child);
                if s == NodeStatus::Failure {
                    tree.fail_from(id, child);
                }
                if prev == NodeStatus::Idle && go_on {
                    tree.retick = true;
                    return NodeStatus::Running;
                }
            }
            s => {
                tree.state::<N>(id).count = 0;
                tree.halt_child(child);
                return tree.pass_on(id, child, s);
            }
        }
    }
    tree.state::<N>(id).count = 0;
    counting
}
