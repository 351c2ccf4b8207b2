//! SkipUnlessUpdated and WaitValueUpdate: decorators that run their child when a blackboard
//! entry was written since they last looked (BehaviorTree.CPP 4.10's
//! `EntryUpdatedDecorator`), else SKIPPED or RUNNING.
//!
//! Every write or unset of an entry counts (BehaviorTree.CPP's `sequence_id`); a node
//! remembers the count it saw last, so "updated" means "written since this node last looked".

use interfaces::NodeStatus;

use super::{Behavior, Builtin, NodeType};
use crate::blackboard::SlotId;
use crate::model::NodeModel;
use crate::tree::Tree;

pub(crate) struct EntryUpdated;

/// The watched entry, the write count last seen, what to return when it was not written
/// since, and whether the child is running.
#[derive(Debug)]
pub(crate) struct EntryUpdatedState {
    pub entry: SlotId,
    pub seen: u64,
    pub if_not_updated: NodeStatus,
    pub child_running: bool,
}

impl NodeType for EntryUpdated {
    type State = Box<EntryUpdatedState>;

    fn builtins() -> Vec<Builtin> {
        vec![
            entry_updated(
                "SkipUnlessUpdated",
                "Runs the child if the entry was written since it last looked, else SKIPPED",
                NodeStatus::Skipped,
            ),
            entry_updated(
                "WaitValueUpdate",
                "RUNNING until the entry is written, then runs the child",
                NodeStatus::Running,
            ),
        ]
    }

    /// SKIPPED or RUNNING while the entry was not written since the node last looked;
    /// otherwise the child runs, to completion.
    fn tick(tree: &mut Tree, id: u32) -> NodeStatus {
        let child = tree.child(id, 0);
        let s = tree.state::<Self>(id);
        if !s.child_running {
            let (entry, mut seen) = (s.entry, s.seen);
            let updated = tree.entry_written_since(entry, &mut seen);
            let s = tree.state::<Self>(id);
            s.seen = seen;
            if !updated {
                let status = s.if_not_updated;
                if status == NodeStatus::Running {
                    // Writes happen during ticks: one later in this tick re-ticks at once.
                    tree.watches.push((entry, seen));
                    tree.set_status(id, NodeStatus::Running);
                }
                return status;
            }
        }
        tree.set_status(id, NodeStatus::Running);
        let status = tree.execute(child);
        tree.state::<Self>(id).child_running = status == NodeStatus::Running;
        match status {
            NodeStatus::Running | NodeStatus::Skipped => {}
            NodeStatus::Failure => {
                tree.fail_from(id, child);
                tree.halt_child(child);
            }
            _ => tree.halt_child(child),
        }
        status
    }

    fn halt(tree: &mut Tree, id: u32) {
        tree.state::<Self>(id).child_running = false;
        tree.reset_children(id);
    }
}

fn entry_updated(id: &str, description: &str, if_not_updated: NodeStatus) -> Builtin {
    Builtin::new(
        NodeModel::decorator(id)
            .describe(description)
            .input::<String>("entry", "the blackboard entry, `key` or `{key}`"),
        move |c| {
            Behavior::EntryUpdated(Box::new(EntryUpdatedState {
                entry: c.key_port("entry"),
                seen: 0,
                if_not_updated,
                child_running: false,
            }))
        },
    )
}

impl Tree {
    /// Notes the entry's write count; whether it changed since `seen`.
    pub(crate) fn entry_written_since(&self, entry: SlotId, seen: &mut u64) -> bool {
        let current = self.board.shared.lock().write_count(entry);
        std::mem::replace(seen, current) != current
    }

    /// Whether an entry a waiting node watches was written after it looked in this tick.
    pub(crate) fn watched_entry_written(&self) -> bool {
        if self.watches.is_empty() {
            return false;
        }
        let data = self.board.shared.lock();
        self.watches
            .iter()
            .any(|(entry, seen)| data.write_count(*entry) != *seen)
    }
}
