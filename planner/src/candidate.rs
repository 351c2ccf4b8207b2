//! A grasp candidate while the planner works on it, and its conversion to the message types.

use interfaces::{Arm, Grasp, GraspCandidate, GraspKind, GripperGeometry, Pose, RejectReason};

/// One sampled grasp in the base frame (z up), with what the filters and the ranking made of it.
///
/// The grasp frame sits at the gripper centre: x from the wrist to the finger tips (yaw about
/// z, then pitched down by `pitch_rad`), y from the right to the left finger (horizontal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Candidate {
    /// Side or top.
    pub kind: GraspKind,
    /// The arm that would execute it.
    pub arm: Arm,
    /// Gripper centre at the grasp, metres.
    pub grasp_m: [f64; 3],
    /// Gripper centre at the pre-grasp, metres.
    pub pregrasp_m: [f64; 3],
    /// Direction of the grasp x axis about z, radians.
    pub yaw_rad: f64,
    /// Pitch of the grasp x axis below the horizontal, radians (0 for side grasps).
    pub pitch_rad: f64,
    /// Object width between the fingers across the closing direction, metres; `None` when
    /// the closing fingers would miss the object.
    pub width_m: Option<f64>,
    /// True when the sampled yaw was clamped to the arm's limit.
    pub yaw_clamped: bool,
    /// Ranking score in [0, 1]; 0 while unranked or when rejected.
    pub score: f64,
    /// The first filter that rejected it.
    pub rejected: Option<RejectReason>,
}

impl Candidate {
    /// Unit vector of the grasp direction projected into the horizontal plane.
    pub(crate) fn approach_xy(&self) -> [f64; 2] {
        let (s, c) = self.yaw_rad.sin_cos();
        [c, s]
    }

    /// The grasp position in the horizontal plane.
    pub(crate) fn grasp_xy(&self) -> [f64; 2] {
        [self.grasp_m[0], self.grasp_m[1]]
    }

    /// Where the finger tips close in the horizontal plane: below the lowest corner of the
    /// tips, `L/2 · cos(pitch) − h/2 · sin(pitch)` ahead of the grasp centre (the centre
    /// itself for a side grasp's level fingers, whose pads run either side of it).
    pub(crate) fn tips_xy(&self, gripper: &GripperGeometry) -> [f64; 2] {
        if self.kind == GraspKind::Side {
            return self.grasp_xy();
        }
        let (sp, cp) = self.pitch_rad.sin_cos();
        let ahead = 0.5 * gripper.finger_length_m * cp - 0.5 * gripper.height_m * sp;
        let [ax, ay] = self.approach_xy();
        [self.grasp_m[0] + ahead * ax, self.grasp_m[1] + ahead * ay]
    }

    /// The candidate as the plan reports it.
    pub(crate) fn to_grasp(self) -> Grasp {
        Grasp {
            kind: self.kind,
            arm: self.arm,
            grasp_pose: Pose::from_xyz_rpy(self.grasp_m, 0.0, self.pitch_rad, self.yaw_rad),
            pregrasp_pose: Pose::from_xyz_rpy(self.pregrasp_m, 0.0, self.pitch_rad, self.yaw_rad),
            width_m: self.width_m.unwrap_or(0.0),
            score: if self.rejected.is_some() {
                0.0
            } else {
                self.score
            },
            yaw_clamped: self.yaw_clamped,
        }
    }

    /// The candidate with its outcome as the plan reports it.
    pub(crate) fn to_message(self) -> GraspCandidate {
        GraspCandidate {
            grasp: self.to_grasp(),
            rejected: self.rejected,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn grasp_frame_axes_follow_the_paper() {
        let c = Candidate {
            kind: GraspKind::Top,
            arm: Arm::Right,
            grasp_m: [0.5, -0.2, 0.8],
            pregrasp_m: [0.4, -0.2, 0.9],
            yaw_rad: std::f64::consts::FRAC_PI_2,
            pitch_rad: std::f64::consts::FRAC_PI_4,
            width_m: Some(0.05),
            yaw_clamped: false,
            score: 0.5,
            rejected: None,
        };
        let rot = c.to_grasp().grasp_pose.to_isometry().rotation;
        let x = rot * nalgebra::Vector3::x();
        let y = rot * nalgebra::Vector3::y();
        let h = std::f64::consts::FRAC_1_SQRT_2;
        // Yaw 90°: x points along +y of the base, pitched 45° down; y (right → left finger) along −x.
        assert!(
            (x - nalgebra::Vector3::new(0.0, h, -h)).norm() < 1e-9,
            "{x}"
        );
        assert!(
            (y - nalgebra::Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-9,
            "{y}"
        );
    }
}
