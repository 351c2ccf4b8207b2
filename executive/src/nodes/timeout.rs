//! Timeout: halts the child and fails when `msec` pass on the tree's clock (0: no limit).

use std::time::Duration;

use interfaces::NodeStatus;

use super::timer::{TimerState, timer_deadline};
use super::{Behavior, Builtin, NodeType, completed};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Timeout;

impl NodeType for Timeout {
    type State = Box<TimerState>;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("Timeout")
                .describe("Halts the child and fails after msec")
                .input::<u64>("msec", "time limit, ms (0: none)"),
            |c| Behavior::Timeout(TimerState::new(c, "msec")),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let (deadline, msec) = match timer_deadline::<Self>(tree, id) {
            Ok(d) => d,
            Err(e) => {
                tree.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        tree.set_status(id, NodeStatus::Running);
        let child = tree.child(id, 0);
        if tree.now >= deadline {
            tree.halt_child(child);
            tree.state::<Self>(id).deadline = None;
            tree.fail_with(id, &format!("timed out after {msec} ms"));
            return NodeStatus::Failure;
        }
        let status = tree.execute(child);
        if completed(status) {
            tree.state::<Self>(id).deadline = None;
            tree.halt_child(child);
            return tree.pass_on(id, child, status);
        }
        if status == NodeStatus::Running && deadline != Duration::MAX {
            tree.wake_at(deadline);
        }
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).halt();
        tree.reset_children(id);
    }
}
