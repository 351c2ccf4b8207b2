//! Execution error: the robot does not end exactly where it was commanded, and it does not
//! know by how much. Each motion draws a new error from the simulation's seeded generator, so
//! the same seed gives the same run.
//!
//! - **Arm.** Each arm command draws an end-pose error, uniform within ±`arm_position_m` along
//!   each base axis and ±`arm_angle_deg` about each; it grows from the previous command's
//!   error over the motion. The hand truly stands at `error ∘ commanded` (sweeps, grasps and
//!   IR sensors use it); the state reports the commanded pose, like forward kinematics of a
//!   calibrated model.
//! - **Odometry.** A relative base move truly ends off by uniform ±`odometry_ratio` × the
//!   distance in x and y of the move's frame and ±`odometry_ratio` × the turn (plus
//!   ±`odometry_ratio` rad per metre driven) in heading, while odometry believes it ended as
//!   commanded.
//! - **Head.** Each head command leaves pan and tilt off by uniform ±`head_angle_deg`; the
//!   state and the frames' camera extrinsics report the commanded angles.
//! - **IR.** Each IR distance reading gets Gaussian noise of `ir_sigma_m` (clamped to the
//!   sensor's range), a function of the seed and the hand's pose.

use interfaces::Pose2;
use parry3d::math::{Pose as Iso, Rotation, Vector};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Bounds of the execution error: a scenario's `[sim.execution_error]` table, each field
/// optional (defaults shown in `sim/README.md`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExecutionError {
    /// Bound of the arm's end-position error along each axis, metres (0.005).
    pub arm_position_m: f64,
    /// Bound of the arm's end-orientation error about each axis, degrees (2).
    pub arm_angle_deg: f64,
    /// Odometry error of relative base moves as a fraction of the distance and the turn (0.02).
    pub odometry_ratio: f64,
    /// Bound of the head's pan and tilt error, degrees (0.5).
    pub head_angle_deg: f64,
    /// Standard deviation of the IR distance readings, metres (0.002).
    pub ir_sigma_m: f64,
}

impl Default for ExecutionError {
    fn default() -> Self {
        ExecutionError {
            arm_position_m: 0.005,
            arm_angle_deg: 2.0,
            odometry_ratio: 0.02,
            head_angle_deg: 0.5,
            ir_sigma_m: 0.002,
        }
    }
}

/// A uniform draw in `[-bound, bound]`, 0 for a bound of 0.
fn uniform(rng: &mut ChaCha8Rng, bound: f64) -> f32 {
    // An infinite bound (a command's huge but finite target, whose length overflows) draws no
    // error: the command's own limits refuse it afterwards.
    if bound > 0.0 && bound.is_finite() {
        rng.random_range(-bound..=bound) as f32
    } else {
        0.0
    }
}

impl ExecutionError {
    /// No execution error: the robot ends exactly where it was commanded.
    pub fn none() -> Self {
        ExecutionError {
            arm_position_m: 0.0,
            arm_angle_deg: 0.0,
            odometry_ratio: 0.0,
            head_angle_deg: 0.0,
            ir_sigma_m: 0.0,
        }
    }

    /// An arm end-pose error in the base frame: the hand stands at `error ∘ commanded`, with
    /// the rotation about the commanded grasp position.
    pub fn draw_arm(&self, rng: &mut ChaCha8Rng) -> ArmPoseError {
        let mut u = |b: f64| uniform(rng, b);
        let t = Vector::new(
            u(self.arm_position_m),
            u(self.arm_position_m),
            u(self.arm_position_m),
        );
        let a = self.arm_angle_deg.to_radians();
        let r = [u(a), u(a), u(a)];
        ArmPoseError {
            translation_m: t,
            rotation_rad: r,
        }
    }

    /// The true motion of a relative base move commanded as `commanded` (in the base frame).
    pub fn draw_odometry(&self, rng: &mut ChaCha8Rng, commanded: &Pose2) -> Pose2 {
        let dist = commanded.x_m.hypot(commanded.y_m);
        let k = self.odometry_ratio;
        let ex = f64::from(uniform(rng, k * dist));
        let ey = f64::from(uniform(rng, k * dist));
        let eyaw = f64::from(uniform(rng, k * (commanded.yaw_rad.abs() + dist)));
        Pose2::new(
            commanded.x_m + ex,
            commanded.y_m + ey,
            interfaces::wrap_angle(commanded.yaw_rad + eyaw),
        )
    }

    /// Pan and tilt errors of a head command, radians.
    pub fn draw_head(&self, rng: &mut ChaCha8Rng) -> [f32; 2] {
        let a = self.head_angle_deg.to_radians();
        [uniform(rng, a), uniform(rng, a)]
    }
}

/// An arm's end-pose error: a translation in the base frame and small rotations about the base
/// axes (x, y, z), applied about the commanded grasp position.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmPoseError {
    /// Position error, base frame, metres.
    pub translation_m: Vector,
    /// Rotation error about the base x, y and z axes, radians.
    pub rotation_rad: [f32; 3],
}

impl ArmPoseError {
    /// The error part way from `self` (at `s` = 0) to `to` (at 1).
    pub fn lerp(&self, to: &ArmPoseError, s: f32) -> ArmPoseError {
        let l = |a: f32, b: f32| a + (b - a) * s;
        ArmPoseError {
            translation_m: self.translation_m + (to.translation_m - self.translation_m) * s,
            rotation_rad: [
                l(self.rotation_rad[0], to.rotation_rad[0]),
                l(self.rotation_rad[1], to.rotation_rad[1]),
                l(self.rotation_rad[2], to.rotation_rad[2]),
            ],
        }
    }

    /// The true pose of a hand commanded to `commanded`.
    pub fn apply(&self, commanded: &Iso) -> Iso {
        let [rx, ry, rz] = self.rotation_rad;
        let rot = Rotation::from_scaled_axis(Vector::new(rx, ry, rz));
        Iso::from_parts(
            commanded.translation + self.translation_m,
            rot * commanded.rotation,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn a_huge_relative_move_draws_no_error_instead_of_panicking() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let error = ExecutionError::default();
        // Its length overflows to infinity: no draw (rand panics on an infinite range).
        let huge = Pose2::new(1.5e308, 1.5e308, 0.0);
        let truly = error.draw_odometry(&mut rng, &huge);
        assert_eq!((truly.x_m, truly.y_m), (huge.x_m, huge.y_m));
        // Its turn bound overflows: no turn error (the distance error, beyond `f32`, may be
        // infinite, which the move's distance limit refuses).
        let turning = Pose2::new(1e308, 0.0, 1e308);
        let truly = error.draw_odometry(&mut rng, &turning);
        assert_eq!(truly.yaw_rad, interfaces::wrap_angle(turning.yaw_rad));
        // A NaN target draws nothing.
        let nan = error.draw_odometry(&mut rng, &Pose2::new(f64::NAN, 0.0, 0.0));
        assert!(nan.x_m.is_nan() && nan.y_m == 0.0);
    }
}
