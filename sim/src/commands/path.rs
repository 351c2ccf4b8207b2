//! Interpolation of motions: angles along the shortest way, and the three phases of an arm
//! move (orientation changed at the start, along the line, at the end).

/// The shortest signed difference `b − a`, in `(-π, π]` ([`interfaces::wrap_angle`]).
pub fn angle_diff(a: f32, b: f32) -> f32 {
    interfaces::wrap_angle(f64::from(b - a)) as f32
}

/// Linear interpolation.
pub fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// Splits `s ∈ [0, 1]` over phases of the given durations: the phase index and the fraction
/// within it.
pub fn phase_at(durations: &[f32], s: f32) -> (usize, f32) {
    let total: f32 = durations.iter().sum();
    if total <= 0.0 {
        return (durations.len().saturating_sub(1), 1.0);
    }
    let mut t = s.clamp(0.0, 1.0) * total;
    for (i, d) in durations.iter().enumerate() {
        if t <= *d && *d > 0.0 {
            return (i, t / d);
        }
        t -= d;
    }
    (durations.len().saturating_sub(1), 1.0)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn phases_split_proportionally() {
        assert_eq!(phase_at(&[1.0, 2.0, 1.0], 0.125), (0, 0.5));
        let (i, f) = phase_at(&[1.0, 2.0, 1.0], 0.5);
        assert_eq!(i, 1);
        assert!((f - 0.5).abs() < 1e-6);
        assert_eq!(phase_at(&[0.0, 2.0, 0.0], 1.0), (1, 1.0));
        assert!((angle_diff(3.0, -3.0) - (std::f32::consts::TAU - 6.0)).abs() < 1e-5);
    }
}
