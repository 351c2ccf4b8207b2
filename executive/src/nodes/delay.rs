//! Delay: waits `delay_msec` on the tree's clock, then ticks the child.

use std::time::Duration;

use interfaces::NodeStatus;

use super::timer::{TimerState, timer_deadline};
use super::{Behavior, Builtin, NodeType, completed};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Delay;

impl NodeType for Delay {
    type State = Box<TimerState>;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::decorator("Delay")
                .describe("Waits delay_msec before ticking the child")
                .input::<u64>("delay_msec", "delay, ms"),
            |c| Behavior::Delay(TimerState::new(c, "delay_msec")),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let (deadline, _) = match timer_deadline::<Self>(tree, id) {
            Ok(d) => d,
            Err(e) => {
                tree.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        tree.set_status(id, NodeStatus::Running);
        if deadline != Duration::MAX && tree.now < deadline {
            tree.wake_at(deadline);
            return NodeStatus::Running;
        }
        let child = tree.child(id, 0);
        let status = tree.execute(child);
        if completed(status) {
            tree.state::<Self>(id).deadline = None;
            tree.halt_child(child);
            return tree.pass_on(id, child, status);
        }
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).halt();
        tree.reset_children(id);
    }
}
