//! The ticking and halting of registered synchronous and asynchronous leaves.

use std::task::{Context, Poll};

use interfaces::NodeStatus;

use super::Behavior;
use crate::tree::Tree;

impl Tree {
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
                    None => return self.fail_without_reason(id),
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
