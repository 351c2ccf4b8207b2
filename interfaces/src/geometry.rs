//! Poses as they travel in messages: plain arrays, convertible to nalgebra.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A rigid 3-D pose: position in metres and orientation as a unit quaternion `[x, y, z, w]`.
///
/// The frame is named by the field that holds it (`t_base_camera`: the camera in the base frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position in metres.
    pub position: [f64; 3],
    /// Orientation quaternion `[x, y, z, w]`; normalised when converted.
    pub orientation: [f64; 4],
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        position: [0.0; 3],
        orientation: [0.0, 0.0, 0.0, 1.0],
    };

    /// A pose from a position and roll, pitch, yaw in radians (rotations about x, y, z, applied z·y·x).
    pub fn from_xyz_rpy(position: [f64; 3], roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Self {
        Self::from_isometry(&Isometry3::from_parts(
            Translation3::new(position[0], position[1], position[2]),
            UnitQuaternion::from_euler_angles(roll_rad, pitch_rad, yaw_rad),
        ))
    }

    /// Converts to a nalgebra isometry; a zero or non-finite quaternion becomes the identity rotation.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let [x, y, z, w] = self.orientation;
        let q = Quaternion::new(w, x, y, z);
        let rotation = if q.norm() > 1e-12 && q.coords.iter().all(|c| c.is_finite()) {
            UnitQuaternion::from_quaternion(q)
        } else {
            UnitQuaternion::identity()
        };
        Isometry3::from_parts(Translation3::from(Vector3::from(self.position)), rotation)
    }

    /// Converts from a nalgebra isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        let q = iso.rotation.quaternion();
        Pose {
            position: iso.translation.vector.into(),
            orientation: [q.i, q.j, q.k, q.w],
        }
    }

    /// Roll, pitch and yaw in radians of the orientation.
    pub fn rpy(&self) -> (f64, f64, f64) {
        self.to_isometry().rotation.euler_angles()
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(self.orientation.iter())
            .all(|v| v.is_finite())
    }
}

/// A planar pose: the robot base in the map, `x_m`, `y_m` and heading `yaw_rad` about z.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x in metres.
    pub x_m: f64,
    /// y in metres.
    pub y_m: f64,
    /// Heading in radians about the z axis.
    pub yaw_rad: f64,
}

impl Pose2 {
    /// A planar pose from its parts.
    pub const fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Self { x_m, y_m, yaw_rad }
    }

    /// The 3-D isometry of this planar pose (z = 0).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x_m, self.y_m, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, self.yaw_rad),
        )
    }

    /// Composes `self ∘ other`: `other` expressed in the frame of `self`.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.yaw_rad.sin_cos();
        Pose2 {
            x_m: self.x_m + c * other.x_m - s * other.y_m,
            y_m: self.y_m + s * other.x_m + c * other.y_m,
            yaw_rad: wrap_angle(self.yaw_rad + other.yaw_rad),
        }
    }

    /// The pose of `other` in the frame of `self` (`self⁻¹ ∘ other`).
    pub fn relative_to_self(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.yaw_rad.sin_cos();
        let dx = other.x_m - self.x_m;
        let dy = other.y_m - self.y_m;
        Pose2 {
            x_m: c * dx + s * dy,
            y_m: -s * dx + c * dy,
            yaw_rad: wrap_angle(other.yaw_rad - self.yaw_rad),
        }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.yaw_rad.is_finite()
    }
}

/// Wraps an angle into `(-π, π]`.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = angle_rad % two_pi;
    if a <= -std::f64::consts::PI {
        a += two_pi;
    } else if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn pose_isometry_round_trip() {
        let p = Pose::from_xyz_rpy([1.0, 2.0, 3.0], 0.1, -0.4, 2.0);
        let back = Pose::from_isometry(&p.to_isometry());
        for (a, b) in p.position.iter().zip(back.position.iter()) {
            assert!((a - b).abs() < 1e-12);
        }
        let (r, pi, y) = back.rpy();
        assert!((r - 0.1).abs() < 1e-9 && (pi + 0.4).abs() < 1e-9 && (y - 2.0).abs() < 1e-9);
    }

    #[test]
    fn zero_quaternion_is_identity_not_nan() {
        let p = Pose {
            position: [0.0; 3],
            orientation: [0.0; 4],
        };
        assert!(p.to_isometry().rotation.angle().abs() < 1e-12);
    }

    #[test]
    fn pose2_compose_and_relative_are_inverse() {
        let a = Pose2::new(1.0, -2.0, 0.7);
        let b = Pose2::new(0.3, 0.5, -1.2);
        let c = a.compose(&b);
        let back = a.relative_to_self(&c);
        assert!((back.x_m - b.x_m).abs() < 1e-12);
        assert!((back.y_m - b.y_m).abs() < 1e-12);
        assert!((back.yaw_rad - b.yaw_rad).abs() < 1e-12);
    }

    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = wrap_angle(k as f64 * 0.9);
            assert!(a > -std::f64::consts::PI - 1e-12 && a <= std::f64::consts::PI + 1e-12);
        }
    }
}
