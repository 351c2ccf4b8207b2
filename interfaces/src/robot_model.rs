//! The robot's geometry as data: what the planner plans for and the simulator simulates.
//!
//! Defaults describe a Cosero-like robot (seed paper, Sec. III-A): two anthropomorphic arms
//! with human-like proportions, parallel grippers, a torso lift of 0.9 m.

use serde::{Deserialize, Serialize};

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    /// The right arm (at −y in the base frame).
    Right,
    /// The left arm (at +y).
    Left,
}

impl Arm {
    /// `"right"` or `"left"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Arm::Right => "right",
            Arm::Left => "left",
        }
    }

    /// The other arm.
    pub fn other(self) -> Arm {
        match self {
            Arm::Right => Arm::Left,
            Arm::Left => Arm::Right,
        }
    }
}

impl std::fmt::Display for Arm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Arm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "right" => Ok(Arm::Right),
            "left" => Ok(Arm::Left),
            _ => Err(format!("unknown arm `{s}`; expected `right` or `left`")),
        }
    }
}

/// One arm's geometry for planning, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmGeometry {
    /// Which arm this is.
    pub arm: Arm,
    /// Shoulder position in the base frame at the current torso height, metres.
    pub shoulder_base_m: [f64; 3],
    /// Upper-arm length r_u, metres.
    pub upper_arm_m: f64,
    /// Forearm length r_f (elbow to grasp centre), metres.
    pub forearm_m: f64,
    /// Opening angle α of the forearm collision cone, radians.
    pub cone_opening_rad: f64,
    /// Smallest grasp yaw (direction of the grasp x axis about z), radians.
    pub yaw_min_rad: f64,
    /// Largest grasp yaw, radians.
    pub yaw_max_rad: f64,
}

/// The parallel gripper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperGeometry {
    /// Largest opening between the fingers, metres.
    pub max_opening_m: f64,
    /// Vertical extent of the fingers when the gripper is horizontal, metres.
    pub height_m: f64,
    /// Finger length from the palm to the tips, metres.
    pub finger_length_m: f64,
    /// Preferred grasp width, metres (0.08 in the paper).
    pub preferred_width_m: f64,
    /// Thickness of each finger across the closing direction, metres.
    pub finger_thickness_m: f64,
    /// Depth of the palm behind the fingers along the approach, metres.
    pub palm_depth_m: f64,
    /// Clearance the open gripper keeps from obstacles while it moves from the pre-grasp to
    /// the grasp (perception and execution error), metres.
    pub clearance_m: f64,
}

/// Weights of the ranking criteria (seed paper, Sec. V-B.3); the score is their weighted mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RankingWeights {
    /// Distance of the grasp to the object centre.
    pub center_distance: f64,
    /// Closeness of the width to the preferred width.
    pub width: f64,
    /// Angle between the line to the shoulder and the grasp direction.
    pub orientation: f64,
    /// Distance from the shoulder.
    pub shoulder_distance: f64,
}

/// Everything the planner needs to know about the robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotGeometry {
    /// Right arm.
    pub right: ArmGeometry,
    /// Left arm.
    pub left: ArmGeometry,
    /// The gripper (both arms have the same).
    pub gripper: GripperGeometry,
    /// Ranking weights.
    pub weights: RankingWeights,
    /// Distance of the pre-grasp behind the grasp along the grasp direction, metres (0.1).
    pub pregrasp_distance_m: f64,
    /// Side grasps sit this far above half the gripper height over the support, metres (0.03).
    pub side_grasp_clearance_m: f64,
    /// Side grasps need objects at least this tall, metres.
    pub side_grasp_min_height_m: f64,
    /// Pitch of top grasps below the horizontal, radians (45°).
    pub top_grasp_pitch_rad: f64,
    /// Shoulder height above the torso lift's zero, metres: shoulder z = lift + this.
    pub shoulder_height_over_lift_m: f64,
}

impl RobotGeometry {
    /// The Cosero-like default: shoulders 0.2 m either side of the torso axis, 0.3 m upper arm,
    /// 0.33 m forearm to the grasp centre, a 0.12 m opening, the paper's 0.08 m preferred width.
    /// Shoulder height is lift + 0.45 m, so the 0.9 m lift puts the shoulders between 0.45 m
    /// (grasps from the floor) and 1.35 m (a 1.0 m shelf); the defaults place them for a lift
    /// of 0.60 m (shoulder height 1.05 m, 0.3 m above a 0.75 m table).
    ///
    /// The planner's 2-D checks contain the open gripper swept along its approach: its
    /// footprint (0.12 m opening, 0.015 m fingers, 0.03 m palm) swept from the pre-grasp to the
    /// grasp with 0.01 m clearance, and the forearm cone of opening α = 65° behind the grasp.
    pub fn cosero() -> Self {
        let lift_m = 0.60;
        let shoulder_height_over_lift_m = 0.45;
        let z = lift_m + shoulder_height_over_lift_m;
        let right = ArmGeometry {
            arm: Arm::Right,
            shoulder_base_m: [0.0, -0.20, z],
            upper_arm_m: 0.30,
            forearm_m: 0.33,
            cone_opening_rad: 65f64.to_radians(),
            yaw_min_rad: 0.0,
            yaw_max_rad: std::f64::consts::FRAC_PI_2,
        };
        let left = ArmGeometry {
            arm: Arm::Left,
            shoulder_base_m: [0.0, 0.20, z],
            yaw_min_rad: -std::f64::consts::FRAC_PI_2,
            yaw_max_rad: 0.0,
            ..right
        };
        RobotGeometry {
            right,
            left,
            gripper: GripperGeometry {
                max_opening_m: 0.12,
                height_m: 0.05,
                finger_length_m: 0.08,
                preferred_width_m: 0.08,
                finger_thickness_m: 0.015,
                palm_depth_m: 0.03,
                clearance_m: 0.01,
            },
            weights: RankingWeights {
                center_distance: 1.0,
                width: 1.0,
                orientation: 1.0,
                shoulder_distance: 1.0,
            },
            pregrasp_distance_m: 0.10,
            side_grasp_clearance_m: 0.03,
            side_grasp_min_height_m: 0.06,
            top_grasp_pitch_rad: std::f64::consts::FRAC_PI_4,
            shoulder_height_over_lift_m,
        }
    }

    /// The geometry of one arm.
    pub fn arm(&self, arm: Arm) -> &ArmGeometry {
        match arm {
            Arm::Right => &self.right,
            Arm::Left => &self.left,
        }
    }

    /// Moves both shoulders to the height that a torso lift of `lift_m` gives.
    pub fn with_lift(mut self, lift_m: f64) -> Self {
        let z = lift_m + self.shoulder_height_over_lift_m;
        self.right.shoulder_base_m[2] = z;
        self.left.shoulder_base_m[2] = z;
        self
    }

    /// Checks every length, angle and weight; the error names the field and what is valid.
    pub fn validate(&self) -> Result<(), GeometryError> {
        fn check(
            field: String,
            v: f64,
            ok: bool,
            valid: &'static str,
        ) -> Result<(), GeometryError> {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(GeometryError {
                    field,
                    value: v,
                    valid,
                })
            }
        }
        let positive =
            |field: &str, v: f64| check(field.to_owned(), v, v > 0.0, "a finite number > 0");
        let non_negative =
            |field: &str, v: f64| check(field.to_owned(), v, v >= 0.0, "a finite number >= 0");
        for (side, a) in [("right", &self.right), ("left", &self.left)] {
            positive(&format!("{side}.upper_arm_m"), a.upper_arm_m)?;
            positive(&format!("{side}.forearm_m"), a.forearm_m)?;
            check(
                format!("{side}.cone_opening_rad"),
                a.cone_opening_rad,
                a.cone_opening_rad > 0.0 && a.cone_opening_rad < std::f64::consts::PI,
                "an angle in (0, π) radians",
            )?;
            for (i, v) in a.shoulder_base_m.iter().enumerate() {
                check(
                    format!("{side}.shoulder_base_m[{i}]"),
                    *v,
                    true,
                    "a finite coordinate",
                )?;
            }
            check(
                format!("{side}.yaw_min_rad"),
                a.yaw_min_rad,
                true,
                "a finite angle",
            )?;
            check(
                format!("{side}.yaw_max_rad"),
                a.yaw_max_rad,
                a.yaw_max_rad >= a.yaw_min_rad,
                "a finite angle >= yaw_min_rad",
            )?;
        }
        let g = &self.gripper;
        positive("gripper.max_opening_m", g.max_opening_m)?;
        positive("gripper.height_m", g.height_m)?;
        positive("gripper.finger_length_m", g.finger_length_m)?;
        positive("gripper.preferred_width_m", g.preferred_width_m)?;
        positive("gripper.finger_thickness_m", g.finger_thickness_m)?;
        non_negative("gripper.palm_depth_m", g.palm_depth_m)?;
        non_negative("gripper.clearance_m", g.clearance_m)?;
        let w = &self.weights;
        non_negative("weights.center_distance", w.center_distance)?;
        non_negative("weights.width", w.width)?;
        non_negative("weights.orientation", w.orientation)?;
        non_negative("weights.shoulder_distance", w.shoulder_distance)?;
        let sum = w.center_distance + w.width + w.orientation + w.shoulder_distance;
        check(
            "weights".to_owned(),
            sum,
            sum > 0.0,
            "at least one weight > 0",
        )?;
        positive("pregrasp_distance_m", self.pregrasp_distance_m)?;
        non_negative("side_grasp_clearance_m", self.side_grasp_clearance_m)?;
        non_negative("side_grasp_min_height_m", self.side_grasp_min_height_m)?;
        positive("top_grasp_pitch_rad", self.top_grasp_pitch_rad)?;
        non_negative(
            "shoulder_height_over_lift_m",
            self.shoulder_height_over_lift_m,
        )?;
        Ok(())
    }
}

impl Default for RobotGeometry {
    fn default() -> Self {
        Self::cosero()
    }
}

/// A robot geometry field with a value that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("robot geometry field `{field}` is {value}; expected {valid}")]
pub struct GeometryError {
    /// Dotted field path, e.g. `right.forearm_m`.
    pub field: String,
    /// The value found.
    pub value: f64,
    /// What would be valid.
    pub valid: &'static str,
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        RobotGeometry::cosero().validate().unwrap();
    }

    #[test]
    fn negative_length_names_field() {
        let mut g = RobotGeometry::cosero();
        g.left.forearm_m = -0.1;
        let e = g.validate().unwrap_err();
        assert_eq!(e.field, "left.forearm_m");
        assert!(e.to_string().contains("> 0"));
    }
}
