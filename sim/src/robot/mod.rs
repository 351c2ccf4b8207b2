//! The simulated Cosero-like robot: its state, its limits and its kinematics.
//!
//! The base is omnidirectional; the torso lifts by 0.9 m and yaws; the pan-tilt head carries
//! the depth camera; two task-space arms carry parallel grippers with IR distance sensors.
//! Arm geometry (shoulders, reach, yaw limits, gripper) comes from
//! [`interfaces::RobotGeometry::cosero`], so the planner plans for what the sim can do.

pub mod hand;
pub mod ir;
pub mod kinematics;
pub(crate) mod limits;

use interfaces::{Arm, Pose2};
use parry3d::math::{Pose as Iso, Vector};

use crate::execution_error::ArmPoseError;
use crate::world::BodyId;
pub use limits::RobotLimits;

/// An object held in a gripper.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// The body.
    pub body: BodyId,
    /// Pose of the body in the grasp frame.
    pub t_grasp_body: Iso,
    /// Why it will slip out when lifted, if it will.
    pub slip: Option<String>,
    /// Bodies inside a held container, carried along, with their poses in the grasp frame.
    pub contents: Vec<(BodyId, Iso)>,
}

/// One arm's state.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSim {
    /// Commanded grasp-frame pose in the base frame.
    pub t_base_grasp: Iso,
    /// Opening between the fingers, metres.
    pub width_m: f32,
    /// What the gripper holds.
    pub held: Option<Held>,
    /// Compliant base-frame axes.
    pub compliant: [bool; 3],
    /// Displacement of the hand by external forces (a person's pull), base frame, metres.
    pub displacement_m: Vector,
    /// Execution error of the last arm command: the hand stands at `error ∘ commanded`.
    pub pose_error: ArmPoseError,
}

impl ArmSim {
    /// The actual grasp-frame pose in the base frame: commanded with the execution error,
    /// plus displacement.
    pub fn t_base_grasp_actual(&self) -> Iso {
        let mut p = self.pose_error.apply(&self.t_base_grasp);
        p.translation += self.displacement_m;
        p
    }

    /// The grasp-frame pose the robot reports: commanded plus displacement (the execution
    /// error is unknown to it).
    pub fn t_base_grasp_reported(&self) -> Iso {
        let mut p = self.t_base_grasp;
        p.translation += self.displacement_m;
        p
    }
}

/// The robot's true state.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// True base pose in the map.
    pub base_true: Pose2,
    /// Localisation error: the published pose is `base_true ∘ localisation_error`.
    pub localisation_error: Pose2,
    /// Torso lift above its lowest position, metres.
    pub torso_lift_m: f32,
    /// Torso yaw, radians.
    pub torso_yaw_rad: f32,
    /// Head pan, radians (positive left).
    pub head_pan_rad: f32,
    /// Head tilt, radians (positive down).
    pub head_tilt_rad: f32,
    /// Execution error of the head, `[pan, tilt]` radians: the camera truly looks from
    /// `head_pan_rad + error[0]`, `head_tilt_rad + error[1]`.
    pub head_error_rad: [f32; 2],
    /// Right arm.
    pub right: ArmSim,
    /// Left arm.
    pub left: ArmSim,
}

impl Robot {
    /// A robot at `start` with the torso at `lift_m`, head level and arms in their home pose.
    pub fn new(start: Pose2, lift_m: f32) -> Self {
        Robot {
            base_true: start,
            localisation_error: Pose2::default(),
            torso_lift_m: lift_m,
            torso_yaw_rad: 0.0,
            head_pan_rad: 0.0,
            head_tilt_rad: 0.6,
            head_error_rad: [0.0; 2],
            right: ArmSim {
                t_base_grasp: kinematics::home_pose(Arm::Right, lift_m, 0.0),
                width_m: 0.0,
                held: None,
                compliant: [false; 3],
                displacement_m: Vector::ZERO,
                pose_error: ArmPoseError::default(),
            },
            left: ArmSim {
                t_base_grasp: kinematics::home_pose(Arm::Left, lift_m, 0.0),
                width_m: 0.0,
                held: None,
                compliant: [false; 3],
                displacement_m: Vector::ZERO,
                pose_error: ArmPoseError::default(),
            },
        }
    }

    /// One arm.
    pub fn arm(&self, arm: Arm) -> &ArmSim {
        match arm {
            Arm::Right => &self.right,
            Arm::Left => &self.left,
        }
    }

    /// One arm, mutably.
    pub fn arm_mut(&mut self, arm: Arm) -> &mut ArmSim {
        match arm {
            Arm::Right => &mut self.right,
            Arm::Left => &mut self.left,
        }
    }

    /// The base pose as localisation reports it.
    pub fn base_believed(&self) -> Pose2 {
        self.base_true.compose(&self.localisation_error)
    }

    /// The true base pose in the map as an isometry.
    pub fn t_map_base(&self) -> Iso {
        crate::convert::iso_from_pose2(&self.base_true)
    }

    /// World pose of an arm's grasp frame (with displacement).
    pub fn t_map_grasp(&self, arm: Arm) -> Iso {
        self.t_map_base() * self.arm(arm).t_base_grasp_actual()
    }
}
