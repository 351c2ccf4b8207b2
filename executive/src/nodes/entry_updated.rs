//! WasEntryUpdated, SkipUnlessUpdated and WaitValueUpdate: nodes that react to writes of a
//! blackboard entry (BehaviorTree.CPP 4.10's `EntryUpdatedAction` and `EntryUpdatedDecorator`).
//!
//! Every write or unset of an entry counts (BehaviorTree.CPP's `sequence_id`); a node
//! remembers the count it saw last, so "updated" means "written since this node last looked".

use interfaces::NodeStatus;

use super::Behavior;
use super::controls::state;
use crate::blackboard::SlotId;
use crate::tree::Tree;

/// SkipUnlessUpdated and WaitValueUpdate: the watched entry, the write count last seen, what
/// to return when it was not written since, and whether the child is running.
#[derive(Debug)]
pub(crate) struct EntryUpdatedState {
    pub entry: SlotId,
    pub seen: u64,
    pub if_not_updated: NodeStatus,
    pub child_running: bool,
}

impl Tree {
    /// Notes the entry's write count; whether it changed since `seen`.
    fn entry_written_since(&self, entry: SlotId, seen: &mut u64) -> bool {
        let current = self.board.shared.lock().write_count(entry);
        std::mem::replace(seen, current) != current
    }

    /// WasEntryUpdated: SUCCESS if the entry was written since this node last ran.
    pub(crate) fn tick_was_entry_updated(&mut self, id: u32) -> NodeStatus {
        let Behavior::WasEntryUpdated { entry, seen } = self.nodes[id as usize].behavior else {
            return NodeStatus::Failure;
        };
        let mut seen = seen;
        let updated = self.entry_written_since(entry, &mut seen);
        if let Behavior::WasEntryUpdated { seen: s, .. } = &mut self.nodes[id as usize].behavior {
            *s = seen;
        }
        if updated {
            return NodeStatus::Success;
        }
        let key = self.board.layout.describe(entry);
        self.fail_with(
            id,
            &format!("entry `{key}` was not written since it last looked"),
        );
        NodeStatus::Failure
    }

    /// SkipUnlessUpdated (SKIPPED) and WaitValueUpdate (RUNNING) while the entry was not
    /// written since the node last looked; otherwise the child runs, to completion.
    pub(crate) fn tick_entry_updated(&mut self, id: u32) -> NodeStatus {
        let child = self.child(id, 0);
        let s = state!(self, id, EntryUpdated);
        if !s.child_running {
            let (entry, mut seen) = (s.entry, s.seen);
            let updated = self.entry_written_since(entry, &mut seen);
            let s = state!(self, id, EntryUpdated);
            s.seen = seen;
            if !updated {
                let status = s.if_not_updated;
                if status == NodeStatus::Running {
                    // Writes happen during ticks: one later in this tick re-ticks at once.
                    self.watches.push((entry, seen));
                    self.set_status(id, NodeStatus::Running);
                }
                return status;
            }
        }
        self.set_status(id, NodeStatus::Running);
        let status = self.execute(child);
        state!(self, id, EntryUpdated).child_running = status == NodeStatus::Running;
        match status {
            NodeStatus::Running | NodeStatus::Skipped => {}
            NodeStatus::Failure => {
                self.fail_from(id, child);
                self.halt_child(child);
            }
            _ => self.halt_child(child),
        }
        status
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
