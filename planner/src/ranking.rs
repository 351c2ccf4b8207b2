//! Ranking of feasible grasps (seed paper, Sec. V-B.3): the paper's four criteria and how
//! well the jaws meet the object (square to its faces, or, on a round footprint, over how
//! much of their length), each mapped to [0, 1] with 1 the best, combined as their weighted
//! mean.

use interfaces::{ArmGeometry, GripperGeometry, RankingWeights};

use crate::candidate::Candidate;
use crate::footprint::Footprint;

/// The criteria of one candidate, each in [0, 1], higher is better.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Criteria {
    /// Closeness of the grasp to the object centre.
    pub center_distance: f64,
    /// Closeness of the width to the preferred width.
    pub width: f64,
    /// Alignment of the grasp direction with the line from the shoulder to the grasp.
    pub orientation: f64,
    /// Closeness of the grasp to the shoulder.
    pub shoulder_distance: f64,
    /// How well the jaws meet the object: square to its faces (or its own axis under the
    /// fingers), or, on a round footprint, over a length of its outline.
    pub contact: f64,
}

/// `1 − d / half_diagonal` for the horizontal distance d of the grasp from the box centre.
pub(crate) fn center_distance_score(
    grasp_xy: [f64; 2],
    center_xy: [f64; 2],
    half_diagonal_m: f64,
) -> f64 {
    let d = (grasp_xy[0] - center_xy[0]).hypot(grasp_xy[1] - center_xy[1]);
    (1.0 - d / half_diagonal_m.max(1e-6)).clamp(0.0, 1.0)
}

/// `1 − |w − w_pref| / w_pref`, clamped to [0, 1].
pub(crate) fn width_score(width_m: f64, preferred_width_m: f64) -> f64 {
    (1.0 - (width_m - preferred_width_m).abs() / preferred_width_m).clamp(0.0, 1.0)
}

/// `1 − angle / π` for the horizontal angle between the line from the shoulder to the grasp
/// and the grasp direction.
pub(crate) fn orientation_score(
    shoulder_xy: [f64; 2],
    grasp_xy: [f64; 2],
    approach_xy: [f64; 2],
) -> f64 {
    let line = [grasp_xy[0] - shoulder_xy[0], grasp_xy[1] - shoulder_xy[1]];
    let norm = line[0].hypot(line[1]);
    if norm < 1e-9 {
        return 0.0;
    }
    let cos = ((line[0] * approach_xy[0] + line[1] * approach_xy[1]) / norm).clamp(-1.0, 1.0);
    1.0 - cos.acos() / std::f64::consts::PI
}

/// `1 − d / (r_u + r_f)` for the 3-D distance d of the grasp from the shoulder.
pub(crate) fn shoulder_distance_score(grasp_m: [f64; 3], arm: &ArmGeometry) -> f64 {
    let s = arm.shoulder_base_m;
    let d = (0..3)
        .map(|k| (grasp_m[k] - s[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    (1.0 - d / (arm.upper_arm_m + arm.forearm_m)).clamp(0.0, 1.0)
}

/// A jaw meeting the object over this length along the approach holds it fully for the
/// contact criterion, metres.
pub(crate) const FULL_JAW_CONTACT_M: f64 = 0.02;

/// How well the jaws meet the object, in [0, 1]: `1 − angle / max_angle` for the angle they
/// close off square to its faces ([`crate::filters::contact_off_angle`]), else, for a side
/// grasp of a round footprint, the shorter jaw's contact
/// ([`crate::filters::side_jaw_contact_m`]) over [`FULL_JAW_CONTACT_M`]; 1 when neither is
/// known. The contact-angle filter passes up to `max_angle`, but a pad meets a face, or a
/// round section, turned that far over only a few millimetres at its end, which the arm's
/// error can halve, and a jaw on a cup's handle meets its tube over less than a centimetre:
/// of two grasps otherwise alike, the one whose pads lie on the object holds.
pub(crate) fn contact_score(
    off_rad: Option<f64>,
    jaw_contact_m: Option<f64>,
    max_angle_rad: f64,
) -> f64 {
    match (off_rad, jaw_contact_m) {
        (Some(a), _) => (1.0 - a / max_angle_rad.max(1e-6)).clamp(0.0, 1.0),
        (None, Some(l)) => (l / FULL_JAW_CONTACT_M).clamp(0.0, 1.0),
        (None, None) => 1.0,
    }
}

/// The criteria of a candidate; `contact` its [`contact_score`].
pub(crate) fn criteria(
    c: &Candidate,
    fp: &Footprint,
    arm: &ArmGeometry,
    gripper: &GripperGeometry,
    contact: f64,
) -> Criteria {
    let s = arm.shoulder_base_m;
    Criteria {
        contact,
        center_distance: center_distance_score(c.grasp_xy(), fp.center_xy_m, fp.half_diagonal_m()),
        width: width_score(c.width_m.unwrap_or(0.0), gripper.preferred_width_m),
        orientation: orientation_score([s[0], s[1]], c.grasp_xy(), c.approach_xy()),
        shoulder_distance: shoulder_distance_score(c.grasp_m, arm),
    }
}

/// The weighted mean of the criteria, in [0, 1] (weights are validated to sum above 0, the
/// contact weight to be at least 0).
pub(crate) fn score(k: &Criteria, w: &RankingWeights, contact_weight: f64) -> f64 {
    let sum = w.center_distance + w.width + w.orientation + w.shoulder_distance + contact_weight;
    (w.center_distance * k.center_distance
        + w.width * k.width
        + w.orientation * k.orientation
        + w.shoulder_distance * k.shoulder_distance
        + contact_weight * k.contact)
        / sum
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::RobotGeometry;

    #[test]
    fn center_distance_prefers_grasps_near_the_centre() {
        let c = [0.5, 0.0];
        assert_eq!(center_distance_score(c, c, 0.1), 1.0);
        assert!((center_distance_score([0.55, 0.0], c, 0.1) - 0.5).abs() < 1e-12);
        assert_eq!(center_distance_score([0.8, 0.0], c, 0.1), 0.0);
    }

    #[test]
    fn width_prefers_the_preferred_width() {
        assert_eq!(width_score(0.08, 0.08), 1.0);
        assert!((width_score(0.06, 0.08) - 0.75).abs() < 1e-12);
        assert!((width_score(0.10, 0.08) - 0.75).abs() < 1e-12);
        assert_eq!(width_score(0.0, 0.08), 0.0);
    }

    #[test]
    fn orientation_prefers_grasps_pointing_away_from_the_shoulder() {
        let s = [0.0, -0.2];
        let g = [0.4, -0.2];
        assert_eq!(orientation_score(s, g, [1.0, 0.0]), 1.0);
        assert!((orientation_score(s, g, [0.0, 1.0]) - 0.5).abs() < 1e-12);
        assert!(orientation_score(s, g, [-1.0, 0.0]).abs() < 1e-12);
    }

    #[test]
    fn shoulder_distance_prefers_closer_grasps() {
        let arm = RobotGeometry::cosero().right;
        let near = shoulder_distance_score([0.3, -0.2, 1.05], &arm);
        let far = shoulder_distance_score([0.6, -0.2, 1.05], &arm);
        assert!((near - (1.0 - 0.3 / 0.63)).abs() < 1e-12 && far < near);
    }

    #[test]
    fn score_is_the_weighted_mean() {
        let k = Criteria {
            center_distance: 1.0,
            width: 0.0,
            orientation: 0.5,
            shoulder_distance: 0.5,
            contact: 0.5,
        };
        let mut w = RobotGeometry::cosero().weights;
        assert!((score(&k, &w, 0.0) - 0.5).abs() < 1e-12);
        assert!((score(&k, &w, 1.0) - 0.5).abs() < 1e-12);
        w.width = 0.0;
        w.orientation = 0.0;
        w.shoulder_distance = 0.0;
        assert_eq!(score(&k, &w, 0.0), 1.0);
        assert!((score(&k, &w, 1.0) - 0.75).abs() < 1e-12);
    }

    #[test]
    fn contact_prefers_square_jaws_and_jaws_on_the_object() {
        let limit = 14f64.to_radians();
        assert_eq!(contact_score(Some(0.0), None, limit), 1.0);
        assert!((contact_score(Some(7f64.to_radians()), None, limit) - 0.5).abs() < 1e-12);
        assert_eq!(contact_score(Some(20f64.to_radians()), None, limit), 0.0);
        assert!((contact_score(None, Some(0.005), limit) - 0.25).abs() < 1e-12);
        assert_eq!(contact_score(None, Some(0.03), limit), 1.0);
        assert_eq!(contact_score(None, None, limit), 1.0);
    }
}
