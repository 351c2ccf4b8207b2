//! `mantis perceive FILE --grasps`: a grasp plan for every perceived object (seed paper,
//! Sec. V, with [`planner::plan`]), as text or as the JSON `grasps` array (its keys are
//! listed in planner/README.md).
//!
//! Each object is planned against every other point above the support plane: the other
//! objects' points and the scene's other points (clusters too small or too large to be
//! objects). The support height is the plane's height under the object's box centre; the
//! robot stands as [`RobotPlacement`] places it.

use std::time::Instant;

use interfaces::{Grasp, GraspCandidate, GraspPlan, Pose};
use perception::Scene;
use planner::{PlanError, PlannerOptions};
use serde_json::{Map, Value, json};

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

fn round(v: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (v * s).round() / s
}

fn pose_json(p: &Pose) -> Value {
    json!({
        "position": p.position.map(|v| round(v, 4)),
        "orientation": p.orientation.map(|v| round(v, 6)),
    })
}

fn grasp_json(g: &Grasp) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("kind".into(), json!(g.kind.as_str()));
    m.insert("arm".into(), json!(g.arm.as_str()));
    m.insert("grasp_pose".into(), pose_json(&g.grasp_pose));
    m.insert("pregrasp_pose".into(), pose_json(&g.pregrasp_pose));
    m.insert("width_m".into(), json!(round(g.width_m, 4)));
    m.insert("score".into(), json!(round(g.score, 4)));
    m.insert("yaw_clamped".into(), json!(g.yaw_clamped));
    m
}

fn candidate_json(c: &GraspCandidate) -> Value {
    let mut m = grasp_json(&c.grasp);
    m.insert(
        "rejected".into(),
        c.rejected.map_or(Value::Null, |r| json!(r.as_str())),
    );
    Value::Object(m)
}

/// Candidates that no filter rejected.
pub fn feasible_count(plan: &GraspPlan) -> u32 {
    let rejected: u32 = plan.rejected.values().sum();
    plan.candidate_count.saturating_sub(rejected)
}

/// One entry of the `grasps` array: `object`, `chosen` (or null), `candidates` (the count),
/// `rejected` (count by reason), plus `feasible`, `planning_ms`, `object_properties` (as the
/// planner measured the object), `candidate_grasps` (every candidate with its `rejected`
/// reason or null, when `with_candidates`) and `error` (when the planner refused the points).
fn object_json(p: &ObjectPlan, with_candidates: bool) -> Value {
    let mut m = Map::new();
    m.insert("object".into(), json!(p.object));
    match &p.outcome {
        Ok(plan) => {
            let chosen = plan.chosen.as_ref().map(grasp_json);
            m.insert("chosen".into(), chosen.map_or(Value::Null, Value::Object));
            m.insert("candidates".into(), json!(plan.candidate_count));
            m.insert("rejected".into(), json!(plan.rejected));
            m.insert("feasible".into(), json!(feasible_count(plan)));
            let o = &plan.object;
            m.insert(
                "object_properties".into(),
                json!({
                    "center_m": o.center_m.map(|v| round(v, 4)),
                    "axes": o.axes.map(|a| a.map(|v| round(v, 4))),
                    "extents_m": o.extents_m.map(|v| round(v, 4)),
                }),
            );
            if with_candidates {
                let all = plan.candidates.iter().map(candidate_json).collect();
                m.insert("candidate_grasps".into(), Value::Array(all));
            }
        }
        Err(e) => {
            m.insert("chosen".into(), Value::Null);
            m.insert("candidates".into(), json!(0));
            m.insert("rejected".into(), json!({}));
            m.insert("feasible".into(), json!(0));
            m.insert("error".into(), json!(e.to_string()));
        }
    }
    m.insert("planning_ms".into(), json!(round(p.planning_ms, 4)));
    Value::Object(m)
}

/// Adds `grasps`, `robot` (where the plans put the shoulders and the base origin) and
/// `timings_ms.planning` to the JSON object of [`scene_json`](super::scene_json).
pub fn add_to_json(out: &mut Map<String, Value>, grasps: &SceneGrasps, with_candidates: bool) {
    let entries = grasps
        .plans
        .iter()
        .map(|p| object_json(p, with_candidates))
        .collect();
    out.insert("grasps".into(), Value::Array(entries));
    let robot = grasps.robot.as_ref().map_or(Value::Null, |r| {
        json!({
            "base_xy_m": r.base_xy_m.map(|v| round(v, 4)),
            "right_shoulder_m": r.geometry.right.shoulder_base_m.map(|v| round(v, 4)),
            "left_shoulder_m": r.geometry.left.shoulder_base_m.map(|v| round(v, 4)),
        })
    });
    out.insert("robot".into(), robot);
    if let Some(Value::Object(timings)) = out.get_mut("timings_ms") {
        timings.insert("planning".into(), json!(round(grasps.planning_ms, 4)));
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
        let mut out = Map::new();
        out.insert("timings_ms".into(), json!({"total": 1.0}));
        add_to_json(&mut out, &grasps, false);
        assert_eq!(out["grasps"], json!([]));
        assert_eq!(out["robot"], Value::Null);
        assert_eq!(out["timings_ms"]["planning"], json!(0.0));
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
        let v = object_json(&p, true);
        assert_eq!(v["object"], 2);
        assert!(v["chosen"].is_null());
        assert_eq!(v["candidates"], 0);
        assert_eq!(v["rejected"], json!({}));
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
