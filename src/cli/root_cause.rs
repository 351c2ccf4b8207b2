//! The root cause of a failed run: the deepest failing leaf and its message. The tree's own
//! failure chain ends at a leaf when every node on it recorded the child that failed it; when
//! it ends at a control node instead (`… returned FAILURE`, e.g. a fallback whose last child
//! was a decorator), the cause is the last leaf that failed with a message before the end.

use std::sync::{Arc, Mutex};

use executive::{NodeDescription, NodeKind, NodeStatus, Observer, Transition};

/// Watches a tree for failing leaves; attach it with `Tree::attach_observer`.
#[derive(Debug)]
pub struct LeafFailures {
    /// Per uid: an action or a condition.
    leaf: Vec<bool>,
    last: Arc<Mutex<Option<String>>>,
}

/// The last leaf failure a [`LeafFailures`] saw, shared with it.
#[derive(Debug, Clone, Default)]
pub struct LastLeafFailure(Arc<Mutex<Option<String>>>);

impl LeafFailures {
    /// An observer for a tree with these nodes, and the handle that reads what it saw.
    pub fn new(nodes: &[NodeDescription]) -> (LeafFailures, LastLeafFailure) {
        let mut leaf = vec![false; nodes.len()];
        for n in nodes {
            if let Some(l) = leaf.get_mut(n.uid as usize) {
                *l = matches!(n.kind, NodeKind::Action | NodeKind::Condition);
            }
        }
        let handle = LastLeafFailure::default();
        let observer = LeafFailures {
            leaf,
            last: Arc::clone(&handle.0),
        };
        (observer, handle)
    }
}

impl Observer for LeafFailures {
    fn on_transition(&mut self, t: &Transition<'_>) {
        if t.status != NodeStatus::Failure || self.leaf.get(t.uid as usize) != Some(&true) {
            return;
        }
        if let (Some(reason), Ok(mut last)) = (t.reason, self.last.lock()) {
            *last = Some(reason.to_owned());
        }
    }
}

impl LastLeafFailure {
    /// The run's root cause from the tree's failure `chain`: the chain itself when it ends at
    /// a leaf's message, else the last leaf failure seen (the chain when there was none).
    pub fn root_cause(&self, chain: Option<String>) -> Option<String> {
        let leaf = self.0.lock().ok().and_then(|l| l.clone());
        match chain {
            Some(c) if c.ends_with(" returned FAILURE") => leaf.or(Some(c)),
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_ending_at_a_control_node_gives_way_to_the_last_failing_leaf() {
        let handle = LastLeafFailure::default();
        let chain = Some("grasp/any arm may grasp returned FAILURE".to_owned());
        assert_eq!(handle.root_cause(chain.clone()), chain);
        if let Ok(mut l) = handle.0.lock() {
            *l = Some("grasp/ExecuteGrasp failed: the object slipped out".to_owned());
        }
        assert_eq!(
            handle.root_cause(chain).as_deref(),
            Some("grasp/ExecuteGrasp failed: the object slipped out")
        );
        let leaf_chain = Some("pick/PlanGrasp failed: no feasible grasp".to_owned());
        assert_eq!(handle.root_cause(leaf_chain.clone()), leaf_chain);
        assert_eq!(handle.root_cause(None), None);
    }
}
