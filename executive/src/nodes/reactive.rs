//! ReactiveSequence and ReactiveFallback: every child from the first ticked again on every
//! tick, and the guards that keep two of their children from running at once.

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::model::NodeModel;
use crate::tree::{Guard, Tree};
use crate::xml::construct::Construct;

/// ReactiveSequence (`sequence`) and ReactiveFallback.
pub(crate) struct Reactive;

#[derive(Debug)]
pub(crate) struct ReactiveState {
    /// The child that returned RUNNING last.
    pub running: Option<u32>,
    pub sequence: bool,
}

impl NodeType for Reactive {
    type State = ReactiveState;

    fn builtins() -> Vec<Builtin> {
        vec![
            Builtin::new(
                NodeModel::control("ReactiveSequence")
                    .describe("Re-ticks every child from the first on every tick"),
                reactive(true),
            ),
            Builtin::new(
                NodeModel::control("ReactiveFallback")
                    .describe("Fallback that re-ticks every child from the first on every tick"),
                reactive(false),
            ),
        ]
    }

    /// Unlike BehaviorTree.CPP (its issue 1031), while a child other than the running one is
    /// ticked, a leaf that starts inside it first halts the running child (see
    /// [`Tree::fire_guards`]), so two children never run at once.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        if tree.status_of(id) == NodeStatus::Idle {
            tree.state::<Self>(id).running = None;
        }
        let sequence = tree.state::<Self>(id).sequence;
        tree.set_status(id, NodeStatus::Running);
        let n = tree.child_count(id);
        let mut all_skipped = true;
        for index in 0..n {
            let child = tree.child(id, index);
            let status = execute_guarded(tree, id, index, child);
            all_skipped &= status == NodeStatus::Skipped;
            match (status, sequence) {
                (NodeStatus::Running, _) => {
                    for k in (0..n).filter(|k| *k != index) {
                        let c = tree.child(id, k);
                        tree.halt_child(c);
                    }
                    tree.state::<Self>(id).running = Some(index);
                    return NodeStatus::Running;
                }
                (NodeStatus::Failure, true) => {
                    tree.fail_from(id, child);
                    tree.reset_children(id);
                    return NodeStatus::Failure;
                }
                (NodeStatus::Success, false) => {
                    tree.reset_children(id);
                    return NodeStatus::Success;
                }
                (NodeStatus::Failure, false) => tree.fail_from(id, child),
                (NodeStatus::Skipped, _) => tree.halt_child(child),
                _ => {}
            }
        }
        tree.reset_children(id);
        tree.state::<Self>(id).running = None;
        match (all_skipped, sequence) {
            (true, _) => NodeStatus::Skipped,
            (false, true) => NodeStatus::Success,
            (false, false) => NodeStatus::Failure,
        }
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).running = None;
        tree.reset_children(id);
    }
}

fn reactive(sequence: bool) -> impl Fn(&mut Construct<'_, '_>) -> Behavior + Send + Sync {
    move |_| {
        Behavior::Reactive(ReactiveState {
            running: None,
            sequence,
        })
    }
}

/// Ticks a child of a reactive node; while it is not the running child, the running
/// one is guarded: it is halted as soon as a leaf inside `child` starts.
fn execute_guarded(tree: &mut Tree, id: u32, index: u32, child: u32) -> NodeStatus {
    let running = tree.state::<Reactive>(id).running.filter(|r| *r != index);
    let Some(running) = running else {
        return tree.execute(child);
    };
    let guarded = tree.child(id, running);
    tree.guards.push(Guard {
        node: guarded,
        fired: false,
    });
    let status = tree.execute(child);
    if tree.guards.pop().is_some_and(|g| g.fired) {
        tree.state::<Reactive>(id).running = None;
    }
    status
}

impl Tree {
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
}
