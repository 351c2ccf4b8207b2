//! Sequence and SequenceWithMemory: the children in order until one fails.

use interfaces::NodeStatus;

use super::{Builtin, NodeType, Stored};
use crate::model::NodeModel;
use crate::tree::Tree;

/// Sequence (`memory` false) and SequenceWithMemory.
pub(crate) struct Sequence;

/// The index state of Sequence, SequenceWithMemory and Fallback.
#[derive(Debug, Default, Clone)]
pub(crate) struct SeqState {
    pub index: u32,
    pub skipped: u32,
    pub memory: bool,
}

impl SeqState {
    /// A state at the first child.
    pub fn new(memory: bool) -> Self {
        Self {
            memory,
            ..Self::default()
        }
    }

    /// Child `index` skipped: on to the next.
    pub fn skip(&mut self) {
        self.index += 1;
        self.skipped += 1;
    }

    /// A pass over all `n` children ended: back at the first; whether every child was
    /// skipped.
    pub fn finish_pass(&mut self, n: u32) -> bool {
        let all_skipped = self.skipped == n;
        self.index = 0;
        self.skipped = 0;
        all_skipped
    }

    /// Back at the first child (SequenceWithMemory keeps its index: after a halt it
    /// resumes where it was).
    pub fn halt(&mut self) {
        if !self.memory {
            self.index = 0;
        }
        self.skipped = 0;
    }
}

impl NodeType for Sequence {
    type State = SeqState;

    fn builtins() -> Vec<Builtin> {
        let model = |id, description| NodeModel::control(id).describe(description);
        vec![
            Builtin::new(
                model(
                    "Sequence",
                    "Ticks children in order; fails at the first failure",
                ),
                |_| super::Behavior::Sequence(SeqState::new(false)),
            ),
            Builtin::new(
                model(
                    "SequenceWithMemory",
                    "Sequence that does not restart children that already succeeded",
                ),
                |_| super::Behavior::Sequence(SeqState::new(true)),
            ),
        ]
    }

    /// The plain one restarts from the first child after a failure or a halt; the memory
    /// one retries the failed child and resumes after a halt. After a child that succeeded
    /// on its first tick, with children left, the memory one returns RUNNING and asks for an
    /// immediate re-tick (BehaviorTree.CPP 4.10's wake-up), so that an enclosing reactive
    /// node re-checks its conditions between the children.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let n = begin_tick::<Self>(tree, id);
        while let Some((index, child)) = current_child::<Self>(tree, id, n) {
            let first_tick = tree.status_of(child) == NodeStatus::Idle;
            match tree.execute(child) {
                NodeStatus::Running => return NodeStatus::Running,
                NodeStatus::Success if tree.state::<Self>(id).memory => {
                    let s = tree.state::<Self>(id);
                    s.index += 1;
                    if first_tick && s.index < n {
                        tree.retick = true;
                        return NodeStatus::Running;
                    }
                }
                NodeStatus::Failure => {
                    tree.fail_from(id, child);
                    if tree.state::<Self>(id).memory {
                        for k in index..n {
                            let c = tree.child(id, k);
                            tree.halt_child(c);
                        }
                    } else {
                        tree.reset_children(id);
                        tree.state::<Self>(id).index = 0;
                    }
                    return NodeStatus::Failure;
                }
                NodeStatus::Skipped => tree.state::<Self>(id).skip(),
                _ => tree.state::<Self>(id).index += 1,
            }
        }
        end_tick::<Self>(tree, id, n, NodeStatus::Success)
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).halt();
        tree.reset_children(id);
    }
}

/// The start of a Sequence's or Fallback's tick: a new run counts its skipped children from
/// zero; the node is RUNNING; returns the number of children.
pub(crate) fn begin_tick<N: Stored<State = SeqState>>(tree: &mut Tree, id: u32) -> u32 {
    if !matches!(tree.status_of(id), NodeStatus::Running) {
        tree.state::<N>(id).skipped = 0;
    }
    tree.set_status(id, NodeStatus::Running);
    tree.child_count(id)
}

/// The end of a pass of a Sequence or Fallback over all `n` children: back at the first,
/// the children reset; SKIPPED if every child was skipped, else `status`.
pub(crate) fn end_tick<N: Stored<State = SeqState>>(
    tree: &mut Tree,
    id: u32,
    n: u32,
    status: NodeStatus,
) -> NodeStatus {
    let all_skipped = tree.state::<N>(id).finish_pass(n);
    tree.reset_children(id);
    if all_skipped {
        NodeStatus::Skipped
    } else {
        status
    }
}

/// The child a Sequence or Fallback is at, with its index; `None` past the last of `n`.
#[inline]
pub(crate) fn current_child<N: Stored<State = SeqState>>(
    tree: &mut Tree,
    id: u32,
    n: u32,
) -> Option<(u32, u32)> {
    let index = tree.state::<N>(id).index;
    (index < n).then(|| (index, tree.child(id, index)))
}
