//! Where the robot stands in the frame perception estimated for a file without a camera pose.
//!
//! A file carries no camera pose, so perception expresses the scene in its *estimated base
//! frame*: origin at the camera's optical centre, z up, x the viewing direction projected onto
//! the horizontal plane, y to the left (heights below the camera are negative). The planner
//! needs the robot in that frame. The placement assumes a Cosero-like robot took the picture
//! with its head camera: its base origin (the torso axis) lies straight below the camera, or
//! `base_ahead_m` further along x, facing along x, and the torso lift is set so that the
//! shoulders of [`RobotGeometry::cosero`] (0.2 m either side of the torso axis) stand
//! `shoulder_above_support_m` (0.30 m, what the Cosero defaults give at a 0.75 m table) above
//! the support plane under the base origin. The forearm cones are extended towards the base
//! origin.

use interfaces::RobotGeometry;
use perception::PlaneFit;

/// How the robot stands relative to the camera and the support plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotPlacement {
    /// Base origin ahead of the camera along the estimated frame's x, metres (0: below it).
    pub base_ahead_m: f64,
    /// Shoulder height above the support plane under the base origin, metres.
    pub shoulder_above_support_m: f64,
}

impl Default for RobotPlacement {
    fn default() -> Self {
        RobotPlacement {
            base_ahead_m: 0.0,
            shoulder_above_support_m: 0.30,
        }
    }
}

/// The robot placed in the scene's frame: what [`planner::plan`] plans for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedRobot {
    /// Arms, gripper and weights with the shoulders in the scene's frame.
    pub geometry: RobotGeometry,
    /// The base origin `[x, y]` in the scene's frame, metres.
    pub base_xy_m: [f64; 2],
}

impl RobotPlacement {
    /// Checks that both distances are finite; the message names the option.
    pub fn validate(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            self.base_ahead_m.is_finite(),
            "--robot-ahead {} must be a finite distance in metres",
            self.base_ahead_m
        );
        anyhow::ensure!(
            self.shoulder_above_support_m.is_finite() && self.shoulder_above_support_m > 0.0,
            "--shoulder-above-plane {} must be a positive height in metres",
            self.shoulder_above_support_m
        );
        Ok(())
    }

    /// The Cosero-like robot placed over `support` (a plane in the scene's frame).
    pub fn place(&self, support: &PlaneFit) -> PlacedRobot {
        let base_xy_m = [self.base_ahead_m, 0.0];
        let cosero = RobotGeometry::cosero();
        let shoulder_z_m = support.z_at(base_xy_m[0], base_xy_m[1]) + self.shoulder_above_support_m;
        let mut geometry = cosero.with_lift(shoulder_z_m - cosero.shoulder_height_over_lift_m);
        geometry.right.shoulder_base_m[0] += base_xy_m[0];
        geometry.left.shoulder_base_m[0] += base_xy_m[0];
        PlacedRobot {
            geometry,
            base_xy_m,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn level_plane(height_m: f64) -> PlaneFit {
        PlaneFit {
            normal: [0.0, 0.0, 1.0],
            offset_m: height_m,
            inlier_pixels: Vec::new(),
            candidates: 0,
        }
    }

    #[test]
    fn shoulders_stand_the_given_height_above_the_plane_beside_the_base_origin() {
        let placement = RobotPlacement {
            base_ahead_m: 0.1,
            shoulder_above_support_m: 0.3,
        };
        let robot = placement.place(&level_plane(-0.62));
        for (arm, y) in [(&robot.geometry.right, -0.2), (&robot.geometry.left, 0.2)] {
            let [x, sy, z] = arm.shoulder_base_m;
            assert!(
                (x - 0.1).abs() < 1e-12 && (sy - y).abs() < 1e-12,
                "{x} {sy}"
            );
            assert!((z - (-0.32)).abs() < 1e-9, "{z}");
        }
        assert_eq!(robot.base_xy_m, [0.1, 0.0]);
        robot.geometry.validate().unwrap();
    }

    #[test]
    fn a_tilted_plane_is_measured_under_the_base_origin() {
        let n = [0.1f64, 0.0, 1.0];
        let norm = (n[0] * n[0] + n[2] * n[2]).sqrt();
        let plane = PlaneFit {
            normal: [n[0] / norm, 0.0, n[2] / norm],
            offset_m: -0.5,
            inlier_pixels: Vec::new(),
            candidates: 0,
        };
        let placement = RobotPlacement {
            base_ahead_m: 0.4,
            ..RobotPlacement::default()
        };
        let robot = placement.place(&plane);
        let z = robot.geometry.right.shoulder_base_m[2];
        assert!((z - (plane.z_at(0.4, 0.0) + 0.3)).abs() < 1e-9);
    }

    #[test]
    fn non_finite_or_non_positive_distances_name_the_option() {
        let bad = RobotPlacement {
            base_ahead_m: f64::NAN,
            ..RobotPlacement::default()
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("--robot-ahead")
        );
        let bad = RobotPlacement {
            shoulder_above_support_m: 0.0,
            ..RobotPlacement::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("--shoulder-above-plane"), "{e}");
    }
}
