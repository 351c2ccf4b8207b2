//! Parallel: every child ticked; success and failure thresholds decide.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType, PortArg};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct Parallel;

#[derive(Debug)]
pub(crate) struct ParallelState {
    pub success_count: PortArg<i64>,
    pub failure_count: PortArg<i64>,
    pub completed: Vec<bool>,
    pub successes: u32,
    pub failures: u32,
}

/// A threshold port's value for `n` children: negative counts from the end (-1: all).
pub(crate) fn threshold(value: i64, n: u32) -> i64 {
    if value < 0 {
        (i64::from(n) + value + 1).max(0)
    } else {
        value
    }
}

impl NodeType for Parallel {
    type State = Box<ParallelState>;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::control("Parallel")
                .describe("Ticks all children; thresholds decide")
                .input_default::<i64>(
                    "success_count",
                    "-1",
                    "children that must succeed (-1: all)",
                )
                .input_default::<i64>("failure_count", "1", "children that must fail (-1: all)"),
            |c| {
                Behavior::Parallel(Box::new(ParallelState {
                    success_count: c.arg("success_count"),
                    failure_count: c.arg("failure_count"),
                    completed: vec![false; c.children()],
                    successes: 0,
                    failures: 0,
                }))
            },
        )]
    }

    /// SUCCESS once `success_count` children succeeded, FAILURE once `failure_count` failed
    /// or success became impossible; the others are halted.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = tree.child_count(id);
        let p = tree.state::<Self>(id);
        let (sc, fc) = (p.success_count.clone(), p.failure_count.clone());
        let (sc, fc) = match (sc.read(&tree.board), fc.read(&tree.board)) {
            (Ok(s), Ok(f)) => (s, f),
            (Err(e), _) | (_, Err(e)) => {
                tree.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        let (need_success, need_failure) = (threshold(sc, n), threshold(fc, n));
        if i64::from(n) < need_success || i64::from(n) < need_failure {
            tree.fail_with(id, &format!("it has {n} children, fewer than its thresholds (success_count {sc}, failure_count {fc})"));
            return NodeStatus::Failure;
        }
        tree.set_status(id, NodeStatus::Running);
        let mut skipped = 0;
        for k in 0..n {
            let child = tree.child(id, k);
            if !tree.state::<Self>(id).completed[k as usize] {
                let status = tree.execute(child);
                let p = tree.state::<Self>(id);
                match status {
                    NodeStatus::Skipped => skipped += 1,
                    NodeStatus::Success => {
                        p.completed[k as usize] = true;
                        p.successes += 1;
                    }
                    NodeStatus::Failure => {
                        p.completed[k as usize] = true;
                        p.failures += 1;
                        tree.fail_from(id, child);
                    }
                    _ => {}
                }
            }
            let p = tree.state::<Self>(id);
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
                tree.reset_children(id);
                return result;
            }
        }
        if skipped == i64::from(n) {
            NodeStatus::Skipped
        } else {
            NodeStatus::Running
        }
    }

    fn halt(tree: &mut Tree, id: u32) {
        let p = tree.state::<Self>(id);
        p.completed.fill(false);
        p.successes = 0;
        p.failures = 0;
        tree.reset_children(id);
    }
}
