//! Frames of the robot in its base frame (x forward, y left, z up, origin on the floor).
//!
//! Shoulders sit at `(0, ±0.2)` at height `lift + 0.45` and turn with the torso yaw about the
//! base z axis ([`interfaces::RobotGeometry::cosero`]). The head's pan-tilt joint is 0.35 m
//! above the shoulders; the camera's optical frame (x right, y down, z forward) sits 0.06 m in
//! front of and 0.05 m above the tilt axis.

use interfaces::{Arm, RobotGeometry};
use parry3d::math::{Mat3, Pose as Iso, Rotation, Vector};

/// Shoulder height above the torso lift's zero, metres; the same as
/// [`RobotGeometry::cosero`]'s `shoulder_height_over_lift_m` (a test checks it).
pub const SHOULDER_OVER_LIFT_M: f32 = 0.45;

/// Height of the pan-tilt joint above the shoulders, metres.
pub const HEAD_ABOVE_SHOULDER_M: f32 = 0.35;
/// Camera optical centre relative to the tilt joint, in the head frame, metres.
pub const CAMERA_IN_HEAD_M: [f32; 3] = [0.06, 0.0, 0.05];

/// The shoulder of `arm` in the base frame for a torso lift and yaw.
pub fn shoulder_base(geometry: &RobotGeometry, arm: Arm, lift_m: f32, yaw_rad: f32) -> Vector {
    let g = geometry.arm(arm);
    let s = Vector::new(
        g.shoulder_base_m[0] as f32,
        g.shoulder_base_m[1] as f32,
        lift_m + geometry.shoulder_height_over_lift_m as f32,
    );
    Rotation::from_rotation_z(yaw_rad) * s
}

/// The arms' rest pose in the base frame: beside the torso, forward, gripper level.
pub fn home_pose(arm: Arm, lift_m: f32, yaw_rad: f32) -> Iso {
    let side = match arm {
        Arm::Right => -1.0,
        Arm::Left => 1.0,
    };
    let p = Vector::new(0.2, side * 0.26, lift_m + SHOULDER_OVER_LIFT_M - 0.30);
    Iso::from_parts(
        Rotation::from_rotation_z(yaw_rad) * p,
        Rotation::from_rotation_z(yaw_rad),
    )
}

/// The rotation from the head frame (x forward, z up) to the optical frame (z forward, y down).
pub fn head_to_optical() -> Rotation {
    Rotation::from_mat3(&Mat3::from_cols(
        Vector::new(0.0, -1.0, 0.0),
        Vector::new(0.0, 0.0, -1.0),
        Vector::new(1.0, 0.0, 0.0),
    ))
}

/// Pose of the camera's optical frame in the base frame.
pub fn t_base_camera(lift_m: f32, torso_yaw_rad: f32, pan_rad: f32, tilt_rad: f32) -> Iso {
    let joint = Vector::new(
        0.0,
        0.0,
        lift_m + SHOULDER_OVER_LIFT_M + HEAD_ABOVE_SHOULDER_M,
    );
    let head =
        Rotation::from_rotation_z(torso_yaw_rad + pan_rad) * Rotation::from_rotation_y(tilt_rad);
    let offset = head * Vector::from_array(CAMERA_IN_HEAD_M);
    Iso::from_parts(
        Rotation::from_rotation_z(torso_yaw_rad) * joint + offset,
        head * head_to_optical(),
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn shoulder_height_matches_the_planner_geometry() {
        let g = RobotGeometry::cosero();
        assert!((g.shoulder_height_over_lift_m as f32 - SHOULDER_OVER_LIFT_M).abs() < 1e-6);
    }

    #[test]
    fn camera_looks_forward_and_down_when_tilted() {
        let level = t_base_camera(0.3, 0.0, 0.0, 0.0);
        let z = level.rotation * Vector::Z;
        assert!((z - Vector::X).length() < 1e-6, "optical z is base x: {z}");
        let y = level.rotation * Vector::Y;
        assert!((y + Vector::Z).length() < 1e-6, "optical y is base -z: {y}");
        let tilted = t_base_camera(0.3, 0.0, 0.0, 0.5);
        assert!((tilted.rotation * Vector::Z).z < -0.4);
    }

    #[test]
    fn shoulders_follow_lift_and_yaw() {
        let g = RobotGeometry::cosero();
        let s = shoulder_base(&g, Arm::Right, 0.60, 0.0);
        assert!((s - Vector::new(0.0, -0.2, 1.05)).length() < 1e-6);
        let turned = shoulder_base(&g, Arm::Right, 0.60, std::f32::consts::FRAC_PI_2);
        assert!((turned - Vector::new(0.2, 0.0, 1.05)).length() < 1e-5);
    }
}
