//! Grasp planning requests and results.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::bulk::PointSet;
use crate::geometry::Pose;
use crate::robot_model::{Arm, RobotGeometry};

/// The two grasp primitives of the seed paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspKind {
    /// Gripper horizontal, approaching from the side, low above the support.
    Side,
    /// Gripper pitched 45° down, grasping with the finger tips from above.
    Top,
}

impl GraspKind {
    /// `"side"` or `"top"`.
    pub fn as_str(self) -> &'static str {
        match self {
            GraspKind::Side => "side",
            GraspKind::Top => "top",
        }
    }
}

impl std::fmt::Display for GraspKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A grasp request: the object, the obstacles around it and the support, in the base frame (z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspRequest {
    /// The object's points.
    pub object: PointSet,
    /// Every other point above the support plane.
    pub obstacles: PointSet,
    /// Height of the support plane, metres.
    pub support_height_m: f64,
    /// Robot geometry to plan for; the planner's configured one when absent.
    pub geometry: Option<RobotGeometry>,
    /// Grasp kinds to consider; both when empty.
    pub kinds: Vec<GraspKind>,
    /// Arms to consider; both when empty.
    pub arms: Vec<Arm>,
    /// Return every candidate with its score or rejection reason.
    pub with_candidates: bool,
}

/// One grasp: where the gripper goes and how.
///
/// The grasp frame sits at the gripper centre; x from the wrist to the finger tips, y from the
/// right to the left finger. Poses are in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grasp {
    /// Side or top.
    pub kind: GraspKind,
    /// The arm that executes it.
    pub arm: Arm,
    /// Final gripper pose.
    pub grasp_pose: Pose,
    /// Pose before the approach, behind the grasp along the grasp direction: 0.1 m for side
    /// grasps; for top grasps on the pitched approach line, 0.1 m above the object's top and at
    /// least 0.1 m above the support.
    pub pregrasp_pose: Pose,
    /// Object width across the closing direction, metres.
    pub width_m: f64,
    /// Ranking score in [0, 1]; higher is better.
    pub score: f64,
    /// True when the yaw was clamped to the arm's limit.
    pub yaw_clamped: bool,
}

/// Why the planner rejected a candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum RejectReason {
    /// The object is wider across the closing direction than the gripper opens.
    GraspWidth,
    /// The jaws would meet a box-like object's faces at a slant (a yaw clamped to the arm's
    /// limit): outside the friction cone, it would slip.
    ContactAngle,
    /// The object is too low for a side grasp.
    ObjectHeight,
    /// The grasp is outside the arm's reach from the shoulder.
    Reachability,
    /// An obstacle lies within upper-arm length of the shoulder.
    ShoulderCollision,
    /// An obstacle lies inside the forearm cone behind the grasp.
    ForearmCollision,
    /// An obstacle lies within the open gripper's radius of the grasp position.
    GripperCollision,
    /// The request excluded this arm or grasp kind.
    Excluded,
}

impl RejectReason {
    /// The snake_case name used in JSON and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            RejectReason::GraspWidth => "grasp_width",
            RejectReason::ContactAngle => "contact_angle",
            RejectReason::ObjectHeight => "object_height",
            RejectReason::Reachability => "reachability",
            RejectReason::ShoulderCollision => "shoulder_collision",
            RejectReason::ForearmCollision => "forearm_collision",
            RejectReason::GripperCollision => "gripper_collision",
            RejectReason::Excluded => "excluded",
        }
    }
}

impl std::fmt::Display for RejectReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A sampled candidate and what became of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspCandidate {
    /// The candidate (its `score` is 0 when rejected).
    pub grasp: Grasp,
    /// The first filter that rejected it, or `None` when feasible.
    pub rejected: Option<RejectReason>,
}

/// Pose and shape of the object as the planner measured it, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ObjectProperties {
    /// Centre of the bounding box; z is the support height plus half the object height.
    pub center_m: [f64; 3],
    /// Principal axes of the horizontal projection; `axes[0]` the major one.
    pub axes: [[f64; 2]; 2],
    /// Extents along `axes[0]`, `axes[1]`, and the height above the support, metres.
    pub extents_m: [f64; 3],
}

/// The planner's answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspPlan {
    /// The chosen grasp, or `None` when no candidate is feasible.
    pub chosen: Option<Grasp>,
    /// Number of sampled candidates.
    pub candidate_count: u32,
    /// Rejected candidates counted by reason (snake_case names).
    pub rejected: BTreeMap<String, u32>,
    /// Every candidate, when the request asked for them.
    pub candidates: Vec<GraspCandidate>,
    /// The object as measured.
    pub object: ObjectProperties,
    /// Planning time, milliseconds.
    pub planning_ms: f64,
}
