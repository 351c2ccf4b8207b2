//! Sleep: RUNNING until `msec` passed on the tree's clock.

use std::time::Duration;

use interfaces::NodeStatus;

use super::timer::TimerState;
use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Sleep;

impl NodeType for Sleep {
    type State = Box<TimerState>;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::action("Sleep")
                .input::<u64>("msec", "duration, ms")
                .describe("RUNNING for msec"),
            |c| Behavior::Sleep(TimerState::new(c, "msec")),
        )]
    }

    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let now = tree.now;
        let t = tree.state::<Self>(id);
        let deadline = match t.deadline {
            Some(d) => d,
            None => {
                let arg = t.msec.clone();
                let msec = match arg.read(&tree.board) {
                    Ok(m) => m,
                    Err(e) => {
                        tree.fail_with(id, &e);
                        return NodeStatus::Failure;
                    }
                };
                if msec == 0 {
                    return NodeStatus::Success;
                }
                let d = now.saturating_add(Duration::from_millis(msec));
                tree.state::<Self>(id).deadline = Some(d);
                d
            }
        };
        if now >= deadline {
            tree.state::<Self>(id).deadline = None;
            return NodeStatus::Success;
        }
        tree.wake_at(deadline);
        NodeStatus::Running
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).halt();
        tree.reset_children(id);
    }
}
