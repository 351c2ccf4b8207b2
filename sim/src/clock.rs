//! The simulated clock: jumps by each command's duration at once, and between commands runs
//! at `speed ×` wall time (0 freezes it). Cloned handles share one clock.

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// The fastest simulated clock, simulated seconds per wall second (`sim.speed`, `--speed`):
/// faster, the wall time perception and planning take costs the task more simulated time than
/// the scenarios' time limits hold.
pub const MAX_SPEED: f64 = 10.0;

/// The longest time limit of a scenario, seconds (a day; `scenario.time_limit_s`).
pub const MAX_TIME_LIMIT_S: f64 = 86_400.0;

#[derive(Debug)]
struct ClockState {
    base_s: f64,
    base_wall: Instant,
    speed: f64,
}

/// A shared handle on the simulated clock.
///
/// ```
/// let clock = sim::Clock::new(0.0);
/// clock.advance(2.5);
/// assert_eq!(clock.now_s(), 2.5);
/// ```
#[derive(Debug, Clone)]
pub struct Clock {
    state: Arc<Mutex<ClockState>>,
}

impl Clock {
    /// A clock at 0 s running at `speed` simulated seconds per wall second.
    pub fn new(speed: f64) -> Self {
        Clock {
            state: Arc::new(Mutex::new(ClockState {
                base_s: 0.0,
                base_wall: Instant::now(),
                speed: if speed.is_finite() {
                    speed.max(0.0)
                } else {
                    0.0
                },
            })),
        }
    }

    fn lock(&self) -> MutexGuard<'_, ClockState> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The simulated time now, seconds.
    pub fn now_s(&self) -> f64 {
        let s = self.lock();
        s.base_s + s.speed * s.base_wall.elapsed().as_secs_f64()
    }

    /// Moves the clock forward by `duration_s` at once; returns the new time.
    pub fn advance(&self, duration_s: f64) -> f64 {
        let mut s = self.lock();
        let now = s.base_s + s.speed * s.base_wall.elapsed().as_secs_f64();
        s.base_s = now + duration_s.max(0.0);
        s.base_wall = Instant::now();
        s.base_s
    }

    /// Simulated seconds per wall second between commands.
    pub fn speed(&self) -> f64 {
        self.lock().speed
    }

    /// Changes the speed factor from now on.
    pub fn set_speed(&self, speed: f64) {
        let mut s = self.lock();
        let now = s.base_s + s.speed * s.base_wall.elapsed().as_secs_f64();
        s.base_s = now;
        s.base_wall = Instant::now();
        s.speed = if speed.is_finite() {
            speed.max(0.0)
        } else {
            0.0
        };
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn frozen_clock_moves_only_by_advance() {
        let c = Clock::new(0.0);
        std::thread::sleep(std::time::Duration::from_millis(5));
        assert_eq!(c.now_s(), 0.0);
        let shared = c.clone();
        shared.advance(1.5);
        assert_eq!(c.now_s(), 1.5);
    }

    #[test]
    fn running_clock_follows_speed() {
        let c = Clock::new(100.0);
        std::thread::sleep(std::time::Duration::from_millis(20));
        let t = c.now_s();
        assert!((2.0..60.0).contains(&t), "{t}");
    }
}
