//! Tuning of the planner that is not robot geometry: sampling density, the top/side choice,
//! and what a request asks for.

use interfaces::{Arm, GraspKind};
use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// How the planner samples, chooses and reports; [`Default`] is what the tests and the service use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerOptions {
    /// Side-grasp pre-grasp poses on the ellipse, in equal angle steps (16: every 22.5°).
    pub side_candidates: usize,
    /// Top-grasp positions along each principal axis, equidistant over the extent (5).
    pub top_candidates_per_axis: usize,
    /// Height-to-largest-horizontal-extent ratio at which side and top grasps are equally
    /// appropriate (1.0: as tall as wide).
    pub top_side_ratio: f64,
    /// Bias towards the faster side grasps, added to the ratio before it is compared (0.15).
    pub side_bias: f64,
    /// Finger tips of a top grasp reach this far below the object's top, metres (0.03).
    pub top_grasp_depth_m: f64,
    /// Finger tips of a top grasp stay this far above the support, metres (0.005).
    pub top_tip_clearance_m: f64,
    /// Objects no taller than this are thin: the finger tips of their top grasps come down to
    /// `thin_top_tip_clearance_m` instead, metres (0.03).
    pub thin_object_height_m: f64,
    /// Finger tips of a top grasp on a thin object stay this far above the support, metres
    /// (0.002): low enough that the pads, not only the tips, reach the object's widest part
    /// (a 12 mm pen's faces within the friction cone span 3.3–8.7 mm above the table).
    pub thin_top_tip_clearance_m: f64,
    /// The robot's centre in the base frame, `[x, y]` metres: the forearm cone is extended
    /// towards it to cover the reaching motion (the base origin).
    pub robot_center_m: [f64; 2],
    /// Cell size of the 2-D obstacle grid, metres (0.025).
    pub obstacle_cell_m: f64,
    /// Largest angle between the closing direction and a box-like object's principal axis,
    /// radians (14°: a jaw that far off a face touches it, within the pads' 1.5 mm compliance,
    /// over 6 mm along the finger, just above the 5 mm a grip needs, with the arm's ±2°).
    pub max_contact_angle_rad: f64,
    /// Weight of the contact criterion in the ranking, beside the robot's four
    /// (`RankingWeights`, 1 each): how well the jaws meet the object, square to its faces or,
    /// on a round footprint, over a length of it (1.0).
    pub contact_weight: f64,
    /// Grasp kinds to consider; both when empty. Others are rejected as `excluded`.
    pub kinds: Vec<GraspKind>,
    /// Arms to consider; both when empty.
    pub arms: Vec<Arm>,
    /// Return every candidate with its score or rejection reason.
    pub with_candidates: bool,
}

impl Default for PlannerOptions {
    fn default() -> Self {
        Self {
            side_candidates: 16,
            top_candidates_per_axis: 5,
            top_side_ratio: 1.0,
            side_bias: 0.15,
            top_grasp_depth_m: 0.03,
            top_tip_clearance_m: 0.005,
            thin_object_height_m: 0.03,
            thin_top_tip_clearance_m: 0.002,
            robot_center_m: [0.0, 0.0],
            obstacle_cell_m: 0.025,
            max_contact_angle_rad: 14f64.to_radians(),
            contact_weight: 1.0,
            kinds: Vec::new(),
            arms: Vec::new(),
            with_candidates: false,
        }
    }
}

impl PlannerOptions {
    /// Checks every option; the error names the field and what is valid.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field, value: String, valid| {
            Err(PlanError::Option {
                field,
                value,
                valid,
            })
        };
        if !(1..=720).contains(&self.side_candidates) {
            return bad(
                "side_candidates",
                self.side_candidates.to_string(),
                "1..=720",
            );
        }
        if !(1..=200).contains(&self.top_candidates_per_axis) {
            let v = self.top_candidates_per_axis.to_string();
            return bad("top_candidates_per_axis", v, "1..=200");
        }
        let finite_non_negative = [
            ("top_side_ratio", self.top_side_ratio),
            ("side_bias", self.side_bias),
            ("top_grasp_depth_m", self.top_grasp_depth_m),
            ("top_tip_clearance_m", self.top_tip_clearance_m),
            ("thin_object_height_m", self.thin_object_height_m),
            ("thin_top_tip_clearance_m", self.thin_top_tip_clearance_m),
            ("contact_weight", self.contact_weight),
        ];
        for (field, v) in finite_non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v.to_string(), "a finite number >= 0");
            }
        }
        if !self.robot_center_m.iter().all(|v| v.is_finite()) {
            let v = format!("{:?}", self.robot_center_m);
            return bad("robot_center_m", v, "finite coordinates in metres");
        }
        if !(self.obstacle_cell_m.is_finite() && (0.005..=0.5).contains(&self.obstacle_cell_m)) {
            let v = self.obstacle_cell_m.to_string();
            return bad("obstacle_cell_m", v, "a cell size in 0.005..=0.5 metres");
        }
        let a = self.max_contact_angle_rad;
        if !(a.is_finite() && (0.0..=std::f64::consts::FRAC_PI_4).contains(&a)) {
            return bad(
                "max_contact_angle_rad",
                a.to_string(),
                "an angle in 0..=π/4 radians",
            );
        }
        Ok(())
    }

    /// True when the request lets the planner use `kind`.
    pub fn allows_kind(&self, kind: GraspKind) -> bool {
        self.kinds.is_empty() || self.kinds.contains(&kind)
    }

    /// The arms the request lets the planner use, right first.
    pub fn allowed_arms(&self) -> Vec<Arm> {
        [Arm::Right, Arm::Left]
            .into_iter()
            .filter(|a| self.arms.is_empty() || self.arms.contains(a))
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_zero_side_candidates_is_named() {
        PlannerOptions::default().validate().unwrap();
        let o = PlannerOptions {
            side_candidates: 0,
            ..Default::default()
        };
        let e = o.validate().unwrap_err().to_string();
        assert!(
            e.contains("side_candidates") && e.contains("1..=720"),
            "{e}"
        );
    }

    #[test]
    fn nan_bias_is_named() {
        let o = PlannerOptions {
            side_bias: f64::NAN,
            ..Default::default()
        };
        assert!(o.validate().unwrap_err().to_string().contains("side_bias"));
    }
}
