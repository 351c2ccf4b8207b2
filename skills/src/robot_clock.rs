//! The robot's clock as the executive's clock, for trees that run in another process than the
//! robot (`mantis exec` against `mantis sim` or a real driver).
//!
//! The driver stamps every [`RobotState`] it publishes on `mantis/<robot>/robot/state` with its
//! own clock (`stamp_s`: simulated time in simulation). Between two states the clock
//! extrapolates: now = the latest stamp + the wall time since it arrived × the robot clock's
//! rate, estimated as the median of recent stamp-over-wall ratios, so the jumps of a simulator
//! (its clock leaps by a command's duration) do not distort it, and a frozen simulator (rate 0)
//! freezes the tree's time too. The time never goes backwards: a stamp older than the latest
//! (a late sample, or a driver restarted at 0) is ignored.
//!
//! An implausible stamp — not finite, negative, beyond [`MAX_STAMP_S`], or more than
//! [`MAX_LEAP_S`] ahead of the latest (a forged or corrupt state such as `stamp_s: 1e300`) —
//! is refused: counted ([`RobotClock::refused_stamps`]), logged, and the clock goes on.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use futures::future::BoxFuture;
use interfaces::zenoh::pubsub::Subscriber;
use interfaces::{CallError, RobotState, topics};
use tokio::sync::Notify;

use crate::error::SkillError;
use crate::link::RobotLink;

/// Longest wall-clock nap between two looks at the time while sleeping.
const MAX_NAP: Duration = Duration::from_millis(20);
/// Shortest wall interval between two states that counts as a rate sample.
const MIN_RATE_INTERVAL: Duration = Duration::from_millis(20);
/// Rate samples the median is taken over.
const RATE_WINDOW: usize = 15;
/// Rate samples needed before the estimate replaces the assumed rate.
const MIN_RATE_SAMPLES: usize = 3;
/// The rate assumed until enough samples arrived: a real robot's clock runs with the wall.
const ASSUMED_RATE: f64 = 1.0;
/// Pause between two state queries while the robot's queryable is not yet known.
const DISCOVERY_NAP: Duration = Duration::from_millis(50);
/// The latest time a robot's clock may show, seconds: 2^32 s, Unix time until 2106.
pub const MAX_STAMP_S: f64 = 4_294_967_296.0;
/// The longest forward leap between two stamps, seconds (a day): a simulator leaps by one
/// command's duration, a real robot's clock runs with the wall.
pub const MAX_LEAP_S: f64 = 86_400.0;

/// What a stamp did to the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stamp {
    /// It moved the clock.
    Moved,
    /// It is older than the latest (a late sample, or a restarted driver).
    Old,
    /// It is implausible; the count of refused stamps so far, this one included.
    Refused(u64),
}

/// The estimate behind [`RobotClock`]: the latest stamp, when it arrived, and the rate.
#[derive(Debug, Clone)]
pub(crate) struct ClockEstimate {
    latest_s: f64,
    latest_at: Instant,
    anchor_s: f64,
    anchor_at: Instant,
    rates: VecDeque<f64>,
    rate: f64,
    reported_s: f64,
    /// False until the first stamp arrived: that one starts the estimate afresh.
    seeded: bool,
    /// Implausible stamps refused.
    refused: u64,
}

impl ClockEstimate {
    /// An estimate that starts from the stamp `stamp_s` seen at `at`.
    pub(crate) fn new(stamp_s: f64, at: Instant) -> Self {
        let stamp_s = if (0.0..=MAX_STAMP_S).contains(&stamp_s) {
            stamp_s
        } else {
            0.0
        };
        ClockEstimate {
            latest_s: stamp_s,
            latest_at: at,
            anchor_s: stamp_s,
            anchor_at: at,
            rates: VecDeque::with_capacity(RATE_WINDOW),
            rate: ASSUMED_RATE,
            reported_s: stamp_s,
            seeded: true,
            refused: 0,
        }
    }

    /// An estimate at 0 that the first observed stamp replaces.
    pub(crate) fn waiting(at: Instant) -> Self {
        ClockEstimate {
            seeded: false,
            ..ClockEstimate::new(0.0, at)
        }
    }

    /// Takes in a stamp seen at `at`.
    pub(crate) fn observe(&mut self, stamp_s: f64, at: Instant) -> Stamp {
        let leap_ok = !self.seeded || stamp_s - self.latest_s <= MAX_LEAP_S;
        if !((0.0..=MAX_STAMP_S).contains(&stamp_s) && leap_ok) {
            self.refused += 1;
            return Stamp::Refused(self.refused);
        }
        if !self.seeded {
            *self = ClockEstimate {
                refused: self.refused,
                ..ClockEstimate::new(stamp_s, at)
            };
            return Stamp::Moved;
        }
        if stamp_s < self.latest_s {
            return Stamp::Old;
        }
        self.latest_s = stamp_s;
        self.latest_at = at;
        let wall = at.saturating_duration_since(self.anchor_at);
        if wall >= MIN_RATE_INTERVAL {
            let ratio = ((stamp_s - self.anchor_s) / wall.as_secs_f64()).max(0.0);
            if self.rates.len() == RATE_WINDOW {
                self.rates.pop_front();
            }
            self.rates.push_back(ratio);
            self.anchor_s = stamp_s;
            self.anchor_at = at;
            if self.rates.len() >= MIN_RATE_SAMPLES {
                self.rate = median(&self.rates);
            }
        }
        Stamp::Moved
    }

    /// The robot's time at `at`, seconds; never less than a time reported before.
    pub(crate) fn now_s(&mut self, at: Instant) -> f64 {
        let since = at.saturating_duration_since(self.latest_at).as_secs_f64();
        let now_s = (self.latest_s + self.rate * since).max(self.reported_s);
        self.reported_s = now_s;
        now_s
    }

    /// Robot seconds per wall second.
    pub(crate) fn rate(&self) -> f64 {
        self.rate
    }

    /// Implausible stamps refused so far.
    pub(crate) fn refused(&self) -> u64 {
        self.refused
    }
}

/// Takes in the stamp of a state that arrived on `key`; logs a refused one (the first and
/// then every power of two, so a flood of forged states does not flood the log).
fn take_stamp(shared: &Shared, key: &str, stamp_s: f64) {
    match shared.with(|e| e.observe(stamp_s, Instant::now())) {
        Stamp::Moved => shared.changed.notify_waiters(),
        Stamp::Old => {}
        Stamp::Refused(count) => {
            if count.is_power_of_two() {
                tracing::warn!(
                    key,
                    stamp_s,
                    refused = count,
                    "robot state with an implausible stamp dropped (valid: 0 to {MAX_STAMP_S} s, \
                     at most {MAX_LEAP_S} s ahead of the latest)"
                );
            }
        }
    }
}

/// The middle value (the upper one of the two middles for an even count).
fn median(values: &VecDeque<f64>) -> f64 {
    let mut sorted: Vec<f64> = values.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    sorted
        .get(sorted.len() / 2)
        .copied()
        .unwrap_or(ASSUMED_RATE)
}

#[derive(Debug)]
struct Shared {
    estimate: Mutex<ClockEstimate>,
    changed: Notify,
}

impl Shared {
    fn with<R>(&self, f: impl FnOnce(&mut ClockEstimate) -> R) -> R {
        f(&mut self.estimate.lock().unwrap_or_else(PoisonError::into_inner))
    }
}

/// The executive's clock following the robot's published clock; clones share one subscription.
///
/// Times are the robot's own (`stamp_s`, seconds since its epoch), so a tree's Timeout, Delay
/// and Sleep, and the stamps in the [`GraspLog`](crate::GraspLog), count the robot's time:
/// simulated seconds against `mantis sim`. Dropping the last clone ends the subscription.
#[derive(Clone)]
pub struct RobotClock {
    shared: Arc<Shared>,
    _subscriber: Arc<Subscriber<()>>,
}

impl std::fmt::Debug for RobotClock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotClock")
            .field("now_s", &self.now_s())
            .field("rate", &self.rate())
            .finish()
    }
}

impl RobotClock {
    /// Subscribes to the robot state of `link`'s robot and starts from the state the driver
    /// answers with.
    ///
    /// While the driver's state queryable is not yet known to the session (a session that
    /// has just connected) the query is repeated for up to the link's state timeout.
    ///
    /// # Errors
    /// [`SkillError::Task`] when the subscription cannot be declared, and the driver's
    /// [`SkillError::Call`] when it does not answer within the state timeout.
    pub async fn start(link: &RobotLink) -> Result<RobotClock, SkillError> {
        let key = link.keys().robot_state();
        let shared = Arc::new(Shared {
            estimate: Mutex::new(ClockEstimate::waiting(Instant::now())),
            changed: Notify::new(),
        });
        let (inbox, published) = (shared.clone(), key.clone());
        let subscriber = topics::ROBOT_STATE
            .subscribe(link.session(), link.keys(), move |state| match state {
                Ok(state) => take_stamp(&inbox, &published, state.stamp_s),
                Err(e) => {
                    tracing::debug!(key = %published, error = %e, "undecodable robot state ignored")
                }
            })
            .await
            .map_err(|e| SkillError::Task(e.to_string()))?;
        let first = first_state(link).await?;
        take_stamp(&shared, &key, first.stamp_s);
        Ok(RobotClock {
            shared,
            _subscriber: Arc::new(subscriber),
        })
    }

    /// The robot's time now, seconds.
    pub fn now_s(&self) -> f64 {
        self.shared.with(|e| e.now_s(Instant::now()))
    }

    /// The estimated rate of the robot's clock, robot seconds per wall second (1 for a real
    /// robot, the simulation's speed between commands for `mantis sim`).
    pub fn rate(&self) -> f64 {
        self.shared.with(|e| e.rate())
    }

    /// How many robot states were dropped for an implausible stamp (see the module's doc).
    pub fn refused_stamps(&self) -> u64 {
        self.shared.with(|e| e.refused())
    }
}

/// The driver's state, asked until its queryable is known or the state timeout passed.
async fn first_state(link: &RobotLink) -> Result<RobotState, SkillError> {
    let give_up = Instant::now() + link.timeouts().state;
    loop {
        match link.state().await {
            Err(SkillError::Call {
                source: CallError::NoService { .. },
                ..
            }) if Instant::now() < give_up => tokio::time::sleep(DISCOVERY_NAP).await,
            answered => return answered,
        }
    }
}

impl executive::Clock for RobotClock {
    fn now(&self) -> Duration {
        interfaces::seconds::clamped_duration(self.now_s())
    }

    fn sleep_until(&self, deadline: Duration) -> BoxFuture<'static, ()> {
        let shared = self.shared.clone();
        let deadline_s = deadline.as_secs_f64();
        Box::pin(async move {
            loop {
                let changed = shared.changed.notified();
                tokio::pin!(changed);
                changed.as_mut().enable();
                let (now_s, rate) = shared.with(|e| (e.now_s(Instant::now()), e.rate()));
                let left_s = deadline_s - now_s;
                if left_s <= 0.0 {
                    return;
                }
                let nap = if rate > 0.0 {
                    interfaces::seconds::clamped_duration(left_s / rate).min(MAX_NAP)
                } else {
                    MAX_NAP
                };
                tokio::select! {
                    () = tokio::time::sleep(nap) => {}
                    () = &mut changed => {}
                }
            }
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn extrapolates_at_the_rate_of_the_stamps() {
        let t0 = Instant::now();
        let mut e = ClockEstimate::new(10.0, t0);
        for i in 1..=10u64 {
            // The robot's clock runs at twice the wall's.
            assert_eq!(
                Stamp::Moved,
                e.observe(10.0 + 2.0 * 0.033 * i as f64, t0 + ms(33 * i))
            );
        }
        assert!((e.rate() - 2.0).abs() < 1e-6, "{}", e.rate());
        let now = e.now_s(t0 + ms(330 + 100));
        assert!((now - (10.0 + 0.66 + 0.2)).abs() < 1e-6, "{now}");
    }

    #[test]
    fn a_simulator_jump_is_followed_but_does_not_change_the_rate() {
        let t0 = Instant::now();
        let mut e = ClockEstimate::new(0.0, t0);
        for i in 1..=6u64 {
            e.observe(0.033 * i as f64, t0 + ms(33 * i));
        }
        // A 3-second base move completes in a few wall milliseconds.
        e.observe(0.198 + 3.0, t0 + ms(200));
        for i in 1..=6u64 {
            e.observe(3.198 + 0.033 * i as f64, t0 + ms(200 + 33 * i));
        }
        assert!((e.rate() - 1.0).abs() < 0.05, "{}", e.rate());
        let now = e.now_s(t0 + ms(398));
        assert!((now - 3.396).abs() < 1e-3, "{now}");
    }

    #[test]
    fn a_frozen_robot_clock_freezes_the_tree_time() {
        let t0 = Instant::now();
        let mut e = ClockEstimate::new(5.0, t0);
        for i in 1..=5u64 {
            e.observe(5.0, t0 + ms(40 * i));
        }
        assert_eq!(e.rate(), 0.0);
        assert_eq!(e.now_s(t0 + ms(5_000)), 5.0);
    }

    #[test]
    fn time_never_goes_backwards() {
        let t0 = Instant::now();
        let mut e = ClockEstimate::new(1.0, t0);
        let later = e.now_s(t0 + ms(500));
        assert!((later - 1.5).abs() < 1e-9, "{later}");
        // An older stamp (a late sample, or a restarted driver) is ignored…
        assert_eq!(e.observe(0.2, t0 + ms(600)), Stamp::Old);
        // …and a stamp below what was reported already does not pull the time back.
        assert_eq!(Stamp::Moved, e.observe(1.1, t0 + ms(600)));
        assert!(e.now_s(t0 + ms(601)) >= later);
        assert_eq!(e.observe(f64::NAN, t0 + ms(700)), Stamp::Refused(1));
    }

    /// Regression: a robot state stamped 1e300 panicked `mantis exec` in
    /// `Duration::from_secs_f64` (via `RobotClock::now`).
    #[test]
    fn implausible_stamps_are_refused_and_counted() {
        let t0 = Instant::now();
        let mut e = ClockEstimate::waiting(t0);
        assert_eq!(e.observe(1e300, t0), Stamp::Refused(1));
        assert_eq!(e.observe(10.0, t0 + ms(10)), Stamp::Moved);
        for (k, bad) in [
            f64::INFINITY,
            -1.0,
            MAX_STAMP_S + 1.0,
            10.0 + MAX_LEAP_S + 1.0,
        ]
        .into_iter()
        .enumerate()
        {
            assert_eq!(e.observe(bad, t0 + ms(20)), Stamp::Refused(k as u64 + 2));
        }
        assert_eq!(e.refused(), 5);
        assert_eq!(e.observe(10.0 + MAX_LEAP_S, t0 + ms(30)), Stamp::Moved);
        let now = e.now_s(t0 + ms(30));
        assert!((now - (10.0 + MAX_LEAP_S)).abs() < 1e-6, "{now}");
    }

    #[test]
    fn the_first_stamp_starts_a_waiting_estimate() {
        let t0 = Instant::now();
        let mut e = ClockEstimate::waiting(t0);
        assert_eq!(Stamp::Moved, e.observe(42.0, t0 + ms(900)));
        assert_eq!(e.rate(), ASSUMED_RATE);
        assert_eq!(e.now_s(t0 + ms(900)), 42.0);
    }
}
