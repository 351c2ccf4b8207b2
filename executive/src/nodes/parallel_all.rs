//! ParallelAll: every child run to completion; `max_failures` decides.

use interfaces::NodeStatus;

use super::parallel::threshold;
use super::{Behavior, Builtin, NodeType, PortArg};
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct ParallelAll;

#[derive(Debug)]
pub(crate) struct ParallelAllState {
    pub max_failures: PortArg<i64>,
    pub completed: Vec<bool>,
    pub failures: u32,
}

impl NodeType for ParallelAll {
    type State = Box<ParallelAllState>;

    fn builtins() -> Vec<Builtin> {
        vec![Builtin::new(
            NodeModel::control("ParallelAll")
                .describe("Runs all children to completion")
                .input_default::<i64>("max_failures", "1", "failures that make it fail (-1: all)"),
            |c| {
                Behavior::ParallelAll(Box::new(ParallelAllState {
                    max_failures: c.arg("max_failures"),
                    completed: vec![false; c.children()],
                    failures: 0,
                }))
            },
        )]
    }

    /// FAILURE if at least `max_failures` children failed, once all completed.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = tree.child_count(id);
        let max = tree.state::<Self>(id).max_failures.clone();
        let max = match max.read(&tree.board) {
            Ok(m) => threshold(m, n),
            Err(e) => {
                tree.fail_with(id, &e);
                return NodeStatus::Failure;
            }
        };
        if i64::from(n) < max {
            tree.fail_with(
                id,
                &format!("it has {n} children, fewer than max_failures {max}"),
            );
            return NodeStatus::Failure;
        }
        tree.set_status(id, NodeStatus::Running);
        let mut skipped = 0u32;
        for k in 0..n {
            if tree.state::<Self>(id).completed[k as usize] {
                continue;
            }
            let child = tree.child(id, k);
            let status = tree.execute(child);
            let p = tree.state::<Self>(id);
            match status {
                NodeStatus::Success => p.completed[k as usize] = true,
                NodeStatus::Failure => {
                    p.completed[k as usize] = true;
                    p.failures += 1;
                    tree.fail_from(id, child);
                }
                NodeStatus::Skipped => skipped += 1,
                _ => {}
            }
        }
        let p = tree.state::<Self>(id);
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
        tree.reset_children(id);
        if failed {
            NodeStatus::Failure
        } else {
            NodeStatus::Success
        }
    }

    fn halt(tree: &mut Tree, id: u32) {
        let p = tree.state::<Self>(id);
        p.completed.fill(false);
        p.failures = 0;
        tree.reset_children(id);
    }
}
