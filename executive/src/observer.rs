//! Observers: every status transition and blackboard write, with the tree clock's time.
//!
//! With no observer attached the tree does not even build these records. An observer that
//! takes transitions one by one costs a virtual call per transition; one that takes a tick's
//! [`TickJournal`] at once (the monitor publisher) costs an 8-byte push per transition and one
//! call per tick. Time stamps are the tick's, read once per tick.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use interfaces::NodeStatus;

use crate::tree::NodeInfo;
use crate::value::Value;

/// A node changed status.
#[derive(Clone, Copy)]
pub struct Transition<'a> {
    /// The node's uid.
    pub uid: u32,
    /// Status before.
    pub previous: NodeStatus,
    /// Status now (`Skipped` is reported although the node stays IDLE, as in BehaviorTree.CPP).
    pub status: NodeStatus,
    /// Why it failed, when it failed with a reason.
    pub reason: Option<&'a str>,
    /// Tree clock time of the tick.
    pub stamp: Duration,
    pub(crate) nodes: &'a [NodeInfo],
}

impl std::fmt::Debug for Transition<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Transition")
            .field("uid", &self.uid)
            .field("path", &self.path())
            .field("previous", &self.previous)
            .field("status", &self.status)
            .field("reason", &self.reason)
            .field("stamp", &self.stamp)
            .finish()
    }
}

impl<'a> Transition<'a> {
    /// The node's full path (looked up only when asked, to keep observers cheap).
    pub fn path(&self) -> &'a str {
        self.nodes.get(self.uid as usize).map_or("", |n| &n.path)
    }
}

/// A blackboard entry was written (or removed: `value` is `None`).
#[derive(Debug, Clone, Copy)]
pub struct BlackboardWrite<'a> {
    /// `/` for the root, the subtree path otherwise.
    pub scope: &'a str,
    /// The key.
    pub key: &'a str,
    /// The new value.
    pub value: Option<&'a Value>,
    /// Tree clock time of the tick.
    pub stamp: Duration,
}

/// One status transition as a [`TickJournal`] holds it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JournalEntry {
    /// The node's uid.
    pub uid: u32,
    /// Status before.
    pub previous: NodeStatus,
    /// Status now.
    pub status: NodeStatus,
}

/// The transitions of one tick (or of a halt from outside a tick), in the order they
/// happened, for observers that take them at once (see [`Observer::takes_journal`]).
#[derive(Debug, Default)]
pub struct TickJournal {
    pub(crate) entries: Vec<JournalEntry>,
    pub(crate) reasons: Vec<(u32, Arc<str>)>,
    pub(crate) stamp: Duration,
}

impl TickJournal {
    /// The transitions, in order.
    pub fn entries(&self) -> &[JournalEntry] {
        &self.entries
    }

    /// `(index into entries, reason)` of the transitions to FAILURE that carry a reason.
    pub fn reasons(&self) -> &[(u32, Arc<str>)] {
        &self.reasons
    }

    /// Tree clock time of the tick.
    pub fn stamp(&self) -> Duration {
        self.stamp
    }

    #[inline]
    pub(crate) fn push(&mut self, entry: JournalEntry, reason: Option<&Arc<str>>) {
        if let Some(reason) = reason {
            self.reasons
                .push((self.entries.len() as u32, Arc::clone(reason)));
        }
        self.entries.push(entry);
    }

    pub(crate) fn clear(&mut self) {
        self.entries.clear();
        self.reasons.clear();
    }
}

/// Sees what happens in a tree; attach with [`Tree::attach_observer`](crate::Tree::attach_observer).
pub trait Observer: Send {
    /// A node changed status (not called for an observer that [takes the journal](Self::takes_journal)).
    fn on_transition(&mut self, _transition: &Transition<'_>) {}
    /// A blackboard entry was written.
    fn on_blackboard_write(&mut self, _write: &BlackboardWrite<'_>) {}
    /// A tick (or a halt from outside a tick) is over: observers that batch what they saw
    /// hand the batch on here, so nothing waits while the tree sleeps.
    fn on_tick_end(&mut self) {}
    /// True for an observer that takes each tick's transitions at once, in
    /// [`on_tick_journal`](Self::on_tick_journal), instead of one by one: asked once, when it
    /// is attached.
    fn takes_journal(&self) -> bool {
        false
    }
    /// The tick's transitions, before [`on_tick_end`](Self::on_tick_end); only for an observer
    /// that [takes the journal](Self::takes_journal).
    fn on_tick_journal(&mut self, _journal: &TickJournal) {}
}

impl<F: FnMut(&Transition<'_>) + Send> Observer for F {
    fn on_transition(&mut self, transition: &Transition<'_>) {
        self(transition)
    }
}

/// An owned copy of a [`Transition`].
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedTransition {
    /// The node's uid.
    pub uid: u32,
    /// Its path.
    pub path: String,
    /// Status before.
    pub previous: NodeStatus,
    /// Status now.
    pub status: NodeStatus,
    /// Failure reason.
    pub reason: Option<String>,
    /// Tree clock time.
    pub stamp: Duration,
}

/// An owned copy of a [`BlackboardWrite`], with the value as JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedWrite {
    /// Scope path.
    pub scope: String,
    /// Key.
    pub key: String,
    /// Value as JSON (`null` when removed).
    pub value: serde_json::Value,
}

#[derive(Debug, Default)]
struct LogData {
    transitions: Vec<RecordedTransition>,
    writes: Vec<RecordedWrite>,
}

/// Records everything it observes; clone it before attaching to read the records later.
#[derive(Debug, Clone, Default)]
pub struct TransitionLog {
    data: Arc<Mutex<LogData>>,
}

impl TransitionLog {
    /// An empty log.
    pub fn new() -> Self {
        Self::default()
    }

    /// Every transition so far.
    pub fn transitions(&self) -> Vec<RecordedTransition> {
        self.data
            .lock()
            .map(|d| d.transitions.clone())
            .unwrap_or_default()
    }

    /// Every blackboard write so far.
    pub fn writes(&self) -> Vec<RecordedWrite> {
        self.data
            .lock()
            .map(|d| d.writes.clone())
            .unwrap_or_default()
    }

    /// Transitions of the node at `path`, as `(previous, status)`.
    pub fn of(&self, path: &str) -> Vec<(NodeStatus, NodeStatus)> {
        self.transitions()
            .into_iter()
            .filter(|t| t.path == path)
            .map(|t| (t.previous, t.status))
            .collect()
    }
}

impl Observer for TransitionLog {
    fn on_transition(&mut self, t: &Transition<'_>) {
        if let Ok(mut d) = self.data.lock() {
            d.transitions.push(RecordedTransition {
                uid: t.uid,
                path: t.path().to_string(),
                previous: t.previous,
                status: t.status,
                reason: t.reason.map(str::to_string),
                stamp: t.stamp,
            });
        }
    }

    fn on_blackboard_write(&mut self, w: &BlackboardWrite<'_>) {
        if let Ok(mut d) = self.data.lock() {
            d.writes.push(RecordedWrite {
                scope: w.scope.to_string(),
                key: w.key.to_string(),
                value: w.value.map_or(serde_json::Value::Null, Value::to_json),
            });
        }
    }
}
