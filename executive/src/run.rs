//! The async tick loop: tick, await halted leaves' cleanups, sleep until a leaf's waker or
//! the earliest timer fires (or at a fixed tick rate), tick again.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use futures::task::ArcWake;
use interfaces::NodeStatus;

use crate::tree::Tree;

/// Wakes the tick loop; every leaf future is polled with a waker of this signal.
#[derive(Debug, Default)]
pub(crate) struct WakeSignal {
    pub notify: tokio::sync::Notify,
}

impl ArcWake for WakeSignal {
    fn wake_by_ref(arc_self: &Arc<Self>) {
        arc_self.notify.notify_one();
    }
}

/// How to run a tree.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Tick at this fixed period on the tree's clock instead of on wake-ups.
    pub tick_period: Option<Duration>,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// The root's final status (`Failure` when stopped).
    pub status: NodeStatus,
    /// The failure reason chain, when it failed.
    pub reason: Option<String>,
    /// Ticks of this run.
    pub ticks: u64,
    /// Tree clock time the run took.
    pub elapsed: Duration,
}

impl Tree {
    /// One tick of the root, synchronously. Cleanups of leaves halted during the tick may
    /// still be pending afterwards ([`Tree::finish_cleanups`] awaits them).
    pub fn tick_once(&mut self) -> NodeStatus {
        if self.nodes.is_empty() {
            return NodeStatus::Failure;
        }
        self.now = self.clock.now();
        self.next_deadline = None;
        self.retick = false;
        self.watches.clear();
        self.ticks += 1;
        let status = self.execute(0);
        if status == NodeStatus::Running && self.watched_entry_written() {
            self.retick = true;
        }
        self.end_observed_tick();
        status
    }

    /// Tells the observers that a tick or a halt is over.
    fn end_observed_tick(&mut self) {
        if self.observed {
            if !self.journal_observers.is_empty() {
                self.journal.stamp = self.now;
                for o in &mut self.journal_observers {
                    o.on_tick_journal(&self.journal);
                }
                self.journal.clear();
            }
            for o in self.observers.iter_mut().chain(&mut self.journal_observers) {
                o.on_tick_end();
            }
        }
    }

    /// Whether the last tick asked to be ticked again at once (a node yielded RUNNING to let
    /// the rest of the tree react, as BehaviorTree.CPP's `emitWakeUpSignal`).
    pub fn wants_retick(&self) -> bool {
        self.retick
    }

    /// The time at which the last tick asked to be ticked again (a timer), if any.
    pub fn next_deadline(&self) -> Option<Duration> {
        self.next_deadline
    }

    /// Whether cleanups of halted leaves are still running.
    pub fn cleanups_pending(&self) -> bool {
        !self.cleanups.is_empty()
    }

    /// Awaits the cleanups of halted leaves.
    pub async fn finish_cleanups(&mut self) {
        let pending = std::mem::take(&mut self.cleanups);
        futures::future::join_all(pending).await;
    }

    /// Ticks until the root is no longer RUNNING.
    pub async fn run(&mut self) -> RunOutcome {
        self.run_until(RunOptions::default(), std::future::pending::<()>())
            .await
    }

    /// Ticks until the root completes or `stop` resolves (then the tree is halted, its
    /// cleanups awaited, and the outcome is FAILURE "stopped").
    pub async fn run_until(
        &mut self,
        options: RunOptions,
        stop: impl Future<Output = ()>,
    ) -> RunOutcome {
        let start = self.clock.now();
        let first_tick = self.ticks;
        let mut stop = std::pin::pin!(stop);
        let status = loop {
            let tick_started = self.clock.now();
            let status = self.tick_once();
            if !self.cleanups.is_empty() {
                self.finish_cleanups().await;
                if status == NodeStatus::Running {
                    continue;
                }
            }
            if status != NodeStatus::Running {
                break status;
            }
            let wait = self.next_wait(&options, tick_started);
            tokio::select! {
                biased;
                () = &mut stop => {
                    self.halt().await;
                    return RunOutcome {
                        status: NodeStatus::Failure,
                        reason: Some("stopped before the tree completed".to_string()),
                        ticks: self.ticks - first_tick,
                        elapsed: self.clock.now().saturating_sub(start),
                    };
                }
                () = wait => {}
            }
        };
        RunOutcome {
            status,
            reason: (status == NodeStatus::Failure)
                .then(|| self.failure_reason(0))
                .flatten(),
            ticks: self.ticks - first_tick,
            elapsed: self.clock.now().saturating_sub(start),
        }
    }

    /// What to wait for before the next tick; owns its parts, so the tree is not borrowed
    /// while it waits.
    fn next_wait(
        &self,
        options: &RunOptions,
        tick_started: Duration,
    ) -> impl Future<Output = ()> + Send + 'static {
        let clock = Arc::clone(&self.clock);
        let wake = Arc::clone(&self.wake);
        let period = options.tick_period;
        let retick = self.retick;
        let deadline = self.next_deadline;
        async move {
            if let Some(period) = period {
                clock.sleep_until(tick_started.saturating_add(period)).await;
                return;
            }
            if retick {
                tokio::task::yield_now().await;
                return;
            }
            let woken = wake.notify.notified();
            match deadline {
                Some(deadline) => {
                    let timer = clock.sleep_until(deadline);
                    tokio::select! {
                        () = woken => {}
                        () = timer => {}
                    }
                }
                None => woken.await,
            }
        }
    }

    /// Halts every running node and awaits their cleanups (the user's stop).
    pub async fn halt(&mut self) {
        self.halt_root();
        self.end_observed_tick();
        self.finish_cleanups().await;
    }
}
