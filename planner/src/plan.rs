//! The entry point: object and obstacle points in, a [`GraspPlan`] out.

use std::collections::BTreeMap;
use std::time::Instant;

use interfaces::{GraspPlan, RobotGeometry};

use crate::candidate::Candidate;
use crate::choice::choose;
use crate::error::PlanError;
use crate::filters::{
    CollisionChecker, collision_bounds, contact_off_angle, feasibility_rejection,
    side_jaw_contact_m,
};
use crate::footprint::Footprint;
use crate::obstacle_grid::ObstacleGrid;
use crate::options::PlannerOptions;
use crate::ranking::{contact_score, criteria, score};
use crate::sampling::{Realizer, samples};

fn check_finite(field: &'static str, points: &[[f32; 3]]) -> Result<(), PlanError> {
    match points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        Some(index) => Err(PlanError::NonFinitePoint {
            field,
            index,
            point: points[index],
        }),
        None => Ok(()),
    }
}

/// Plans a grasp on the object (seed paper, Sec. V): measures it, samples side and top
/// candidates, filters them, ranks the feasible ones and chooses between the best side and
/// the best top grasp.
///
/// Points are in the base frame (x forward, y left, z up), metres; `obstacle_points` are all
/// other points above the support plane at `support_height_m`. When no candidate survives,
/// the plan's `chosen` is `None` and `rejected` counts the reasons. Fails, naming the field,
/// on an invalid geometry or option, non-finite values, fewer than three object points, or
/// object points that coincide, are collinear or lie below the support.
///
/// ```
/// use interfaces::{GraspKind, RobotGeometry};
/// use planner::{PlannerOptions, plan};
///
/// // A 6 cm wide, 12 cm tall box in front of the right arm: grasped from the side.
/// let mut object = Vec::new();
/// for i in 0..=10 {
///     for k in 0..=12 {
///         let (y, z) = (-0.23 + 0.006 * i as f32, 0.75 + 0.01 * k as f32);
///         object.push([0.42, y, z]); // front face
///         object.push([0.42 + 0.006 * i as f32, -0.2, 0.87]); // top
///     }
/// }
/// let plan = plan(&object, &[], 0.75, &RobotGeometry::cosero(), &PlannerOptions::default()).unwrap();
/// assert_eq!(plan.chosen.unwrap().kind, GraspKind::Side);
/// ```
pub fn plan(
    object_points: &[[f32; 3]],
    obstacle_points: &[[f32; 3]],
    support_height_m: f64,
    geometry: &RobotGeometry,
    options: &PlannerOptions,
) -> Result<GraspPlan, PlanError> {
    let started = Instant::now();
    validate(
        object_points,
        obstacle_points,
        support_height_m,
        geometry,
        options,
    )?;
    let fp = Footprint::measure(object_points, support_height_m)?;
    let mut candidates = feasible_candidates(&fp, geometry, options);
    check_collisions(&mut candidates, obstacle_points, &fp, geometry, options);
    let chosen = choose(&candidates, fp.height_m, fp.largest_extent_m(), options);
    let mut rejected: BTreeMap<String, u32> = BTreeMap::new();
    for reason in candidates.iter().filter_map(|c| c.rejected) {
        *rejected.entry(reason.as_str().to_owned()).or_default() += 1;
    }
    Ok(GraspPlan {
        chosen: chosen.copied().map(Candidate::to_grasp),
        candidate_count: u32::try_from(candidates.len()).unwrap_or(u32::MAX),
        rejected,
        candidates: if options.with_candidates {
            candidates
                .iter()
                .copied()
                .map(Candidate::to_message)
                .collect()
        } else {
            Vec::new()
        },
        object: fp.properties(),
        planning_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// Checks the geometry, the options, the support height and every point.
fn validate(
    object_points: &[[f32; 3]],
    obstacle_points: &[[f32; 3]],
    support_height_m: f64,
    geometry: &RobotGeometry,
    options: &PlannerOptions,
) -> Result<(), PlanError> {
    geometry.validate()?;
    options.validate()?;
    if !support_height_m.is_finite() {
        return Err(PlanError::SupportHeight(support_height_m));
    }
    check_finite("object", object_points)?;
    check_finite("obstacles", obstacle_points)?;
    if object_points.len() < 3 {
        return Err(PlanError::TooFewPoints {
            field: "object",
            count: object_points.len(),
        });
    }
    Ok(())
}

/// Every sample given to an arm, with the first feasibility filter it fails.
fn feasible_candidates(
    fp: &Footprint,
    geometry: &RobotGeometry,
    options: &PlannerOptions,
) -> Vec<Candidate> {
    let arms = options.allowed_arms();
    let realizer = Realizer {
        fp,
        geometry,
        opts: options,
    };
    samples(fp, geometry, options)
        .iter()
        .map(|s| {
            let mut c = realizer.assign(s, &arms);
            c.rejected = feasibility_rejection(&c, fp, geometry, options);
            c
        })
        .collect()
}

/// Runs the collision filters on the still feasible candidates and scores the survivors.
/// Obstacles matter only where those candidates' collision shapes reach, so only that region
/// is bucketed.
fn check_collisions(
    candidates: &mut [Candidate],
    obstacle_points: &[[f32; 3]],
    fp: &Footprint,
    geometry: &RobotGeometry,
    options: &PlannerOptions,
) {
    let mut region: Option<([f64; 2], [f64; 2])> = None;
    for c in candidates.iter().filter(|c| c.rejected.is_none()) {
        let (lo, hi) = collision_bounds(c, geometry, options.robot_center_m);
        region = Some(match region {
            None => (lo, hi),
            Some((rl, rh)) => (
                [rl[0].min(lo[0]), rl[1].min(lo[1])],
                [rh[0].max(hi[0]), rh[1].max(hi[1])],
            ),
        });
    }
    let Some((lo, hi)) = region else {
        return;
    };
    let grid = ObstacleGrid::build(obstacle_points, lo, hi, options.obstacle_cell_m);
    let checker = CollisionChecker::new(geometry, options.robot_center_m, &grid);
    for c in candidates.iter_mut().filter(|c| c.rejected.is_none()) {
        c.rejected = checker.rejection(c);
        if c.rejected.is_none() {
            let arm = geometry.arm(c.arm);
            let off = contact_off_angle(c, fp, &geometry.gripper);
            let jaws = side_jaw_contact_m(c, fp, &geometry.gripper);
            let contact = contact_score(off, jaws, options.max_contact_angle_rad);
            let k = criteria(c, fp, arm, &geometry.gripper, contact);
            c.score = score(&k, &geometry.weights, options.contact_weight);
        }
    }
}
