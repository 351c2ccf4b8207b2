//! Velocity and position limits; a command outside them is refused with the limit named.

use std::f32::consts::PI;

/// The robot's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotLimits {
    /// Largest base speed, m/s.
    pub base_speed_mps: f32,
    /// Largest base turn rate, rad/s.
    pub base_turn_radps: f32,
    /// Longest single base move, metres.
    pub base_move_m: f32,
    /// Torso lift travel `[min, max]`, metres.
    pub lift_m: [f32; 2],
    /// Torso lift speed, m/s.
    pub lift_speed_mps: f32,
    /// Torso yaw range, radians.
    pub torso_yaw_rad: [f32; 2],
    /// Torso yaw rate, rad/s.
    pub torso_turn_radps: f32,
    /// Head pan range, radians.
    pub pan_rad: [f32; 2],
    /// Head tilt range, radians (positive down).
    pub tilt_rad: [f32; 2],
    /// Head rate, rad/s.
    pub head_radps: f32,
    /// Largest end-effector speed along a line, m/s.
    pub arm_speed_mps: f32,
    /// Wrist rotation rate, rad/s.
    pub wrist_radps: f32,
    /// Closest the grasp frame may come to the shoulder, metres.
    pub arm_min_reach_m: f32,
    /// Grasp pitch range, radians (positive down).
    pub pitch_rad: [f32; 2],
    /// Largest |roll| of an arm target, radians (tilting is `cmd/pour`).
    pub roll_rad: f32,
    /// Finger speed, m/s of opening change.
    pub gripper_speed_mps: f32,
    /// Largest guard threshold (the IR sensors' range), metres.
    pub ir_range_m: f32,
    /// Rate at which a driver samples the IR sensors for a guard of several samples, Hz.
    pub ir_rate_hz: f32,
    /// Largest pour tilt, radians.
    pub pour_tilt_rad: f32,
    /// Time the pour is held at full tilt, seconds.
    pub pour_hold_s: f32,
    /// Payload, kilograms.
    pub payload_kg: f32,
    /// Squeeze of a closed gripper, newtons (each finger presses with it).
    pub grip_force_n: f32,
}

impl Default for RobotLimits {
    fn default() -> Self {
        RobotLimits {
            base_speed_mps: 0.6,
            base_turn_radps: 1.0,
            base_move_m: 30.0,
            lift_m: [0.0, 0.9],
            lift_speed_mps: 0.15,
            torso_yaw_rad: [-PI / 2.0, PI / 2.0],
            torso_turn_radps: 0.8,
            pan_rad: [-PI / 2.0, PI / 2.0],
            tilt_rad: [-0.5, 1.3],
            head_radps: 1.5,
            arm_speed_mps: 0.5,
            wrist_radps: 1.5,
            arm_min_reach_m: 0.15,
            pitch_rad: [-0.6, PI / 2.0],
            roll_rad: 0.05,
            gripper_speed_mps: 0.1,
            ir_range_m: 0.3,
            ir_rate_hz: 100.0,
            pour_tilt_rad: 2.6,
            pour_hold_s: 1.5,
            payload_kg: 1.5,
            grip_force_n: 10.0,
        }
    }
}

/// `Err` naming the limit when `v` is outside `[lo, hi]` or not finite.
pub fn within(name: &str, v: f64, lo: f32, hi: f32, unit: &str) -> Result<(), String> {
    // Limits are f32: allow their rounding (0.12_f32 is 0.1199999973 as f64).
    if v.is_finite() && v >= f64::from(lo) - 1e-6 && v <= f64::from(hi) + 1e-6 {
        Ok(())
    } else {
        Err(format!(
            "{name} {v:.4} {unit} is outside the limit [{lo:.3}, {hi:.3}] {unit}"
        ))
    }
}
