//! Control nodes with BehaviorTree.CPP 4.10 semantics.

use interfaces::NodeStatus;

use super::{Behavior, SeqState};
use crate::tree::{Guard, Tree};

macro_rules! state {
    ($tree:expr, $id:expr, $variant:ident) => {
        match &mut $tree.nodes[$id as usize].behavior {
            Behavior::$variant(s) => s,
            _ => unreachable!(concat!("node is not a ", stringify!($variant))),
        }
    };
}
pub(crate) use state;

impl Tree {
    #[inline]
    fn seq_state(&mut self, id: u32) -> &mut SeqState {
        match &mut self.nodes[id as usize].behavior {
            Behavior::Sequence(s) | Behavior::Fallback(s) => s,
            Behavior::TryCatch(t) => &mut t.seq,
            _ => unreachable!("node has no sequence state"),
        }
    }

    /// Sequence and SequenceWithMemory. The plain one restarts from the first child after a
    /// failure or a halt; the memory one retries the failed child and resumes after a halt.
    /// After a child that succeeded on its first tick, with children left, the memory one
    /// returns RUNNING and asks for an immediate re-tick (BehaviorTree.CPP 4.10's wake-up), so
    /// that an enclosing reactive node re-checks its conditions between the children.
    pub(crate) fn tick_sequence(&mut self, id: u32) -> NodeStatus {
        if !matches!(self.status_of(id), NodeStatus::Running) {
            self.seq_state(id).skipped = 0;
        }
        self.set_status(id, NodeStatus::Running);
        let n = self.child_count(id);
        loop {
            let index = self.seq_state(id).index;
            if index >= n {
                break;
            }
            let child = self.child(id, index);
            let first_tick = self.status_of(child) == NodeStatus::Idle;
            match self.execute(child) {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Success if self.seq_state(id).memory => {
                    let s = self.seq_state(id);
                    s.index += 1;
                    if first_tick && s.index < n {
                        self.retick = true;
                        return NodeStatus::Running;
                    }
                }
                NodeStatus::Failure => {
                    self.fail_from(id, child);
                    if self.seq_state(id).memory {
                        for k in index..n {
                            let c = self.child(id, k);
                            self.halt_child(c);
                        }
                    } else {
                        self.reset_children(id);
                        self.seq_state(id).index = 0;
                    }
                    return NodeStatus::Failure;
                }
                NodeStatus::Skipped => {
                    let s = self.seq_state(id);
                    s.index += 1;
                    s.skipped += 1;
                }
                _ => self.seq_state(id).index += 1,
            }
        }
        let s = self.seq_state(id);
        let all_skipped = s.skipped == n;
        s.index = 0;
        s.skipped = 0;
        self.reset_children(id);
        if all_skipped {
            NodeStatus::Skipped
        } else {
            NodeStatus::Success
        }
    }

    /// Fallback: the first child that does not fail decides.
    pub(crate) fn tick_fallback(&mut self, id: u32) -> NodeStatus {
        if !matches!(self.status_of(id), NodeStatus::Running) {
            self.seq_state(id).skipped = 0;
        }
        self.set_status(id, NodeStatus::Running);
        let n = self.child_count(id);
        loop {
            let index = self.seq_state(id).index;
            if index >= n {
                break;
            }
            let child = self.child(id, index);
            match self.execute(child) {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Success => {
                    self.reset_children(id);
                    self.seq_state(id).index = 0;
                    return NodeStatus::Success;
                }
                NodeStatus::Skipped => {
                    let s = self.seq_state(id);
                    s.index += 1;
                    s.skipped += 1;
                }
                _ => {
                    self.fail_from(id, child);
                    self.seq_state(id).index += 1;
                }
            }
        }
        let s = self.seq_state(id);
        let all_skipped = s.skipped == n;
        s.index = 0;
        s.skipped = 0;
        self.reset_children(id);
        if all_skipped {
            NodeStatus::Skipped
        } else {
            NodeStatus::Failure
        }
    }

    fn reactive_running(&mut self, id: u32) -> &mut Option<u32> {
        match &mut self.nodes[id as usize].behavior {
            Behavior::ReactiveSequence { running } | Behavior::ReactiveFallback { running } => {
                running
            }
            _ => unreachable!("node is not reactive"),
        }
    }

    /// ReactiveSequence (`sequence`) and ReactiveFallback: every child from the first is
    /// ticked again on every tick. Unlike BehaviorTree.CPP (its issue 1031), while a child
    /// other than the running one is ticked, a leaf that starts inside it first halts the
    /// running child (see [`Tree::fire_guards`]), so two children never run at once.
    pub(crate) fn tick_reactive(&mut self, id: u32, sequence: bool) -> NodeStatus {
        if self.status_of(id) == NodeStatus::Idle {
            *self.reactive_running(id) = None;
        }
        self.set_status(id, NodeStatus::Running);
        let n = self.child_count(id);
        let mut all_skipped = true;
        for index in 0..n {
            let child = self.child(id, index);
            let status = self.execute_guarded(id, index, child);
            all_skipped &= status == NodeStatus::Skipped;
            match (status, sequence) {
                (NodeStatus::Running, _) => {
                    for k in (0..n).filter(|k| *k != index) {
                        let c = self.child(id, k);
                        self.halt_child(c);
                    }
                    *self.reactive_running(id) = Some(index);
                    return NodeStatus::Running;
                }
                (NodeStatus::Failure, true) => {
                    self.fail_from(id, child);
                    self.reset_children(id);
                    return NodeStatus::Failure;
                }
                (NodeStatus::Success, false) => {
                    self.reset_children(id);
                    return NodeStatus::Success;
                }
                (NodeStatus::Failure, false) => self.fail_from(id, child),
                (NodeStatus::Skipped, _) => self.halt_child(child),
                _ => {}
            }
        }
        self.reset_children(id);
        *self.reactive_running(id) = None;
        match (all_skipped, sequence) {
            (true, _) => NodeStatus::Skipped,
            (false, true) => NodeStatus::Success,
            (false, false) => NodeStatus::Failure,
        }
    }

    /// Ticks a child of a reactive node; while it is not the running child, the running
    /// one is guarded: it is halted as soon as a leaf inside `child` starts.
    fn execute_guarded(&mut self, id: u32, index: u32, child: u32) -> NodeStatus {
        let running = (*self.reactive_running(id)).filter(|r| *r != index);
        let Some(running) = running else {
            return self.execute(child);
        };
        let guarded = self.child(id, running);
        self.guards.push(Guard {
            node: guarded,
            fired: false,
        });
        let status = self.execute(child);
        if self.guards.pop().is_some_and(|g| g.fired) {
            *self.reactive_running(id) = None;
        }
        status
    }

    /// A leaf is about to start: halt every running child that reactive ancestors guard.
    pub(crate) fn fire_guards(&mut self) {
        for k in 0..self.guards.len() {
            if !self.guards[k].fired {
                self.guards[k].fired = true;
                let node = self.guards[k].node;
                self.halt_child(node);
            }
        }
    }

    fn threshold(value: i64, n: u32) -> i64 {
        if value < 0 {
            (i64::from(n) + value + 1).max(0)
        } else {
            value
        }
    }

    /// Parallel: SUCCESS once `success_count` children succeeded, FAILURE once
    /// `failure_count` failed or success became impossible; the others are halted.
    pub(crate) fn tick_parallel(&mut self, id: u32) -> NodeStatus {
        let n = self.child_count(id);
        let p = state!(self, id, Parallel);
        let (sc, fc) = (p.success_count.clone(), p.failure_count.clone());
        let (sc, fc) = match (sc.read(&self.board), fc.read(&self.board)) {
            (Ok(s), Ok(f)) => (s, f),
            (Err(e), _) | (_, Err(e)) => {
                self.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        let (need_success, need_failure) = (Self::threshold(sc, n), Self::threshold(fc, n));
        if i64::from(n) < need_success || i64::from(n) < need_failure {
            self.fail_with(id, &format!("it has {n} children, fewer than its thresholds (success_count {sc}, failure_count {fc})"));
            return NodeStatus::Failure;
        }
        self.set_status(id, NodeStatus::Running);
        let mut skipped = 0;
        for k in 0..n {
            let child = self.child(id, k);
            if !state!(self, id, Parallel).completed[k as usize] {
                let status = self.execute(child);
                let p = state!(self, id, Parallel);
                match status {
                    NodeStatus::Skipped => skipped += 1,
                    NodeStatus::Success => {
                        p.completed[k as usize] = true;
                        p.successes += 1;
                    }
                    NodeStatus::Failure => {
                        p.completed[k as usize] = true;
                        p.failures += 1;
                        self.fail_from(id, child);
                    }
                    _ => {}
                }
            }
            let p = state!(self, id, Parallel);
            let (successes, failures) = (i64::from(p.successes), i64::from(p.failures));
            let done =
                if successes >= need_success || (sc < 0 && successes + skipped >= need_success) {
                    Some(NodeStatus::Success)
                } else if i64::from(n) - failures < need_success || failures == need_failure {
                    Some(NodeStatus::Failure)
                } else {
                    None
                };
            if let Some(result) = done {
                p.completed.fill(false);
                p.successes = 0;
                p.failures = 0;
                self.reset_children(id);
                return result;
            }
        }
        if skipped == i64::from(n) {
            NodeStatus::Skipped
        } else {
            NodeStatus::Running
        }
    }

    /// ParallelAll: runs every child to completion; FAILURE if at least `max_failures` failed.
    pub(crate) fn tick_parallel_all(&mut self, id: u32) -> NodeStatus {
        let n = self.child_count(id);
        let max = state!(self, id, ParallelAll).max_failures.clone();
        let max = match max.read(&self.board) {
            Ok(m) => Self::threshold(m, n),
            Err(e) => {
                self.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        if i64::from(n) < max {
            self.fail_with(
                id,
                &format!("it has {n} children, fewer than max_failures {max}"),
            );
            return NodeStatus::Failure;
        }
        self.set_status(id, NodeStatus::Running);
        let mut skipped = 0u32;
        for k in 0..n {
            if state!(self, id, ParallelAll).completed[k as usize] {
                continue;
            }
            let child = self.child(id, k);
            let status = self.execute(child);
            let p = state!(self, id, ParallelAll);
            match status {
                NodeStatus::Success => p.completed[k as usize] = true,
                NodeStatus::Failure => {
                    p.completed[k as usize] = true;
                    p.failures += 1;
                    self.fail_from(id, child);
                }
                NodeStatus::Skipped => skipped += 1,
                _ => {}
            }
        }
        let p = state!(self, id, ParallelAll);
        let completed = p.completed.iter().filter(|c| **c).count() as u32;
        if skipped == n {
            return NodeStatus::Skipped;
        }
        if skipped + completed < n {
            return NodeStatus::Running;
        }
        let failed = i64::from(p.failures) >= max;
        p.completed.fill(false);
        p.failures = 0;
        self.reset_children(id);
        if failed {
            NodeStatus::Failure
        } else {
            NodeStatus::Success
        }
    }

    /// IfThenElse: the condition (child 0) once, then the chosen branch until it completes.
    pub(crate) fn tick_if_then_else(&mut self, id: u32) -> NodeStatus {
        let n = self.child_count(id);
        self.set_status(id, NodeStatus::Running);
        let mut index = match &self.nodes[id as usize].behavior {
            Behavior::IfThenElse { child_index } => *child_index,
            _ => 0,
        };
        if index == 0 {
            let cond = self.child(id, 0);
            match self.execute(cond) {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Success => index = 1,
                NodeStatus::Failure if n == 3 => index = 2,
                other => {
                    if other == NodeStatus::Failure {
                        self.fail_from(id, cond);
                    }
                    self.reset_children(id);
                    return other;
                }
            }
        }
        if let Behavior::IfThenElse { child_index } = &mut self.nodes[id as usize].behavior {
            *child_index = index;
        }
        let branch = self.child(id, index);
        let status = self.execute(branch);
        if status == NodeStatus::Running {
            return status;
        }
        if status == NodeStatus::Failure {
            self.fail_from(id, branch);
        }
        self.reset_children(id);
        if let Behavior::IfThenElse { child_index } = &mut self.nodes[id as usize].behavior {
            *child_index = 0;
        }
        status
    }

    /// WhileDoElse: the condition on every tick; the branch that does not apply is halted.
    pub(crate) fn tick_while_do_else(&mut self, id: u32) -> NodeStatus {
        let n = self.child_count(id);
        self.set_status(id, NodeStatus::Running);
        let cond = self.child(id, 0);
        let status = match self.execute(cond) {
            NodeStatus::Running => return NodeStatus::Running,
            NodeStatus::Success => {
                if n == 3 {
                    let other = self.child(id, 2);
                    self.halt_child(other);
                }
                let branch = self.child(id, 1);
                let s = self.execute(branch);
                if s == NodeStatus::Failure {
                    self.fail_from(id, branch);
                }
                s
            }
            NodeStatus::Failure if n == 3 => {
                let other = self.child(id, 1);
                self.halt_child(other);
                let branch = self.child(id, 2);
                let s = self.execute(branch);
                if s == NodeStatus::Failure {
                    self.fail_from(id, branch);
                }
                s
            }
            other => {
                if other == NodeStatus::Failure {
                    self.fail_from(id, cond);
                }
                other
            }
        };
        if status != NodeStatus::Running {
            self.reset_children(id);
        }
        status
    }

    /// TryCatch: children but the last run as a Sequence; if one fails, the last child (the
    /// catch) runs and TryCatch then fails.
    pub(crate) fn tick_try_catch(&mut self, id: u32) -> NodeStatus {
        let n = self.child_count(id);
        if self.status_of(id) != NodeStatus::Running {
            let t = state!(self, id, TryCatch);
            t.seq.skipped = 0;
            t.in_catch = false;
        }
        self.set_status(id, NodeStatus::Running);
        if !state!(self, id, TryCatch).in_catch {
            match self.tick_try_block(id, n - 1) {
                Some(status) => return status,
                None => state!(self, id, TryCatch).in_catch = true,
            }
        }
        let catch = self.child(id, n - 1);
        if self.execute(catch) == NodeStatus::Running {
            return NodeStatus::Running;
        }
        self.reset_children(id);
        let t = state!(self, id, TryCatch);
        t.seq.index = 0;
        t.in_catch = false;
        NodeStatus::Failure
    }

    /// The try block; `None` when a child failed and the catch must run.
    fn tick_try_block(&mut self, id: u32, tries: u32) -> Option<NodeStatus> {
        loop {
            let index = state!(self, id, TryCatch).seq.index;
            if index >= tries {
                break;
            }
            let child = self.child(id, index);
            match self.execute(child) {
                NodeStatus::Running => return Some(NodeStatus::Running),
                NodeStatus::Failure => {
                    self.fail_from(id, child);
                    for k in 0..tries {
                        let c = self.child(id, k);
                        self.halt_child(c);
                    }
                    state!(self, id, TryCatch).seq.index = 0;
                    return None;
                }
                NodeStatus::Skipped => {
                    let t = state!(self, id, TryCatch);
                    t.seq.index += 1;
                    t.seq.skipped += 1;
                }
                _ => state!(self, id, TryCatch).seq.index += 1,
            }
        }
        let t = state!(self, id, TryCatch);
        let all_skipped = t.seq.skipped == tries;
        t.seq.index = 0;
        t.seq.skipped = 0;
        self.reset_children(id);
        Some(if all_skipped {
            NodeStatus::Skipped
        } else {
            NodeStatus::Success
        })
    }

    /// TryCatch's halt: with `catch_on_halt`, the catch child runs once before halting.
    pub(crate) fn halt_try_catch(&mut self, id: u32) {
        let n = self.child_count(id);
        let t = state!(self, id, TryCatch);
        let in_catch = t.in_catch;
        let catch_on_halt = t.catch_on_halt.clone().read(&self.board).unwrap_or(false);
        if catch_on_halt && !in_catch && self.status_of(id) == NodeStatus::Running && n >= 2 {
            for k in 0..n - 1 {
                let c = self.child(id, k);
                self.halt_child(c);
            }
            let catch = self.child(id, n - 1);
            if self.execute(catch) == NodeStatus::Running {
                self.halt_child(catch);
            }
        }
        let t = state!(self, id, TryCatch);
        t.seq.index = 0;
        t.seq.skipped = 0;
        t.in_catch = false;
        self.reset_children(id);
    }

    /// Switch2…Switch6: the child of the first case equal to `variable` (strings, or numbers
    /// and enum values compared as numbers), else the last child.
    pub(crate) fn tick_switch(&mut self, id: u32) -> NodeStatus {
        let n = self.child_count(id);
        let cases = n - 1;
        let matched = self.switch_match(id).unwrap_or(cases);
        let running = state!(self, id, Switch).running;
        if let Some(r) = running.filter(|r| *r != matched) {
            let c = self.child(id, r);
            self.halt_child(c);
        }
        self.set_status(id, NodeStatus::Running);
        let child = self.child(id, matched);
        let status = self.execute(child);
        let s = state!(self, id, Switch);
        match status {
            NodeStatus::Skipped => s.running = None,
            NodeStatus::Running => s.running = Some(matched),
            _ => {
                s.running = None;
                if status == NodeStatus::Failure {
                    self.fail_from(id, child);
                }
                self.reset_children(id);
            }
        }
        status
    }

    fn switch_match(&mut self, id: u32) -> Option<u32> {
        let s = match &self.nodes[id as usize].behavior {
            Behavior::Switch(s) => s,
            _ => return None,
        };
        let variable = s.variable.as_ref()?.read(&self.board).ok()?;
        let number = variable.trim().parse::<f64>().ok();
        s.cases
            .iter()
            .zip(&s.case_enums)
            .position(|(case, enum_value)| {
                let by_enum = matches!((number, enum_value), (Some(n), Some(e)) if n == *e as f64);
                by_enum
                    || case
                        .as_ref()
                        .and_then(|c| c.read(&self.board).ok())
                        .is_some_and(|c| switch_equal(&variable, &c))
            })
            .map(|p| p as u32)
    }
}

/// BehaviorTree.CPP's `CheckStringEquality`: equal text, or equal as numbers.
fn switch_equal(a: &str, b: &str) -> bool {
    if a == b {
        return true;
    }
    match (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
        (Ok(x), Ok(y)) => (x - y).abs() <= f64::from(f32::EPSILON),
        _ => false,
    }
}
