//! A duration written in seconds on a port (`timeout_s="60"`), checked like every duration
//! that comes from a tree: 0 to [`MAX_SECONDS`](interfaces::seconds::MAX_SECONDS).

use std::time::Duration;

use interfaces::seconds::{MAX_SECONDS, duration_from_secs};

use crate::value::{PortValue, Value};

/// A port's duration in seconds; a literal out of range fails `mantis check` at its
/// attribute, a blackboard value out of range fails the node that reads it.
///
/// ```
/// use executive::{PortValue, Seconds};
/// use std::time::Duration;
///
/// assert_eq!(Seconds::parse_port("1.5"), Ok(Seconds(Duration::from_millis(1500))));
/// assert!(Seconds::parse_port("inf").is_err());
/// assert!(Seconds::parse_port("1e30").is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seconds(pub Duration);

impl Seconds {
    fn checked(seconds: f64) -> Result<Self, String> {
        duration_from_secs("seconds", seconds)
            .map(Seconds)
            .map_err(|_| {
                let shown = if seconds.abs() >= 1e6 {
                    format!("{seconds:e}")
                } else {
                    seconds.to_string()
                };
                format!("{shown} s is not a duration; valid: 0 to {MAX_SECONDS:e} seconds")
            })
    }
}

impl PortValue for Seconds {
    fn type_name() -> String {
        f64::type_name()
    }
    fn parse_port(text: &str) -> Result<Self, String> {
        Self::checked(f64::parse_port(text)?)
    }
    fn into_value(self) -> Value {
        Value::Double(self.0.as_secs_f64())
    }
    fn from_value(value: &Value) -> Result<Self, String> {
        Self::checked(f64::from_value(value)?)
    }
}
