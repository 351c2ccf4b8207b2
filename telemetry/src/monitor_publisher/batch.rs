//! The ticking side of the monitor publisher: an [`Observer`] that takes each tick's
//! [`TickJournal`] into a compact batch and hands the batch to a bounded queue at the end of
//! the tick.
//!
//! A transition costs the tree an 8-byte push into its journal (no virtual call, no
//! allocation, no lock) and this observer an 8-byte copy; the tick's stamp is stored once per
//! tick and failure reasons beside the batch. At the end of a tick the batch goes to the queue
//! under its lock, which the publishing task holds only to move the queue out or put a few
//! emptied batches back (so the tick waits for no publishing, and the last tick's batch is never
//! left behind); past the queue's capacity the batch is dropped and counted. Sequence numbers
//! are given at observation time, so the receivers see a gap where messages were dropped.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use executive::{BlackboardWrite, JournalEntry, Observer, TickJournal};

/// A blackboard write, owned.
#[derive(Debug, Clone)]
pub(crate) struct PendingWrite {
    pub sequence: u64,
    pub stamp: Duration,
    pub scope: String,
    pub key: String,
    pub value_json: String,
}

/// What one or more ticks produced, in columns.
#[derive(Debug, Default)]
pub(crate) struct Batch {
    /// Sequence number of `transitions[0]`; the others follow without gaps.
    pub first_sequence: u64,
    pub transitions: Vec<JournalEntry>,
    /// `(index of the first transition with this stamp, stamp)`, increasing indices.
    pub stamps: Vec<(u32, Duration)>,
    /// `(index, reason)` of the transitions to FAILURE that carry a reason.
    pub reasons: Vec<(u32, Arc<str>)>,
    pub writes: Vec<PendingWrite>,
}

impl Batch {
    fn is_empty(&self) -> bool {
        self.transitions.is_empty() && self.writes.is_empty()
    }

    fn clear(&mut self) {
        self.transitions.clear();
        self.stamps.clear();
        self.reasons.clear();
        self.writes.clear();
    }

    /// Every transition with its sequence number, stamp and reason.
    pub fn for_each_transition(
        &self,
        mut f: impl FnMut(u64, Duration, &JournalEntry, Option<&str>),
    ) {
        let mut stamp_at = 0;
        let mut reason_at = 0;
        for (i, t) in self.transitions.iter().enumerate() {
            let i = i as u32;
            while self.stamps.get(stamp_at + 1).is_some_and(|(k, _)| *k <= i) {
                stamp_at += 1;
            }
            let stamp = self.stamps.get(stamp_at).map_or(Duration::ZERO, |s| s.1);
            let reason = match self.reasons.get(reason_at) {
                Some((k, r)) if *k == i => {
                    reason_at += 1;
                    Some(&**r)
                }
                _ => None,
            };
            f(self.first_sequence + u64::from(i), stamp, t, reason);
        }
    }
}

/// Batches waiting for the publishing task, plus emptied ones to reuse.
#[derive(Debug, Default)]
pub(crate) struct Queue {
    pub batches: VecDeque<Batch>,
    /// Transitions and writes in `batches`.
    pub queued: usize,
    pub spare: Vec<Batch>,
}

/// What the observer and the publishing task share.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    pub queue: Mutex<Queue>,
    pub wake: tokio::sync::Notify,
    pub closing: AtomicBool,
    pub dropped_transitions: AtomicU64,
    pub dropped_writes: AtomicU64,
}

impl Shared {
    /// Takes every queued batch (the task's side).
    pub fn take(&self) -> VecDeque<Batch> {
        match self.queue.lock() {
            Ok(mut q) => {
                q.queued = 0;
                std::mem::take(&mut q.batches)
            }
            Err(_) => VecDeque::new(),
        }
    }

    /// Gives published batches back for reuse.
    pub fn recycle(&self, batches: impl IntoIterator<Item = Batch>) {
        // Emptied before the lock is taken: the observer's hand-over waits for it.
        let emptied: Vec<Batch> = batches
            .into_iter()
            .take(8)
            .map(|mut b| {
                b.clear();
                b
            })
            .collect();
        if let Ok(mut q) = self.queue.lock() {
            for b in emptied {
                if q.spare.len() < 8 {
                    q.spare.push(b);
                }
            }
        }
    }

    /// Transitions and writes dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped_transitions.load(Ordering::Relaxed)
            + self.dropped_writes.load(Ordering::Relaxed)
    }
}

/// The [`Observer`] of a [`MonitorPublisher`](crate::MonitorPublisher): attach it with
/// [`Tree::attach_observer`](executive::Tree::attach_observer).
#[derive(Debug)]
pub struct MonitorObserver {
    shared: Arc<Shared>,
    batch: Batch,
    capacity: usize,
    next_write_sequence: u64,
}

impl MonitorObserver {
    pub(crate) fn new(shared: Arc<Shared>, capacity: usize) -> Self {
        Self {
            shared,
            batch: Batch::default(),
            capacity: capacity.max(1),
            next_write_sequence: 0,
        }
    }

    fn pending(&self) -> usize {
        self.batch.transitions.len() + self.batch.writes.len()
    }

    /// Starts a new batch after the current one was handed over or dropped: its transitions
    /// are numbered from where the last one ended.
    fn next_batch(&mut self) {
        let sequence = self.batch.first_sequence + self.batch.transitions.len() as u64;
        self.batch.clear();
        self.batch.first_sequence = sequence;
    }

    /// Drops the local batch, counting what it held.
    fn drop_batch(&mut self) {
        let s = &self.shared;
        s.dropped_transitions
            .fetch_add(self.batch.transitions.len() as u64, Ordering::Relaxed);
        s.dropped_writes
            .fetch_add(self.batch.writes.len() as u64, Ordering::Relaxed);
        self.next_batch();
    }

    /// Moves the local batch to the queue if it has room. The lock is taken even when the
    /// publishing task holds it: the task holds it only to move the queue out or to put a few
    /// emptied batches back, and a batch kept for the next tick would be lost after the last.
    fn hand_over(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let Ok(mut queue) = self.shared.queue.lock() else {
            self.drop_batch();
            return;
        };
        if queue.queued + self.pending() > self.capacity {
            drop(queue);
            self.drop_batch();
            return;
        }
        let mut fresh = queue.spare.pop().unwrap_or_default();
        fresh.first_sequence = self.batch.first_sequence + self.batch.transitions.len() as u64;
        let was_empty = queue.batches.is_empty();
        queue.queued += self.pending();
        queue
            .batches
            .push_back(std::mem::replace(&mut self.batch, fresh));
        drop(queue);
        if was_empty {
            self.shared.wake.notify_one();
        }
    }
}

impl Observer for MonitorObserver {
    fn takes_journal(&self) -> bool {
        true
    }

    fn on_tick_journal(&mut self, journal: &TickJournal) {
        if journal.entries().is_empty() {
            return;
        }
        let b = &mut self.batch;
        let base = b.transitions.len() as u32;
        // One stamp per tick: every transition of a tick carries the tick's time.
        if b.stamps.last().is_none_or(|s| s.1 != journal.stamp()) {
            b.stamps.push((base, journal.stamp()));
        }
        b.reasons.extend(
            journal
                .reasons()
                .iter()
                .map(|(i, reason)| (base + i, Arc::clone(reason))),
        );
        b.transitions.extend_from_slice(journal.entries());
    }

    fn on_blackboard_write(&mut self, w: &BlackboardWrite<'_>) {
        self.batch.writes.push(PendingWrite {
            sequence: self.next_write_sequence,
            stamp: w.stamp,
            scope: w.scope.to_string(),
            key: w.key.to_string(),
            value_json: crate::monitoring::value_json(w.value),
        });
        self.next_write_sequence += 1;
    }

    fn on_tick_end(&mut self) {
        self.hand_over();
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::NodeStatus;

    fn packed(uid: u32, status: NodeStatus) -> JournalEntry {
        JournalEntry {
            uid,
            previous: NodeStatus::Idle,
            status,
        }
    }

    #[test]
    fn columns_give_each_transition_its_sequence_stamp_and_reason() {
        let batch = Batch {
            first_sequence: 10,
            transitions: vec![
                packed(0, NodeStatus::Running),
                packed(1, NodeStatus::Failure),
                packed(2, NodeStatus::Running),
                packed(3, NodeStatus::Failure),
            ],
            stamps: vec![(0, Duration::from_millis(5)), (2, Duration::from_millis(9))],
            reasons: vec![(3, "too wide".into())],
            writes: Vec::new(),
        };
        let mut seen = Vec::new();
        batch.for_each_transition(|seq, stamp, t, reason| {
            seen.push((seq, stamp.as_millis(), t.uid, reason.map(str::to_owned)));
        });
        assert_eq!(
            seen,
            [
                (10, 5, 0, None),
                (11, 5, 1, None),
                (12, 9, 2, None),
                (13, 9, 3, Some("too wide".to_owned())),
            ]
        );
    }
}
