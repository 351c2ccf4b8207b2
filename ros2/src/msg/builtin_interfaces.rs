//! `builtin_interfaces`: time stamps and durations.

use crate::type_description::ros_message;

ros_message! {
    /// `builtin_interfaces/msg/Time`: a point in time, seconds and nanoseconds since the epoch
    /// of the clock that stamped it.
    Time = "builtin_interfaces/msg/Time" {
        sec: i32,
        nanosec: u32,
    }
}

ros_message! {
    /// `builtin_interfaces/msg/Duration`: a span of time, seconds and nanoseconds.
    Duration = "builtin_interfaces/msg/Duration" {
        sec: i32,
        nanosec: u32,
    }
}

impl Time {
    /// The time in seconds.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }

    /// The time `seconds` after the epoch, rounded to the nanosecond; times before the epoch
    /// or past 2038 (`int32` seconds) are clamped to the range.
    pub fn from_secs_f64(seconds: f64) -> Self {
        let clamped = if seconds.is_finite() {
            seconds.clamp(0.0, f64::from(i32::MAX))
        } else {
            0.0
        };
        let sec = clamped.floor();
        let nanosec = ((clamped - sec) * 1e9).round().min(999_999_999.0);
        // Both are in range by the clamps above.
        Time {
            sec: sec as i32,
            nanosec: nanosec as u32,
        }
    }
}
