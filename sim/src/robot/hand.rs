//! The swept geometry of the robot: gripper fingers, palm and forearm in the grasp frame, and
//! the base and torso in the base frame.
//!
//! Grasp frame: origin midway along the fingers, between them; x points from the palm to the
//! finger tips (the approach direction), y from the right finger to the left one, z up when the
//! gripper is level.

use interfaces::GripperGeometry;
use parry3d::math::{Pose as Iso, Vector};
use parry3d::shape::SharedShape;

/// Finger thickness across the closing direction, metres.
pub const FINGER_THICKNESS_M: f32 = 0.015;
/// Palm depth along x, metres.
pub const PALM_DEPTH_M: f32 = 0.03;
/// Forearm radius, metres.
pub const FOREARM_RADIUS_M: f32 = 0.035;
/// Forearm length behind the wrist, metres.
pub const FOREARM_LENGTH_M: f32 = 0.25;
/// Base footprint half extents and height, metres.
pub const BASE_HALF_M: [f32; 3] = [0.3, 0.3, 0.125];
/// Torso half extents in x and y, metres; it reaches from the base to the shoulders.
pub const TORSO_HALF_M: [f32; 2] = [0.1, 0.17];

/// Which piece of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum HandPart {
    /// Finger at −y of the grasp frame.
    RightFinger,
    /// Finger at +y.
    LeftFinger,
    /// Palm.
    Palm,
    /// Forearm.
    Forearm,
}

impl HandPart {
    /// Name for messages.
    pub fn as_str(self) -> &'static str {
        match self {
            HandPart::RightFinger => "right finger",
            HandPart::LeftFinger => "left finger",
            HandPart::Palm => "palm",
            HandPart::Forearm => "forearm",
        }
    }
}

/// One piece of the hand and its pose in the grasp frame.
#[derive(Clone)]
pub struct HandPiece {
    /// Which piece.
    pub part: HandPart,
    /// Its shape.
    pub shape: SharedShape,
    /// Its pose in the grasp frame.
    pub t_grasp_part: Iso,
}

impl std::fmt::Debug for HandPiece {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HandPiece")
            .field("part", &self.part)
            .finish()
    }
}

/// Half the finger length (fingers span `x ∈ [-l/2, l/2]`).
pub fn half_finger(g: &GripperGeometry) -> f32 {
    g.finger_length_m as f32 / 2.0
}

/// The y offset of a finger's centre for an opening `width_m`.
pub fn finger_y(width_m: f32) -> f32 {
    width_m / 2.0 + FINGER_THICKNESS_M / 2.0
}

/// The pieces of a hand opened to `width_m`.
pub fn hand_pieces(g: &GripperGeometry, width_m: f32) -> Vec<HandPiece> {
    let hl = half_finger(g);
    let hz = g.height_m as f32 / 2.0;
    let finger = SharedShape::cuboid(hl, FINGER_THICKNESS_M / 2.0, hz);
    let palm_hy = g.max_opening_m as f32 / 2.0 + FINGER_THICKNESS_M;
    let at = |x: f32, y: f32| Iso::from_translation(Vector::new(x, y, 0.0));
    vec![
        HandPiece {
            part: HandPart::RightFinger,
            shape: finger.clone(),
            t_grasp_part: at(0.0, -finger_y(width_m)),
        },
        HandPiece {
            part: HandPart::LeftFinger,
            shape: finger,
            t_grasp_part: at(0.0, finger_y(width_m)),
        },
        HandPiece {
            part: HandPart::Palm,
            shape: SharedShape::cuboid(PALM_DEPTH_M / 2.0, palm_hy, hz + 0.005),
            t_grasp_part: at(-hl - PALM_DEPTH_M / 2.0, 0.0),
        },
        HandPiece {
            part: HandPart::Forearm,
            shape: SharedShape::capsule_x(FOREARM_LENGTH_M / 2.0, FOREARM_RADIUS_M),
            t_grasp_part: at(
                -hl - PALM_DEPTH_M - FOREARM_RADIUS_M - FOREARM_LENGTH_M / 2.0,
                0.0,
            ),
        },
    ]
}

/// The base and torso as `(name, shape, pose in the base frame)` for a torso lift.
pub fn body_pieces(lift_m: f32, torso_yaw_rad: f32) -> Vec<(&'static str, SharedShape, Iso)> {
    let [bx, by, bz] = BASE_HALF_M;
    let torso_top = lift_m + super::kinematics::SHOULDER_OVER_LIFT_M + 0.1;
    let torso_half_h = (torso_top - 2.0 * bz) / 2.0;
    vec![
        (
            "base",
            SharedShape::cuboid(bx, by, bz),
            Iso::from_translation(Vector::new(0.0, 0.0, bz)),
        ),
        (
            "torso",
            SharedShape::cuboid(TORSO_HALF_M[0], TORSO_HALF_M[1], torso_half_h),
            Iso::from_parts(
                Vector::new(-0.05, 0.0, 2.0 * bz + torso_half_h),
                parry3d::math::Rotation::from_rotation_z(torso_yaw_rad),
            ),
        ),
    ]
}
