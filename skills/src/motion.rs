//! Linear end-effector moves of one arm, and the pose arithmetic the primitives share.

use interfaces::{
    Arm, ArmCommand, CommandOutcome, CommandResult, GripperAction, GripperCommand, Guard,
    OrientationChange, Pose,
};

use crate::error::{SkillError, require_reached};
use crate::link::RobotLink;

/// Speed of transfer moves, m/s.
pub const TRANSFER_SPEED_MPS: f64 = 0.3;
/// Speed of approach and retreat moves near objects, m/s.
pub const APPROACH_SPEED_MPS: f64 = 0.1;

/// One arm of the robot, moved in straight lines.
#[derive(Debug, Clone)]
pub struct ArmMotion {
    link: RobotLink,
    arm: Arm,
}

impl ArmMotion {
    /// Moves `arm` over `link`.
    pub fn new(link: &RobotLink, arm: Arm) -> Self {
        ArmMotion {
            link: link.clone(),
            arm,
        }
    }

    /// The arm.
    pub fn arm(&self) -> Arm {
        self.arm
    }

    /// The link.
    pub fn link(&self) -> &RobotLink {
        &self.link
    }

    /// The gripper's current pose in the base frame.
    pub async fn pose(&self) -> Result<Pose, SkillError> {
        Ok(self.link.state().await?.arm(self.arm).ee_pose)
    }

    /// Whether the gripper holds something now.
    pub async fn holding(&self) -> Result<bool, SkillError> {
        Ok(self.link.state().await?.arm(self.arm).holding)
    }

    /// A linear move; the result says how it ended (the caller judges it).
    pub async fn line(
        &self,
        target: Pose,
        speed_mps: f64,
        pitch: OrientationChange,
        guards: Vec<Guard>,
    ) -> Result<CommandResult, SkillError> {
        self.link
            .arm(&ArmCommand {
                arm: self.arm,
                target,
                speed_mps,
                yaw: OrientationChange::AlongLine,
                pitch,
                guards,
            })
            .await
    }

    /// A linear move that must reach its target.
    pub async fn line_to(
        &self,
        target: Pose,
        speed_mps: f64,
        pitch: OrientationChange,
        step: &str,
    ) -> Result<CommandResult, SkillError> {
        let result = self.line(target, speed_mps, pitch, vec![]).await?;
        require_reached(result, step)
    }

    /// Opens the gripper to `width_m`.
    pub async fn open(&self, width_m: f64) -> Result<(), SkillError> {
        let result = self
            .link
            .gripper(&GripperCommand {
                arm: self.arm,
                action: GripperAction::Open { width_m },
            })
            .await?;
        require_reached(result, "open the gripper").map(|_| ())
    }

    /// Closes the gripper until contact; returns the width it stopped at and whether it holds.
    pub async fn close(&self) -> Result<(f64, bool), SkillError> {
        let result = self
            .link
            .gripper(&GripperCommand {
                arm: self.arm,
                action: GripperAction::Close,
            })
            .await?;
        match result.outcome {
            CommandOutcome::Reached => {
                let a = result.state.arm(self.arm);
                Ok((a.gripper_width_m, a.holding))
            }
            outcome => Err(SkillError::Robot {
                step: "close the gripper".into(),
                outcome,
            }),
        }
    }
}

/// `pose` moved by `offset_m` in the base frame.
pub fn shifted(pose: &Pose, offset_m: [f64; 3]) -> Pose {
    let mut p = *pose;
    for (c, o) in p.position.iter_mut().zip(offset_m) {
        *c += o;
    }
    p
}

/// Distance between two poses' positions, metres.
pub fn distance_m(a: &Pose, b: &Pose) -> f64 {
    let d: Vec<f64> = a
        .position
        .iter()
        .zip(b.position)
        .map(|(x, y)| x - y)
        .collect();
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn shift_and_distance() {
        let p = Pose::from_xyz_rpy([1.0, 0.0, 1.0], 0.0, 0.3, 0.2);
        let q = shifted(&p, [0.0, 0.3, 0.4]);
        assert!((distance_m(&p, &q) - 0.5).abs() < 1e-12);
        assert_eq!(q.orientation, p.orientation);
    }
}
