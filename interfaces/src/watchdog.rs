//! The driver's watchdog: how a robot driver knows the executive that commands it is still
//! there, and the rates a moving robot reports at.
//!
//! An executive that commands a robot (`mantis exec`, `mantis run`) declares a liveliness token
//! on [`Keys::executive_alive`] and, while its run is live, publishes a [`Heartbeat`] on
//! [`Keys::executive_heartbeat`] every [`HEARTBEAT_PERIOD`]. A driver arms its watchdog with
//! the first heartbeat it receives. While armed, when the token ends or no heartbeat arrived
//! for longer than its watchdog timeout ([`DEFAULT_WATCHDOG_TIMEOUT`] unless configured), the
//! driver stops every motion within that timeout, replies to each running command with
//! [`CommandOutcome::Stopped`] whose cause is [`StopCause::ExecutiveGone`] or
//! [`StopCause::HeartbeatLost`], and disarms; the next heartbeat arms it again. Commands
//! received while the watchdog is disarmed (a script that never sends heartbeats) run unwatched.
//!
//! [`Keys::executive_alive`]: crate::Keys::executive_alive
//! [`Keys::executive_heartbeat`]: crate::Keys::executive_heartbeat
//! [`CommandOutcome::Stopped`]: crate::CommandOutcome::Stopped
//! [`StopCause::ExecutiveGone`]: crate::StopCause::ExecutiveGone
//! [`StopCause::HeartbeatLost`]: crate::StopCause::HeartbeatLost

use std::time::Duration;

use serde::{Deserialize, Serialize};

/// How often an executive publishes its [`Heartbeat`] while its run is live: 20 ms, five
/// heartbeats per default watchdog timeout.
pub const HEARTBEAT_PERIOD: Duration = Duration::from_millis(20);

/// The watchdog timeout a driver uses unless configured otherwise (`mantis sim
/// --watchdog-ms`): 100 ms without a heartbeat, or the executive's token gone, and every
/// motion has stopped.
pub const DEFAULT_WATCHDOG_TIMEOUT: Duration = Duration::from_millis(100);

/// The lowest rate, Hz, at which a driver publishes `robot/state` while a command runs; at
/// rest it publishes after every change and may publish less often.
pub const MIN_MOVING_STATE_RATE_HZ: f64 = 50.0;

/// `executive/heartbeat`: "the executive that commands this robot is alive".
///
/// ```
/// let beat = interfaces::Heartbeat { sequence: 3, period_s: 0.02 };
/// let bytes = interfaces::codec::encode(&beat).unwrap();
/// assert_eq!(interfaces::codec::decode::<interfaces::Heartbeat>(&bytes).unwrap(), beat);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Heartbeat {
    /// Counts the heartbeats of one executive run from 0; a gap means lost heartbeats.
    pub sequence: u64,
    /// The executive's interval between two heartbeats, seconds ([`HEARTBEAT_PERIOD`]).
    pub period_s: f64,
}
