//! Seconds as `f64` — from messages, files, trees and flags — into [`Duration`]s, checked.
//!
//! `Duration::from_secs_f64` panics on a negative, non-finite or too large value (a robot
//! state stamped `1e300`, a timeout of `inf`); every conversion of a value from outside goes
//! through [`duration_from_secs`] instead, which returns a [`DurationError`] naming the field
//! and the valid range, or through [`clamped_duration`] where a clock needs a time in any case.
//!
//! ```
//! use std::time::Duration;
//! use interfaces::seconds::{MAX_SECONDS, duration_from_secs};
//!
//! assert_eq!(duration_from_secs("timeout_s", 1.5), Ok(Duration::from_millis(1500)));
//! let e = duration_from_secs("timeout_s", 1e300).unwrap_err();
//! assert_eq!(e.to_string(), format!("timeout_s = 1e300 s is out of range; valid: 0 to {MAX_SECONDS:e} seconds"));
//! ```

use std::time::Duration;

/// The longest duration accepted from outside, seconds (about 31.7 years): beyond any task,
/// timeout or robot clock, and far from what `Duration` and `Instant` arithmetic can hold.
pub const MAX_SECONDS: f64 = 1e9;

/// A number of seconds that is no duration: negative, not finite, or above the field's maximum.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value:e} s is out of range; valid: 0 to {max_s:e} seconds")]
pub struct DurationError {
    /// The field, port, flag or key the value came from.
    pub field: String,
    /// The value given.
    pub value: f64,
    /// The largest value the field takes, seconds.
    pub max_s: f64,
}

/// `seconds` as a duration when it lies in 0 ..= [`MAX_SECONDS`]; `field` names it in the error.
pub fn duration_from_secs(field: &str, seconds: f64) -> Result<Duration, DurationError> {
    duration_from_secs_at_most(field, seconds, MAX_SECONDS)
}

/// `seconds` as a duration when it lies in 0 ..= `max_s` (itself at most [`MAX_SECONDS`]).
pub fn duration_from_secs_at_most(
    field: &str,
    seconds: f64,
    max_s: f64,
) -> Result<Duration, DurationError> {
    let max_s = max_s.min(MAX_SECONDS);
    let error = || DurationError {
        field: field.to_owned(),
        value: seconds,
        max_s,
    };
    if !(seconds.is_finite() && (0.0..=max_s).contains(&seconds)) {
        return Err(error());
    }
    Duration::try_from_secs_f64(seconds).map_err(|_| error())
}

/// `seconds` as a duration for a clock, which must tell some time: a negative or NaN value
/// is zero, one beyond [`MAX_SECONDS`] (or infinite) is [`MAX_SECONDS`].
pub fn clamped_duration(seconds: f64) -> Duration {
    let seconds = if seconds.is_nan() {
        0.0
    } else {
        seconds.clamp(0.0, MAX_SECONDS)
    };
    Duration::try_from_secs_f64(seconds).unwrap_or(Duration::ZERO)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_the_range_are_errors_that_name_the_field() {
        for bad in [
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            1.1e9,
        ] {
            let e = duration_from_secs("scenario.time_limit_s", bad).unwrap_err();
            assert!(e.to_string().starts_with("scenario.time_limit_s = "), "{e}");
        }
        assert_eq!(
            duration_from_secs("x", MAX_SECONDS),
            Ok(Duration::from_secs(1_000_000_000))
        );
        assert_eq!(duration_from_secs("x", 0.0), Ok(Duration::ZERO));
        let e = duration_from_secs_at_most("--speed", 20.0, 10.0).unwrap_err();
        assert_eq!(e.max_s, 10.0);
    }

    #[test]
    fn a_clock_time_is_clamped() {
        assert_eq!(clamped_duration(f64::NAN), Duration::ZERO);
        assert_eq!(clamped_duration(-3.0), Duration::ZERO);
        assert_eq!(clamped_duration(1e300), Duration::from_secs(1_000_000_000));
        assert_eq!(
            clamped_duration(f64::INFINITY),
            Duration::from_secs(1_000_000_000)
        );
        assert_eq!(clamped_duration(2.5), Duration::from_millis(2500));
    }
}
