//! Built-in leaves and the ticking of registered synchronous and asynchronous leaves.

use std::task::{Context, Poll};
use std::time::Duration;

use interfaces::NodeStatus;

use super::{Behavior, SetValue};
use crate::tree::{NO_NODE, Tree};

impl Tree {
    /// Sleep: RUNNING until `msec` passed on the tree's clock.
    pub(crate) fn tick_sleep(&mut self, id: u32) -> NodeStatus {
        let now = self.now;
        let Behavior::Sleep(t) = &mut self.nodes[id as usize].behavior else {
            unreachable!("node is not Sleep")
        };
        let deadline = match t.deadline {
            Some(d) => d,
            None => {
                let arg = t.msec.clone();
                let msec = match arg.read(&self.board) {
                    Ok(m) => m,
                    Err(e) => {
                        self.fail_with(id, &e);
                        return NodeStatus::Failure;
                    }
                };
                if msec == 0 {
                    return NodeStatus::Success;
                }
                let d = now.saturating_add(Duration::from_millis(msec));
                if let Behavior::Sleep(t) = &mut self.nodes[id as usize].behavior {
                    t.deadline = Some(d);
                }
                d
            }
        };
        if now >= deadline {
            if let Behavior::Sleep(t) = &mut self.nodes[id as usize].behavior {
                t.deadline = None;
            }
            return NodeStatus::Success;
        }
        self.wake_at(deadline);
        NodeStatus::Running
    }

    /// SetBlackboard: writes `value` (a literal, or a copy of `{entry}`) to `output_key`.
    pub(crate) fn tick_set_blackboard(&mut self, id: u32) -> NodeStatus {
        let Behavior::SetBlackboard { value, key } = &self.nodes[id as usize].behavior else {
            unreachable!("node is not SetBlackboard")
        };
        let key = *key;
        let result = match value {
            SetValue::Literal(v) => Ok(v.clone()),
            SetValue::Copy(slot) => self.board.read_slot(*slot, |v| Ok(v.clone())),
        };
        match result {
            Ok(v) => {
                self.board.shared.with(|d| d.set(key, v));
                NodeStatus::Success
            }
            Err(e) => {
                self.fail_with(id, &e);
                NodeStatus::Failure
            }
        }
    }

    /// UnsetBlackboard: removes the entry `key`.
    pub(crate) fn tick_unset_blackboard(&mut self, id: u32) -> NodeStatus {
        let Behavior::UnsetBlackboard { key } = &self.nodes[id as usize].behavior else {
            unreachable!("node is not UnsetBlackboard")
        };
        let key = *key;
        self.board.shared.with(|d| d.unset(key));
        NodeStatus::Success
    }

    /// Script (SUCCESS unless the script fails) and ScriptCondition (its boolean result).
    pub(crate) fn tick_script(&mut self, id: u32) -> NodeStatus {
        let result = match &self.nodes[id as usize].behavior {
            Behavior::Script(s) => self.board.run_script(s).map(|_| true),
            Behavior::ScriptCondition(s) => self.board.run_condition(s),
            _ => unreachable!("node is not a script"),
        };
        match result {
            Ok(true) => NodeStatus::Success,
            Ok(false) => {
                self.nodes[id as usize].reason = None;
                self.nodes[id as usize].failed_child = NO_NODE;
                NodeStatus::Failure
            }
            Err(e) => {
                self.fail_with(id, &format!("script error: {e}"));
                NodeStatus::Failure
            }
        }
    }

    /// A registered synchronous leaf.
    pub(crate) fn tick_sync_leaf(&mut self, id: u32) -> NodeStatus {
        let Behavior::Sync(leaf) = &self.nodes[id as usize].behavior else {
            unreachable!("node is not a synchronous leaf")
        };
        let (status, message) = (leaf.run)(&leaf.ctx);
        self.leaf_result(id, status, message)
    }

    fn leaf_result(&mut self, id: u32, status: NodeStatus, message: Option<String>) -> NodeStatus {
        match status {
            NodeStatus::Failure => {
                match message {
                    Some(m) => self.fail_with(id, &m),
                    None => {
                        self.nodes[id as usize].reason = None;
                        self.nodes[id as usize].failed_child = NO_NODE;
                    }
                }
                NodeStatus::Failure
            }
            NodeStatus::Idle => {
                self.fail_with(id, "the leaf returned IDLE, which a leaf must never return");
                NodeStatus::Failure
            }
            other => other,
        }
    }

    /// A registered async leaf: started on its first tick (unless halted leaves are still
    /// cleaning up: then it waits, RUNNING), polled on later ticks.
    pub(crate) fn tick_async_leaf(&mut self, id: u32) -> NodeStatus {
        let starting =
            matches!(&self.nodes[id as usize].behavior, Behavior::Async(l) if l.future.is_none());
        if starting {
            self.fire_guards();
        }
        let cleaning_up = !self.cleanups.is_empty();
        let Behavior::Async(leaf) = &mut self.nodes[id as usize].behavior else {
            unreachable!("node is not an async leaf")
        };
        if leaf.future.is_none() {
            if cleaning_up {
                return NodeStatus::Running;
            }
            drop(leaf.ctx.take_run_state());
            leaf.future = Some((leaf.run)(leaf.ctx.clone()));
        }
        let Some(future) = leaf.future.as_mut() else {
            return NodeStatus::Running;
        };
        let mut cx = Context::from_waker(&self.waker);
        let Poll::Ready((status, message)) = future.as_mut().poll(&mut cx) else {
            return NodeStatus::Running;
        };
        leaf.future = None;
        let state = leaf.ctx.take_run_state();
        let message = message.or(state.reason);
        let status = if status == NodeStatus::Running {
            self.fail_with(id, "the leaf's future completed with RUNNING");
            return NodeStatus::Failure;
        } else {
            status
        };
        self.leaf_result(id, status, message)
    }

    /// Halting an async leaf: its future is dropped and its cleanups start; those that do
    /// not finish at once are awaited by the tick loop before any leaf starts.
    pub(crate) fn cancel_async_leaf(&mut self, id: u32) {
        let Behavior::Async(leaf) = &mut self.nodes[id as usize].behavior else {
            return;
        };
        leaf.future = None;
        let state = leaf.ctx.take_run_state();
        let mut cx = Context::from_waker(&self.waker);
        for mut cleanup in state.cleanups {
            if cleanup.as_mut().poll(&mut cx).is_pending() {
                self.cleanups.push(cleanup);
            }
        }
    }
}
