//! Conversions between the message types (f64, nalgebra-compatible arrays) and parry's f32
//! glam types used inside the simulator. Done at the crate's borders only.

use interfaces::{Pose, Pose2};
use parry3d::math::{Pose as Iso, Rotation, Vector};

/// A planar pose as a 3-D isometry at z = 0.
pub fn iso_from_pose2(p: &Pose2) -> Iso {
    Iso::from_parts(
        Vector::new(p.x_m as f32, p.y_m as f32, 0.0),
        Rotation::from_rotation_z(p.yaw_rad as f32),
    )
}

/// A message pose as an isometry; a zero or non-finite quaternion becomes the identity.
pub fn iso_from_pose(p: &Pose) -> Iso {
    let [x, y, z, w] = p.orientation;
    let q = Rotation::from_xyzw(x as f32, y as f32, z as f32, w as f32);
    let n = q.length();
    let rotation = if n.is_finite() && n > 1e-6 {
        q / n
    } else {
        Rotation::IDENTITY
    };
    Iso::from_parts(
        Vector::new(
            p.position[0] as f32,
            p.position[1] as f32,
            p.position[2] as f32,
        ),
        rotation,
    )
}

/// An isometry as a message pose.
pub fn pose_from_iso(iso: &Iso) -> Pose {
    let q = iso.rotation;
    let t = iso.translation;
    Pose {
        position: [f64::from(t.x), f64::from(t.y), f64::from(t.z)],
        orientation: [
            f64::from(q.x),
            f64::from(q.y),
            f64::from(q.z),
            f64::from(q.w),
        ],
    }
}

/// Roll, pitch, yaw (radians, applied z·y·x as in [`Pose::from_xyz_rpy`]) of a rotation.
pub fn rpy(rotation: &Rotation) -> (f32, f32, f32) {
    let (yaw, pitch, roll) = rotation.to_euler(parry3d::glamx::EulerRot::ZYX);
    (roll, pitch, yaw)
}

/// A rotation from roll, pitch, yaw (radians, applied z·y·x).
pub fn rotation_from_rpy(roll: f32, pitch: f32, yaw: f32) -> Rotation {
    Rotation::from_euler(parry3d::glamx::EulerRot::ZYX, yaw, pitch, roll)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_interfaces_convention() {
        let p = Pose::from_xyz_rpy([0.1, 0.2, 0.3], 0.1, 0.5, -1.0);
        let iso = iso_from_pose(&p);
        let (r, pi, y) = rpy(&iso.rotation);
        assert!((r - 0.1).abs() < 1e-5 && (pi - 0.5).abs() < 1e-5 && (y + 1.0).abs() < 1e-5);
        let back = pose_from_iso(&iso);
        let (r2, p2, y2) = back.rpy();
        assert!((r2 - 0.1).abs() < 1e-5 && (p2 - 0.5).abs() < 1e-5 && (y2 + 1.0).abs() < 1e-5);
        let q = rotation_from_rpy(0.1, 0.5, -1.0);
        assert!(q.angle_between(iso.rotation) < 1e-5);
    }
}
