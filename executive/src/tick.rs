//! One tick: `execute` (pre-conditions, the node's own tick, post-conditions, status),
//! status transitions with their observers, and halting.

use std::sync::atomic::Ordering;

use interfaces::NodeStatus;

use crate::observer::{BlackboardWrite, JournalEntry, Transition};
use crate::tree::Tree;

/// What the pre-conditions decided.
enum Pre {
    Status(NodeStatus),
    FailureIf,
    HaltWhile,
    Error(&'static str, String),
}

impl Tree {
    /// BehaviorTree.CPP's `executeTick`.
    pub(crate) fn execute(&mut self, id: u32) -> NodeStatus {
        let status = if self.nodes[id as usize].scripts.is_some() {
            self.execute_with_scripts(id)
        } else {
            self.tick_behavior(id)
        };
        self.nodes[id as usize].stats.ticks += 1;
        if status == NodeStatus::Skipped {
            // BehaviorTree.CPP keeps the node IDLE and tells only the parent it was skipped.
            if self.observed {
                let prev = self.nodes[id as usize].status;
                self.notify(id, prev, NodeStatus::Skipped);
            }
        } else {
            self.set_status(id, status);
        }
        if self.observed && self.board.shared.dirty.load(Ordering::Relaxed) {
            self.board.shared.dirty.store(false, Ordering::Relaxed);
            self.flush_blackboard();
        }
        status
    }

    fn execute_with_scripts(&mut self, id: u32) -> NodeStatus {
        let status = match self.check_preconditions(id) {
            Some(s) => s,
            None => self.tick_behavior(id),
        };
        if status != NodeStatus::Success && status != NodeStatus::Failure {
            return status;
        }
        let Some(scripts) = self.nodes[id as usize].scripts.as_deref() else {
            return status;
        };
        let specific = if status == NodeStatus::Success {
            scripts.on_success.as_ref().map(|s| ("_onSuccess", s))
        } else {
            scripts.on_failure.as_ref().map(|s| ("_onFailure", s))
        };
        let post = scripts.post.as_ref().map(|s| ("_post", s));
        let mut error = None;
        for (attr, script) in specific.into_iter().chain(post) {
            if let Err(e) = self.board.run_script(script) {
                error = Some(format!("script error in {attr}: {e}"));
                break;
            }
        }
        match error {
            Some(e) => {
                self.fail_with(id, &e);
                NodeStatus::Failure
            }
            None => status,
        }
    }

    /// `_failureIf`, `_successIf`, `_skipIf` are checked only when the node is not running;
    /// `_while` also while it runs (false then halts it and skips it).
    fn check_preconditions(&mut self, id: u32) -> Option<NodeStatus> {
        match self.precondition_decision(id)? {
            Pre::Status(s) => Some(s),
            Pre::FailureIf => {
                self.fail_with(id, "its _failureIf condition is true");
                Some(NodeStatus::Failure)
            }
            Pre::HaltWhile => {
                self.halt_node(id);
                self.set_status(id, NodeStatus::Idle);
                Some(NodeStatus::Skipped)
            }
            Pre::Error(attr, e) => Some(self.script_failure(id, attr, &e)),
        }
    }

    fn precondition_decision(&self, id: u32) -> Option<Pre> {
        let status = self.nodes[id as usize].status;
        let scripts = self.nodes[id as usize].scripts.as_deref()?;
        if status == NodeStatus::Running {
            let script = scripts.while_true.as_ref()?;
            return match self.board.run_condition(script) {
                Ok(true) => None,
                Ok(false) => Some(Pre::HaltWhile),
                Err(e) => Some(Pre::Error("_while", e)),
            };
        }
        let checks = [
            (&scripts.failure_if, Pre::FailureIf, "_failureIf"),
            (
                &scripts.success_if,
                Pre::Status(NodeStatus::Success),
                "_successIf",
            ),
            (
                &scripts.skip_if,
                Pre::Status(NodeStatus::Skipped),
                "_skipIf",
            ),
        ];
        for (script, outcome, attr) in checks {
            let Some(script) = script else { continue };
            match self.board.run_condition(script) {
                Ok(true) => return Some(outcome),
                Ok(false) => {}
                Err(e) => return Some(Pre::Error(attr, e)),
            }
        }
        let script = scripts.while_true.as_ref()?;
        match self.board.run_condition(script) {
            Ok(true) => None,
            Ok(false) => Some(Pre::Status(NodeStatus::Skipped)),
            Err(e) => Some(Pre::Error("_while", e)),
        }
    }

    fn script_failure(&mut self, id: u32, attr: &str, error: &str) -> NodeStatus {
        self.fail_with(id, &format!("script error in {attr}: {error}"));
        NodeStatus::Failure
    }

    /// Sets a status; counts it for the summary and tells the observers.
    #[inline]
    pub(crate) fn set_status(&mut self, id: u32, status: NodeStatus) {
        let now = self.now;
        let node = &mut self.nodes[id as usize];
        let prev = node.status;
        if prev == status {
            return;
        }
        node.status = status;
        if let (NodeStatus::Running, Some(since)) = (prev, node.stats.running_since.take()) {
            node.stats.running += now.saturating_sub(since);
        }
        match status {
            NodeStatus::Running => node.stats.running_since = Some(now),
            NodeStatus::Success => node.stats.successes += 1,
            NodeStatus::Failure => node.stats.failures += 1,
            _ => {}
        }
        if self.observed {
            self.notify(id, prev, status);
        }
    }

    /// Tells the observers about a transition: an 8-byte push into the tick's journal for
    /// those that take it (inlined, so the common monitored case makes no call), a virtual
    /// call each for the others.
    #[inline]
    fn notify(&mut self, id: u32, previous: NodeStatus, status: NodeStatus) {
        if !self.journal_observers.is_empty() {
            let entry = JournalEntry {
                uid: id,
                previous,
                status,
            };
            let reason = if status == NodeStatus::Failure {
                self.nodes[id as usize].reason.as_ref()
            } else {
                None
            };
            self.journal.push(entry, reason);
        }
        if !self.observers.is_empty() {
            self.notify_each(id, previous, status);
        }
    }

    #[inline(never)]
    fn notify_each(&mut self, id: u32, previous: NodeStatus, status: NodeStatus) {
        let reason = if status == NodeStatus::Failure {
            self.nodes[id as usize].reason.as_deref()
        } else {
            None
        };
        let transition = Transition {
            uid: id,
            nodes: &self.info,
            previous,
            status,
            reason,
            stamp: self.now,
        };
        for o in &mut self.observers {
            o.on_transition(&transition);
        }
    }

    #[cold]
    #[inline(never)]
    fn flush_blackboard(&mut self) {
        let mut data = self.board.shared.lock();
        let written = std::mem::take(&mut data.written);
        for slot in &written {
            let Some(info) = self.board.layout.slots.get(*slot as usize) else {
                continue;
            };
            let write = BlackboardWrite {
                scope: &self.board.layout.scopes[info.scope as usize].path,
                key: &info.key,
                value: data.get(*slot),
                stamp: self.now,
            };
            for o in self.observers.iter_mut().chain(&mut self.journal_observers) {
                o.on_blackboard_write(&write);
            }
        }
        let mut written = written;
        written.clear();
        data.written = written;
    }

    /// BehaviorTree.CPP's `haltChild`: halts the child if it runs, then resets it to IDLE.
    #[inline]
    pub(crate) fn halt_child(&mut self, child: u32) {
        if self.status_of(child) == NodeStatus::Running {
            self.halt_node(child);
        }
        self.set_status(child, NodeStatus::Idle);
    }

    /// `resetChildren`: every child halted if running and reset to IDLE.
    pub(crate) fn reset_children(&mut self, id: u32) {
        for k in 0..self.child_count(id) {
            let child = self.child(id, k);
            self.halt_child(child);
        }
    }

    /// `haltNode`: the node's own halt, then its `_onHalted` script.
    pub(crate) fn halt_node(&mut self, id: u32) {
        self.halt_behavior(id);
        let Some(script) = self.nodes[id as usize]
            .scripts
            .as_deref()
            .and_then(|s| s.on_halted.as_ref())
        else {
            return;
        };
        if let Err(e) = self.board.run_script(script) {
            tracing::warn!(node = %self.info[id as usize].path, "script error in _onHalted: {e}");
        }
    }

    /// Stops the whole tree: halts every running node (their cleanups are queued).
    pub(crate) fn halt_root(&mut self) {
        if self.nodes.is_empty() {
            return;
        }
        self.now = self.clock.now();
        self.halt_child(0);
    }
}
