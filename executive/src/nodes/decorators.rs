//! Decorator nodes with BehaviorTree.CPP 4.10 semantics.

use std::collections::VecDeque;
use std::time::Duration;

use interfaces::NodeStatus;

use super::controls::state;
use super::{Behavior, LoopElement, LoopQueue};
use crate::tree::Tree;
use crate::value::{PortValue, Value};

fn completed(s: NodeStatus) -> bool {
    matches!(s, NodeStatus::Success | NodeStatus::Failure)
}

impl Tree {
    /// Inverter, ForceSuccess, ForceFailure and SubTree.
    pub(crate) fn tick_simple_decorator(&mut self, id: u32) -> NodeStatus {
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        let status = self.execute(child);
        if !completed(status) {
            return status;
        }
        self.halt_child(child);
        match (&self.nodes[id as usize].behavior, status) {
            (Behavior::Inverter, NodeStatus::Success) => {
                self.fail_with(id, "its child succeeded (Inverter)");
                NodeStatus::Failure
            }
            (Behavior::Inverter, _) => NodeStatus::Success,
            (Behavior::ForceSuccess, _) => NodeStatus::Success,
            (Behavior::ForceFailure, NodeStatus::Failure)
            | (Behavior::SubTree, NodeStatus::Failure) => {
                self.fail_from(id, child);
                NodeStatus::Failure
            }
            (Behavior::ForceFailure, _) => {
                self.fail_with(id, "forced FAILURE (ForceFailure)");
                NodeStatus::Failure
            }
            _ => status,
        }
    }

    /// KeepRunningUntilFailure: RUNNING while the child succeeds, FAILURE when it fails.
    pub(crate) fn tick_keep_running(&mut self, id: u32) -> NodeStatus {
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        match self.execute(child) {
            NodeStatus::Success => {
                self.halt_child(child);
                self.retick = true;
                NodeStatus::Running
            }
            NodeStatus::Failure => {
                self.halt_child(child);
                self.fail_from(id, child);
                NodeStatus::Failure
            }
            other => other,
        }
    }

    fn loop_counter(&mut self, id: u32) -> (i64, &mut i64) {
        match &mut self.nodes[id as usize].behavior {
            Behavior::Repeat { count, .. } | Behavior::Retry { count, .. } => (0, count),
            _ => unreachable!("node is not Repeat or RetryUntilSuccessful"),
        }
    }

    fn loop_limit(&mut self, id: u32) -> Result<i64, String> {
        let arg = match &self.nodes[id as usize].behavior {
            Behavior::Repeat { cycles, .. } => cycles.clone(),
            Behavior::Retry { attempts, .. } => attempts.clone(),
            _ => unreachable!("node is not Repeat or RetryUntilSuccessful"),
        };
        arg.read(&self.board)
    }

    /// Repeat (`repeat` = true: counts successes) and RetryUntilSuccessful (counts failures).
    /// A cycle that completed within one tick yields RUNNING and asks for an immediate
    /// tick, as BehaviorTree.CPP does, so an endless Repeat stays interruptible.
    fn tick_counted(&mut self, id: u32, repeat: bool) -> NodeStatus {
        let limit = match self.loop_limit(id) {
            Ok(l) => l,
            Err(e) => {
                self.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        let mut go_on = *self.loop_counter(id).1 < limit || limit == -1;
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        while go_on {
            let prev = self.status_of(child);
            let status = self.execute(child);
            let counting = if repeat {
                NodeStatus::Success
            } else {
                NodeStatus::Failure
            };
            match status {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Skipped => {
                    self.halt_child(child);
                    return NodeStatus::Skipped;
                }
                s if s == counting => {
                    let count = self.loop_counter(id).1;
                    *count += 1;
                    go_on = *count < limit || limit == -1;
                    self.halt_child(child);
                    if s == NodeStatus::Failure {
                        self.fail_from(id, child);
                    }
                    if prev == NodeStatus::Idle && go_on {
                        self.retick = true;
                        return NodeStatus::Running;
                    }
                }
                s => {
                    *self.loop_counter(id).1 = 0;
                    self.halt_child(child);
                    if s == NodeStatus::Failure {
                        self.fail_from(id, child);
                    }
                    return s;
                }
            }
        }
        *self.loop_counter(id).1 = 0;
        if repeat {
            NodeStatus::Success
        } else {
            NodeStatus::Failure
        }
    }

    /// Repeat: the child `num_cycles` times (-1: forever) while it succeeds.
    pub(crate) fn tick_repeat(&mut self, id: u32) -> NodeStatus {
        self.tick_counted(id, true)
    }

    /// RetryUntilSuccessful: the child up to `num_attempts` times (-1: forever) until it succeeds.
    pub(crate) fn tick_retry(&mut self, id: u32) -> NodeStatus {
        let status = self.tick_counted(id, false);
        if status == NodeStatus::Failure
            && self.nodes[id as usize].failed_child == crate::tree::NO_NODE
        {
            self.fail_with(id, "no attempts left");
        }
        status
    }

    /// Starts a timer the first time; returns its deadline and duration.
    fn timer_deadline(&mut self, id: u32) -> Result<(Duration, u64), String> {
        let now = self.now;
        let t = match &mut self.nodes[id as usize].behavior {
            Behavior::Timeout(t) | Behavior::Delay(t) | Behavior::Sleep(t) => t,
            _ => unreachable!("node has no timer"),
        };
        if let Some(d) = t.deadline {
            return Ok((d, t.msec_now));
        }
        let msec = t.msec.clone();
        let msec = msec.read(&self.board)?;
        let t = match &mut self.nodes[id as usize].behavior {
            Behavior::Timeout(t) | Behavior::Delay(t) | Behavior::Sleep(t) => t,
            _ => unreachable!("node has no timer"),
        };
        let deadline = if msec == 0 {
            Duration::MAX
        } else {
            now.saturating_add(Duration::from_millis(msec))
        };
        t.deadline = Some(deadline);
        t.msec_now = msec;
        t.child_done = false;
        Ok((deadline, msec))
    }

    fn clear_timer(&mut self, id: u32) {
        if let Behavior::Timeout(t) | Behavior::Delay(t) | Behavior::Sleep(t) =
            &mut self.nodes[id as usize].behavior
        {
            t.deadline = None;
        }
    }

    /// Timeout: halts the child and fails when `msec` pass on the tree's clock (0: no limit).
    pub(crate) fn tick_timeout(&mut self, id: u32) -> NodeStatus {
        let (deadline, msec) = match self.timer_deadline(id) {
            Ok(d) => d,
            Err(e) => {
                self.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        if self.now >= deadline {
            self.halt_child(child);
            self.clear_timer(id);
            self.fail_with(id, &format!("timed out after {msec} ms"));
            return NodeStatus::Failure;
        }
        let status = self.execute(child);
        if completed(status) {
            self.clear_timer(id);
            self.halt_child(child);
            if status == NodeStatus::Failure {
                self.fail_from(id, child);
            }
        } else if status == NodeStatus::Running && deadline != Duration::MAX {
            self.wake_at(deadline);
        }
        status
    }

    /// Delay: waits `delay_msec` on the tree's clock, then ticks the child.
    pub(crate) fn tick_delay(&mut self, id: u32) -> NodeStatus {
        let (deadline, _) = match self.timer_deadline(id) {
            Ok(d) => d,
            Err(e) => {
                self.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        self.set_status(id, NodeStatus::Running);
        if deadline != Duration::MAX && self.now < deadline {
            self.wake_at(deadline);
            return NodeStatus::Running;
        }
        let child = self.child(id, 0);
        let status = self.execute(child);
        if completed(status) {
            self.clear_timer(id);
            self.halt_child(child);
            if status == NodeStatus::Failure {
                self.fail_from(id, child);
            }
        }
        status
    }

    /// RunOnce: the child once; afterwards SKIPPED (`then_skip`) or the first result.
    pub(crate) fn tick_run_once(&mut self, id: u32) -> NodeStatus {
        let (then_skip, done) = match &self.nodes[id as usize].behavior {
            Behavior::RunOnce { then_skip, done } => (then_skip.clone(), *done),
            _ => unreachable!("node is not RunOnce"),
        };
        let skip = then_skip.read(&self.board).unwrap_or(true);
        if let Some(done) = done {
            return if skip { NodeStatus::Skipped } else { done };
        }
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        let status = self.execute(child);
        if completed(status) {
            if let Behavior::RunOnce { done, .. } = &mut self.nodes[id as usize].behavior {
                *done = Some(status);
            }
            self.halt_child(child);
            if status == NodeStatus::Failure {
                self.fail_from(id, child);
            }
        }
        status
    }

    /// Precondition: the `if` script is checked until the child starts; while the child
    /// runs it is not checked again (BehaviorTree.CPP 4.10).
    pub(crate) fn tick_precondition(&mut self, id: u32) -> NodeStatus {
        let p = state!(self, id, Precondition);
        if !p.children_running {
            let else_status = p.else_status.clone();
            let p = match &self.nodes[id as usize].behavior {
                Behavior::Precondition(p) => p,
                _ => unreachable!("node is not Precondition"),
            };
            match self.board.run_condition(&p.condition) {
                Ok(true) => state!(self, id, Precondition).children_running = true,
                Ok(false) => {
                    let status = else_status.read(&self.board).unwrap_or(NodeStatus::Failure);
                    if status == NodeStatus::Failure {
                        self.fail_with(id, "its `if` condition is false");
                    }
                    return status;
                }
                Err(e) => {
                    self.fail_with(id, &format!("script error in `if`: {e}"));
                    return NodeStatus::Failure;
                }
            }
        }
        let child = self.child(id, 0);
        let status = self.execute(child);
        if completed(status) {
            self.halt_child(child);
            state!(self, id, Precondition).children_running = false;
            if status == NodeStatus::Failure {
                self.fail_from(id, child);
            }
        }
        status
    }

    /// LoopInt, LoopDouble, LoopString, LoopBool: pops one element per child run into
    /// `value`; RUNNING while elements remain; `if_empty` (SUCCESS) once the queue is empty;
    /// FAILURE as soon as the child fails.
    pub(crate) fn tick_loop(&mut self, id: u32) -> NodeStatus {
        if self.status_of(id) == NodeStatus::Idle {
            let l = state!(self, id, Loop);
            l.child_running = false;
            l.current = match &l.queue {
                LoopQueue::Static(items) => Some(items.iter().cloned().collect()),
                LoopQueue::Slot(_) => None,
            };
        }
        let popped = match self.loop_pop(id) {
            Ok(p) => p,
            Err(e) => {
                self.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        let l = state!(self, id, Loop);
        if !popped && !l.child_running {
            let if_empty = l.if_empty.clone();
            return if_empty.read(&self.board).unwrap_or(NodeStatus::Success);
        }
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, 0);
        let status = self.execute(child);
        state!(self, id, Loop).child_running = status == NodeStatus::Running;
        if completed(status) {
            self.halt_child(child);
        }
        match status {
            NodeStatus::Failure => {
                self.fail_from(id, child);
                NodeStatus::Failure
            }
            NodeStatus::Running => NodeStatus::Running,
            _ => {
                self.retick = true;
                NodeStatus::Running
            }
        }
    }

    /// Takes the next element when the child is not running; writes it to `value`.
    fn loop_pop(&mut self, id: u32) -> Result<bool, String> {
        let l = state!(self, id, Loop);
        if l.child_running {
            return Ok(false);
        }
        if let (None, LoopQueue::Slot(slot)) = (&l.current, &l.queue) {
            let (slot, element) = (*slot, l.element);
            let items = self.board.read_slot(slot, |v| queue_items(v, element))?;
            state!(self, id, Loop).current = Some(items);
        }
        let l = state!(self, id, Loop);
        let Some(item) = l.current.as_mut().and_then(VecDeque::pop_front) else {
            return Ok(false);
        };
        let element = l.element;
        let out = l.value_out;
        let value = convert_element(&item, element)?;
        if let Some(slot) = out {
            self.board.shared.with(|d| d.set(slot, value));
        }
        Ok(true)
    }
}

fn queue_items(v: &Value, element: LoopElement) -> Result<VecDeque<Value>, String> {
    match v {
        Value::List(items) => Ok(items.iter().cloned().collect()),
        Value::Str(s) => s
            .split(';')
            .filter(|p| !p.is_empty())
            .map(|p| convert_element(&Value::str(p), element))
            .collect(),
        other => Err(format!("a {} value is not a queue", other.type_name())),
    }
}

fn convert_element(v: &Value, element: LoopElement) -> Result<Value, String> {
    Ok(match element {
        LoopElement::Int => Value::Int(i64::from_value(v)?),
        LoopElement::Double => Value::Double(f64::from_value(v)?),
        LoopElement::Str => String::from_value(v)?.into_value(),
        LoopElement::Bool => Value::Bool(bool::from_value(v)?),
    })
}
