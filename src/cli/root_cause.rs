//! The root cause of a failed run: the earliest leaf failure that nothing recovered (no node
//! above the leaf succeeded after it), with its message. The tree's own failure chain follows
//! the last fallback down to its last failing child; the root cause is the failure that set
//! the fallbacks off (a grasp that slipped, not the re-plan that found nothing after it).

use std::sync::{Arc, Mutex};

use executive::{NodeDescription, NodeKind, NodeStatus, Observer, Transition};

/// Watches a tree for failing leaves; attach it with `Tree::attach_observer`.
#[derive(Debug)]
pub struct LeafFailures {
    /// Per uid: an action or a condition.
    leaf: Vec<bool>,
    /// Per uid: its parent.
    parent: Vec<Option<u32>>,
    failures: Arc<Mutex<Vec<(u32, String)>>>,
}

/// The unrecovered leaf failures a [`LeafFailures`] saw, shared with it.
#[derive(Debug, Clone, Default)]
pub struct UnrecoveredFailures(Arc<Mutex<Vec<(u32, String)>>>);

impl LeafFailures {
    /// An observer for a tree with these nodes, and the handle that reads what it saw.
    pub fn new(nodes: &[NodeDescription]) -> (LeafFailures, UnrecoveredFailures) {
        let mut leaf = vec![false; nodes.len()];
        let mut parent = vec![None; nodes.len()];
        for n in nodes {
            let i = n.uid as usize;
            if i < leaf.len() {
                leaf[i] = matches!(n.kind, NodeKind::Action | NodeKind::Condition);
                parent[i] = n.parent;
            }
        }
        let handle = UnrecoveredFailures::default();
        let observer = LeafFailures {
            leaf,
            parent,
            failures: Arc::clone(&handle.0),
        };
        (observer, handle)
    }

    /// True when node `ancestor` is `uid` or above it.
    fn is_at_or_above(&self, ancestor: u32, uid: u32) -> bool {
        let mut at = Some(uid);
        for _ in 0..self.parent.len() {
            match at {
                Some(a) if a == ancestor => return true,
                Some(a) => at = self.parent.get(a as usize).copied().flatten(),
                None => return false,
            }
        }
        false
    }
}

impl Observer for LeafFailures {
    fn on_transition(&mut self, t: &Transition<'_>) {
        let Ok(mut failures) = self.failures.lock() else {
            return;
        };
        match t.status {
            NodeStatus::Success => failures.retain(|(leaf, _)| !self.is_at_or_above(t.uid, *leaf)),
            NodeStatus::Failure if self.leaf.get(t.uid as usize) == Some(&true) => {
                if let Some(reason) = t.reason {
                    failures.push((t.uid, reason.to_owned()));
                }
            }
            _ => {}
        }
    }
}

impl UnrecoveredFailures {
    /// The run's root cause: the earliest unrecovered leaf failure, else the tree's failure
    /// `chain`.
    pub fn root_cause(&self, chain: Option<String>) -> Option<String> {
        let first = self
            .0
            .lock()
            .ok()
            .and_then(|f| f.first().map(|(_, r)| r.clone()));
        chain.map(|c| first.unwrap_or(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_earliest_unrecovered_failure_is_the_cause() {
        let handle = UnrecoveredFailures::default();
        let chain = Some("grasp/any arm may grasp returned FAILURE".to_owned());
        assert_eq!(handle.root_cause(chain.clone()), chain);
        if let Ok(mut f) = handle.0.lock() {
            f.push((
                3,
                "grasp/ExecuteGrasp failed: the object slipped out".to_owned(),
            ));
            f.push((5, "grasp/PlanGrasp failed: no feasible grasp".to_owned()));
        }
        assert_eq!(
            handle.root_cause(chain).as_deref(),
            Some("grasp/ExecuteGrasp failed: the object slipped out")
        );
        assert_eq!(
            handle.root_cause(None),
            None,
            "no cause for a run that did not fail"
        );
    }
}
