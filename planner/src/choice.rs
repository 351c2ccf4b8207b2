//! The choice between the best top and the best side grasp (seed paper, Sec. V-B.3): by the
//! object's height against its largest horizontal extent, with a small bias towards the
//! faster side grasps.

use interfaces::GraspKind;

use crate::candidate::Candidate;
use crate::options::PlannerOptions;

/// True when an object of this height and largest horizontal extent is better grasped from
/// the side: `height / extent + side_bias ≥ top_side_ratio`.
pub(crate) fn prefers_side(height_m: f64, largest_extent_m: f64, opts: &PlannerOptions) -> bool {
    height_m / largest_extent_m.max(1e-6) + opts.side_bias >= opts.top_side_ratio
}

/// The best-scoring feasible candidate of `kind` (the first of equals).
pub(crate) fn best_of(candidates: &[Candidate], kind: GraspKind) -> Option<&Candidate> {
    candidates
        .iter()
        .filter(|c| c.kind == kind && c.rejected.is_none())
        .fold(None, |best: Option<&Candidate>, c| match best {
            Some(b) if b.score >= c.score => Some(b),
            _ => Some(c),
        })
}

/// The chosen grasp: the best side or the best top grasp as [`prefers_side`] decides, or the
/// only kind with a feasible candidate.
pub(crate) fn choose<'a>(
    candidates: &'a [Candidate],
    height_m: f64,
    largest_extent_m: f64,
    opts: &PlannerOptions,
) -> Option<&'a Candidate> {
    match (
        best_of(candidates, GraspKind::Side),
        best_of(candidates, GraspKind::Top),
    ) {
        (Some(side), Some(top)) => Some(if prefers_side(height_m, largest_extent_m, opts) {
            side
        } else {
            top
        }),
        (side, top) => side.or(top),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::{Arm, RejectReason};

    fn cand(kind: GraspKind, score: f64, rejected: Option<RejectReason>) -> Candidate {
        Candidate {
            kind,
            arm: Arm::Right,
            grasp_m: [0.4, -0.2, 0.8],
            pregrasp_m: [0.3, -0.2, 0.8],
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            width_m: Some(0.05),
            yaw_clamped: false,
            score,
            rejected,
        }
    }

    #[test]
    fn tall_objects_go_to_the_side_flat_ones_to_the_top_with_a_side_bias() {
        let o = PlannerOptions::default();
        assert!(prefers_side(0.15, 0.13, &o), "filter box");
        assert!(!prefers_side(0.03, 0.11, &o), "tissues");
        // Slightly lower than wide still goes to the side: the bias.
        assert!(prefers_side(0.09, 0.10, &o));
        assert!(!prefers_side(
            0.09,
            0.10,
            &PlannerOptions {
                side_bias: 0.0,
                ..o
            }
        ));
    }

    #[test]
    fn choice_takes_the_best_of_the_preferred_kind_or_the_only_feasible_one() {
        let o = PlannerOptions::default();
        let cands = vec![
            cand(GraspKind::Side, 0.4, None),
            cand(GraspKind::Side, 0.9, Some(RejectReason::GripperCollision)),
            cand(GraspKind::Side, 0.6, None),
            cand(GraspKind::Top, 0.8, None),
        ];
        let side = choose(&cands, 0.2, 0.1, &o).unwrap();
        assert_eq!((side.kind, side.score), (GraspKind::Side, 0.6));
        let top = choose(&cands, 0.02, 0.1, &o).unwrap();
        assert_eq!((top.kind, top.score), (GraspKind::Top, 0.8));
        let only_top = choose(&cands[1..2], 0.2, 0.1, &o);
        assert!(only_top.is_none(), "a rejected candidate is never chosen");
        let only = choose(&cands[3..], 0.2, 0.1, &o).unwrap();
        assert_eq!(only.kind, GraspKind::Top);
    }
}
