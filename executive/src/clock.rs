//! The injected clock: wall time by default, simulated or manual time in simulation and tests.
//!
//! Timeout, Delay, Sleep, test nodes and leaves (through their context) read time only from
//! here, so a tree run against the simulator follows simulated time.

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};
use std::time::{Duration, Instant};

use futures::future::BoxFuture;

/// A source of time. Times are durations since the clock's epoch (its start, or the
/// simulation's t = 0).
pub trait Clock: Send + Sync + 'static {
    /// The current time.
    fn now(&self) -> Duration;
    /// A future that completes once `now() >= deadline`.
    fn sleep_until(&self, deadline: Duration) -> BoxFuture<'static, ()>;
}

/// Wall time, starting at zero when the clock is made; sleeps use tokio's timer, so a tree on
/// this clock runs inside a tokio runtime with time enabled.
#[derive(Debug, Clone)]
pub struct WallClock {
    start: Instant,
}

impl WallClock {
    /// A wall clock whose epoch is now.
    pub fn new() -> Self {
        Self {
            start: Instant::now(),
        }
    }
}

impl Default for WallClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for WallClock {
    fn now(&self) -> Duration {
        self.start.elapsed()
    }

    fn sleep_until(&self, deadline: Duration) -> BoxFuture<'static, ()> {
        match self.start.checked_add(deadline) {
            Some(at) => Box::pin(tokio::time::sleep_until(tokio::time::Instant::from_std(at))),
            // Beyond what an Instant can hold: never.
            None => Box::pin(std::future::pending()),
        }
    }
}

#[derive(Debug, Default)]
struct ManualState {
    now: Duration,
    next_id: u64,
    waiters: std::collections::HashMap<u64, (Duration, Waker)>,
}

/// A clock that moves only when told to: the simulator's clock (call [`ManualClock::set`]
/// on every simulated state message) or a test's clock (call [`ManualClock::advance`]).
///
/// ```
/// use std::time::Duration;
/// use executive::{Clock, ManualClock};
/// let clock = ManualClock::new();
/// clock.advance(Duration::from_millis(250));
/// assert_eq!(clock.now(), Duration::from_millis(250));
/// ```
#[derive(Debug, Clone, Default)]
pub struct ManualClock {
    state: Arc<Mutex<ManualState>>,
}

impl ManualClock {
    /// A clock at t = 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Moves time forward by `step` and wakes every sleeper whose deadline has passed.
    pub fn advance(&self, step: Duration) {
        let now = self.now() + step;
        self.set(now);
    }

    /// Sets the time (ignored if it would go backwards) and wakes due sleepers.
    pub fn set(&self, now: Duration) {
        let due: Vec<Waker> = {
            let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
            if now > s.now {
                s.now = now;
            }
            let current = s.now;
            let due_ids: Vec<u64> = s
                .waiters
                .iter()
                .filter(|(_, (t, _))| *t <= current)
                .map(|(id, _)| *id)
                .collect();
            due_ids
                .into_iter()
                .filter_map(|id| s.waiters.remove(&id))
                .map(|(_, w)| w)
                .collect()
        };
        for waker in due {
            waker.wake();
        }
    }

    /// How many futures are sleeping on this clock.
    pub fn sleepers(&self) -> usize {
        self.state.lock().map(|s| s.waiters.len()).unwrap_or(0)
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Duration {
        self.state.lock().map(|s| s.now).unwrap_or_default()
    }

    fn sleep_until(&self, deadline: Duration) -> BoxFuture<'static, ()> {
        let id = {
            let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
            s.next_id += 1;
            s.next_id
        };
        Box::pin(ManualSleep {
            state: Arc::clone(&self.state),
            deadline,
            id,
        })
    }
}

struct ManualSleep {
    state: Arc<Mutex<ManualState>>,
    deadline: Duration,
    id: u64,
}

impl Drop for ManualSleep {
    fn drop(&mut self) {
        if let Ok(mut s) = self.state.lock() {
            s.waiters.remove(&self.id);
        }
    }
}

impl Future for ManualSleep {
    type Output = ();

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
        if s.now >= self.deadline {
            return Poll::Ready(());
        }
        let id = self.id;
        let deadline = self.deadline;
        match s.waiters.get_mut(&id) {
            Some((_, w)) if w.will_wake(cx.waker()) => {}
            Some((_, w)) => *w = cx.waker().clone(),
            None => {
                s.waiters.insert(id, (deadline, cx.waker().clone()));
            }
        }
        Poll::Pending
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn manual_sleep_completes_when_time_is_advanced() {
        let clock = ManualClock::new();
        let sleeper = tokio::spawn(clock.sleep_until(Duration::from_secs(2)));
        tokio::task::yield_now().await;
        clock.advance(Duration::from_secs(1));
        tokio::task::yield_now().await;
        assert!(!sleeper.is_finished());
        clock.advance(Duration::from_secs(1));
        assert!(
            tokio::time::timeout(Duration::from_secs(5), sleeper)
                .await
                .is_ok()
        );
    }
}
