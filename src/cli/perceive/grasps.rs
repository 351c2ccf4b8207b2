//! `mantis perceive FILE --grasps`: a grasp plan for every perceived object (seed paper,
//! Sec. V, with [`planner::plan`]), as text or as the JSON `grasps` array ([`GraspsOutput`], its
//! fields in docs/json-outputs.md).
//!
//! Each object is planned against every other point above the support plane: the other
//! objects' points and the scene's other points (clusters too small or too large to be
//! objects). The support height is the plane's height under the object's box centre; the
//! robot stands as [`RobotPlacement`] places it.

use std::time::Instant;

use interfaces::{Grasp, GraspCandidate, GraspPlan, Pose};
use perception::Scene;
use planner::{PlanError, PlannerOptions};
use std::collections::BTreeMap;

use serde::Serialize;

use super::super::rounding::{round, round_all};
use super::robot_placement::{PlacedRobot, RobotPlacement};

/// The plan of one perceived object.
#[derive(Debug)]
pub struct ObjectPlan {
    /// Index of the object in the scene (its `id` in the JSON).
    pub object: usize,
    /// The plan, or why the planner refused the object's points.
    pub outcome: Result<GraspPlan, PlanError>,
    /// Median time of [`planner::plan`] on this object over the runs, milliseconds.
    pub planning_ms: f64,
}

/// Grasp plans for every object of a scene.
#[derive(Debug)]
pub struct SceneGrasps {
    /// The robot the plans are for; `None` when the scene has no support plane.
    pub robot: Option<PlacedRobot>,
    /// One plan per object, in object order.
    pub plans: Vec<ObjectPlan>,
    /// Median time to plan every object of the scene (obstacle gathering included) over the
    /// runs, milliseconds.
    pub planning_ms: f64,
}

/// Every point above the support plane except those of object `index`, into `out`.
pub fn obstacles_of(scene: &Scene, index: usize, out: &mut Vec<[f32; 3]>) {
    out.clear();
    for (k, o) in scene.objects.iter().enumerate() {
        if k != index {
            out.extend_from_slice(&o.points_base);
        }
    }
    out.extend_from_slice(&scene.other_points);
}

/// One run: a plan per object and the time each took, milliseconds.
fn plan_once(
    scene: &Scene,
    robot: &PlacedRobot,
    options: &PlannerOptions,
) -> Vec<(Result<GraspPlan, PlanError>, f64)> {
    let Some(support) = &scene.support else {
        return Vec::new();
    };
    let mut obstacles = Vec::new();
    scene
        .objects
        .iter()
        .enumerate()
        .map(|(index, object)| {
            let started = Instant::now();
            obstacles_of(scene, index, &mut obstacles);
            let [x, y, _] = object.box_center_m;
            let support_height_m = support.fit.z_at(x, y);
            let outcome = planner::plan(
                &object.points_base,
                &obstacles,
                support_height_m,
                &robot.geometry,
                options,
            );
            (outcome, started.elapsed().as_secs_f64() * 1e3)
        })
        .collect()
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(0.0)
}

/// Plans every object of `scene` `repeat` times (at least once) and keeps the last plans
/// with the median times. `with_candidates` keeps every candidate in the plans.
pub fn plan_scene(
    scene: &Scene,
    placement: &RobotPlacement,
    with_candidates: bool,
    repeat: u32,
) -> SceneGrasps {
    let Some(support) = &scene.support else {
        return SceneGrasps {
            robot: None,
            plans: Vec::new(),
            planning_ms: 0.0,
        };
    };
    let robot = placement.place(&support.fit);
    let options = PlannerOptions {
        robot_center_m: robot.base_xy_m,
        with_candidates,
        ..PlannerOptions::default()
    };
    let mut totals_ms = Vec::new();
    let mut per_object_ms = vec![Vec::new(); scene.objects.len()];
    let mut last = Vec::new();
    for _ in 0..repeat.max(1) {
        let started = Instant::now();
        last = plan_once(scene, &robot, &options);
        totals_ms.push(started.elapsed().as_secs_f64() * 1e3);
        for (times, (_, ms)) in per_object_ms.iter_mut().zip(&last) {
            times.push(*ms);
        }
    }
    let plans = last
        .into_iter()
        .zip(per_object_ms)
        .enumerate()
        .map(|(object, ((outcome, _), times))| ObjectPlan {
            object,
            outcome,
            planning_ms: median(times),
        })
        .collect();
    SceneGrasps {
        robot: Some(robot),
        plans,
        planning_ms: median(totals_ms),
    }
}

/// The `--grasps` fields of `mantis perceive --json`: `robot` and `grasps`.
#[derive(Debug, Serialize)]
pub struct GraspsOutput {
    /// Where the plans place the robot; `None` without a support plane.
    pub robot: Option<RobotOutput>,
    /// One per object.
    pub grasps: Vec<ObjectPlanOutput>,
}

/// Where the plans place the robot, base frame, metres.
#[derive(Debug, Serialize)]
pub struct RobotOutput {
    /// The base origin `[x, y]`.
    pub base_xy_m: [f64; 2],
    /// The right shoulder.
    pub right_shoulder_m: [f64; 3],
    /// The left shoulder.
    pub left_shoulder_m: [f64; 3],
}

/// The plan of one object.
#[derive(Debug, Serialize)]
pub struct ObjectPlanOutput {
    /// The object's `id`.
    pub object: usize,
    /// The chosen grasp.
    pub chosen: Option<GraspOutput>,
    /// Candidates sampled.
    pub candidates: u32,
    /// Rejected candidates by reason (reason → count).
    pub rejected: BTreeMap<String, u32>,
    /// Candidates not rejected.
    pub feasible: u32,
    /// The object as the planner measured it (absent when it refused the points).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub object_properties: Option<ObjectPropertiesOutput>,
    /// With `--candidates`: every candidate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidate_grasps: Option<Vec<CandidateOutput>>,
    /// Why the planner refused the object's points.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Median planning time of this object, milliseconds.
    pub planning_ms: f64,
}

/// A grasp, base frame.
#[derive(Debug, Serialize)]
pub struct GraspOutput {
    /// `side` or `top`.
    pub kind: &'static str,
    /// `right` or `left`.
    pub arm: &'static str,
    /// Where the gripper closes.
    pub grasp_pose: PoseOutput,
    /// Where the approach starts.
    pub pregrasp_pose: PoseOutput,
    /// The opening, metres.
    pub width_m: f64,
    /// The ranking's score.
    pub score: f64,
    /// The yaw was limited to the arm's range.
    pub yaw_clamped: bool,
}

/// A candidate grasp and why it was rejected.
#[derive(Debug, Serialize)]
pub struct CandidateOutput {
    /// The grasp.
    #[serde(flatten)]
    pub grasp: GraspOutput,
    /// Its rejection reason, `None` when feasible.
    pub rejected: Option<&'static str>,
}

/// A pose: position (metres, 4 decimals), quaternion `[x, y, z, w]` (6 decimals).
#[derive(Debug, Serialize)]
pub struct PoseOutput {
    /// Metres.
    pub position: [f64; 3],
    /// Quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

/// The object as the planner measured it, base frame.
#[derive(Debug, Serialize)]
pub struct ObjectPropertiesOutput {
    /// Its centre, metres.
    pub center_m: [f64; 3],
    /// Its major and minor horizontal axes, unit vectors.
    pub axes: [[f64; 2]; 2],
    /// Its size along the axes and its height, metres.
    pub extents_m: [f64; 3],
}

fn pose_output(p: &Pose) -> PoseOutput {
    PoseOutput {
        position: round_all(p.position, 4),
        orientation: round_all(p.orientation, 6),
    }
}

fn grasp_output(g: &Grasp) -> GraspOutput {
    GraspOutput {
        kind: g.kind.as_str(),
        arm: g.arm.as_str(),
        grasp_pose: pose_output(&g.grasp_pose),
        pregrasp_pose: pose_output(&g.pregrasp_pose),
        width_m: round(g.width_m, 4),
        score: round(g.score, 4),
        yaw_clamped: g.yaw_clamped,
    }
}

fn candidate_output(c: &GraspCandidate) -> CandidateOutput {
    CandidateOutput {
        grasp: grasp_output(&c.grasp),
        rejected: c.rejected.map(|r| r.as_str()),
    }
}

/// Candidates that no filter rejected.
pub fn feasible_count(plan: &GraspPlan) -> u32 {
    let rejected: u32 = plan.rejected.values().sum();
    plan.candidate_count.saturating_sub(rejected)
}

/// One entry of the `grasps` array; `candidate_grasps` only when `with_candidates`.
fn object_output(p: &ObjectPlan, with_candidates: bool) -> ObjectPlanOutput {
    let planning_ms = round(p.planning_ms, 4);
    match &p.outcome {
        Ok(plan) => ObjectPlanOutput {
            object: p.object,
            chosen: plan.chosen.as_ref().map(grasp_output),
            candidates: plan.candidate_count,
            rejected: plan.rejected.clone(),
            feasible: feasible_count(plan),
            object_properties: Some(ObjectPropertiesOutput {
                center_m: round_all(plan.object.center_m, 4),
                axes: plan.object.axes.map(|a| round_all(a, 4)),
                extents_m: round_all(plan.object.extents_m, 4),
            }),
            candidate_grasps: with_candidates
                .then(|| plan.candidates.iter().map(candidate_output).collect()),
            error: None,
            planning_ms,
        },
        Err(e) => ObjectPlanOutput {
            object: p.object,
            chosen: None,
            candidates: 0,
            rejected: BTreeMap::new(),
            feasible: 0,
            object_properties: None,
            candidate_grasps: None,
            error: Some(e.to_string()),
            planning_ms,
        },
    }
}

/// The `robot` and `grasps` fields of [`PerceiveOutput`](super::PerceiveOutput).
pub fn output(grasps: &SceneGrasps, with_candidates: bool) -> GraspsOutput {
    GraspsOutput {
        robot: grasps.robot.as_ref().map(|r| RobotOutput {
            base_xy_m: round_all(r.base_xy_m, 4),
            right_shoulder_m: round_all(r.geometry.right.shoulder_base_m, 4),
            left_shoulder_m: round_all(r.geometry.left.shoulder_base_m, 4),
        }),
        grasps: grasps
            .plans
            .iter()
            .map(|p| object_output(p, with_candidates))
            .collect(),
    }
}

fn describe_grasp(g: &Grasp) -> String {
    let [x, y, z] = g.grasp_pose.position;
    let (_, pitch, yaw) = g.grasp_pose.rpy();
    format!(
        "{} grasp, {} arm, at [{x:.3}, {y:.3}, {z:.3}] m, yaw {:.1}°{}, pitch {:.0}° down, width {:.3} m, score {:.3}",
        g.kind,
        g.arm,
        yaw.to_degrees(),
        if g.yaw_clamped { " (clamped)" } else { "" },
        // Adding +0.0 turns a rounded −0 into 0.
        pitch.to_degrees().round() + 0.0,
        g.width_m,
        g.score
    )
}

fn describe_rejections(plan: &GraspPlan) -> String {
    if plan.rejected.is_empty() {
        return "none rejected".to_owned();
    }
    let counts: Vec<String> = plan
        .rejected
        .iter()
        .map(|(reason, n)| format!("{reason} {n}"))
        .collect();
    format!("rejected: {}", counts.join(", "))
}

/// Prints the robot placement, one line per object (the choice, then the candidate count and
/// the rejections by reason; every candidate below it when `with_candidates`) and the time.
pub fn print_text(grasps: &SceneGrasps, with_candidates: bool, repeat: u32) {
    let Some(robot) = &grasps.robot else {
        println!("grasps: none planned (no support plane)");
        return;
    };
    let (r, l) = (
        robot.geometry.right.shoulder_base_m,
        robot.geometry.left.shoulder_base_m,
    );
    println!(
        "grasps: robot base origin at [{:.3}, {:.3}] m, shoulders right [{:.3}, {:.3}, {:.3}] m, left [{:.3}, {:.3}, {:.3}] m",
        robot.base_xy_m[0], robot.base_xy_m[1], r[0], r[1], r[2], l[0], l[1], l[2]
    );
    for p in &grasps.plans {
        let plan = match &p.outcome {
            Ok(plan) => plan,
            Err(e) => {
                println!("object {}: not planned: {e}", p.object);
                continue;
            }
        };
        let choice = plan
            .chosen
            .as_ref()
            .map_or_else(|| "no feasible grasp".to_owned(), describe_grasp);
        println!(
            "object {}: {choice}; {} candidates, {} feasible, {}",
            p.object,
            plan.candidate_count,
            feasible_count(plan),
            describe_rejections(plan)
        );
        if with_candidates {
            for c in &plan.candidates {
                let outcome = c.rejected.map_or("feasible", |r| r.as_str());
                println!("  {outcome}: {}", describe_grasp(&c.grasp));
            }
        }
    }
    let n = grasps.plans.len();
    println!(
        "planning ({n} object{}, median of {repeat} runs): {:.3} ms",
        if n == 1 { "" } else { "s" },
        grasps.planning_ms
    );
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use perception::SegmentedObject;

    fn object(points_base: Vec<[f32; 3]>) -> SegmentedObject {
        SegmentedObject {
            centroid_m: [0.0; 3],
            box_center_m: [0.0; 3],
            extents_m: [0.0; 3],
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: 0.0,
            pixels: vec![0; points_base.len()],
            points_base,
            mean_rgb: None,
        }
    }

    fn scene() -> Scene {
        Scene {
            width: 4,
            height: 4,
            base: None,
            support: None,
            objects: vec![
                object(vec![[1.0, 0.0, 0.0]; 2]),
                object(vec![[2.0, 0.0, 0.0]; 3]),
                object(vec![[3.0, 0.0, 0.0]; 4]),
            ],
            other_points: vec![[9.0, 0.0, 0.0]; 5],
            dropped: Vec::new(),
            noise: perception::DepthNoise::default(),
            note: None,
            timings: Default::default(),
        }
    }

    #[test]
    fn obstacles_are_the_other_objects_and_the_other_points() {
        let s = scene();
        let mut out = vec![[7.0; 3]];
        obstacles_of(&s, 1, &mut out);
        let count = |x: f32| out.iter().filter(|p| p[0] == x).count();
        assert_eq!(
            (count(1.0), count(2.0), count(3.0), count(9.0)),
            (2, 0, 4, 5)
        );
        assert_eq!(out.len(), 11, "the buffer is cleared first");
    }

    #[test]
    fn a_scene_without_a_plane_plans_nothing_and_says_so_in_the_json() {
        let grasps = plan_scene(&scene(), &RobotPlacement::default(), false, 3);
        assert!(grasps.robot.is_none() && grasps.plans.is_empty());
        let out = serde_json::to_value(output(&grasps, false)).unwrap();
        assert_eq!(out, serde_json::json!({"grasps": [], "robot": null}));
        assert_eq!(grasps.planning_ms, 0.0);
    }

    #[test]
    fn a_refused_object_keeps_its_entry_with_the_planners_message() {
        let p = ObjectPlan {
            object: 2,
            outcome: Err(PlanError::TooFewPoints {
                field: "object",
                count: 1,
            }),
            planning_ms: 0.01,
        };
        let v = serde_json::to_value(object_output(&p, true)).unwrap();
        assert_eq!(v["object"], 2);
        assert!(v["chosen"].is_null());
        assert_eq!(v["candidates"], 0);
        assert_eq!(v["rejected"], serde_json::json!({}));
        assert!(v.get("candidate_grasps").is_none() && v.get("object_properties").is_none());
        assert!(v["error"].as_str().unwrap().contains("at least 3 points"));
    }

    /// The front face and the top of a `size_m` × `size_m` × `height_m` box standing on the
    /// plane at `floor_m` with its front face at `x_m`, centred at `y_m`.
    fn box_points(x_m: f32, y_m: f32, floor_m: f32, size_m: f32, height_m: f32) -> Vec<[f32; 3]> {
        let mut pts = Vec::new();
        for i in 0..=20 {
            for j in 0..=20 {
                let (u, v) = (i as f32 / 20.0, j as f32 / 20.0);
                let y = y_m - size_m / 2.0 + size_m * u;
                pts.push([x_m + size_m * v, y, floor_m + height_m]);
                pts.push([x_m, y, floor_m + height_m * v]);
            }
        }
        pts
    }

    fn with_box(points_base: Vec<[f32; 3]>, size_m: f32, floor_m: f32) -> SegmentedObject {
        let mut o = object(points_base);
        let [x, y, _] = o.points_base[0];
        o.box_center_m = [
            f64::from(x + size_m / 2.0),
            f64::from(y + size_m / 2.0),
            f64::from(floor_m),
        ];
        o
    }

    #[test]
    fn a_box_in_reach_gets_a_grasp_and_a_box_far_away_is_out_of_reach() {
        let floor_m = -0.62f32;
        let mut s = scene();
        let plane = perception::PlaneFit {
            normal: [0.0, 0.0, 1.0],
            offset_m: f64::from(floor_m),
            inlier_pixels: Vec::new(),
            candidates: 0,
        };
        let hull =
            perception::ConvexHull::of_points(&[[0.0, -1.0], [2.0, -1.0], [2.0, 1.0], [0.0, 1.0]]);
        s.support = Some(perception::Support { fit: plane, hull });
        s.objects = vec![
            with_box(box_points(0.42, -0.2, floor_m, 0.06, 0.12), 0.06, floor_m),
            with_box(box_points(1.5, 0.0, floor_m, 0.06, 0.12), 0.06, floor_m),
        ];
        s.other_points = Vec::new();
        let grasps = plan_scene(&s, &RobotPlacement::default(), true, 2);
        let robot = grasps.robot.unwrap();
        assert!((robot.geometry.right.shoulder_base_m[2] - f64::from(floor_m) - 0.3).abs() < 1e-6);
        let near = grasps.plans[0].outcome.as_ref().unwrap();
        let chosen = near.chosen.unwrap();
        assert_eq!(chosen.arm, interfaces::Arm::Right);
        assert!(chosen.grasp_pose.position[2] > f64::from(floor_m));
        let far = grasps.plans[1].outcome.as_ref().unwrap();
        assert!(far.chosen.is_none());
        assert!(far.rejected["reachability"] > 0);
        assert_eq!(feasible_count(far), 0);
        assert!(grasps.planning_ms > 0.0);
    }

    #[test]
    fn feasible_is_the_total_less_every_rejection() {
        let plan = GraspPlan {
            chosen: None,
            candidate_count: 36,
            rejected: [
                ("grasp_width".to_owned(), 9),
                ("reachability".to_owned(), 20),
            ]
            .into_iter()
            .collect(),
            candidates: Vec::new(),
            object: Default::default(),
            planning_ms: 0.1,
        };
        assert_eq!(feasible_count(&plan), 7);
    }
}
