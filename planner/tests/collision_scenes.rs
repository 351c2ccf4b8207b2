//! Scenes whose answer the collision and reach filters decide: an object behind another,
//! an object hemmed in by clutter (closed, and with a gap), an object beyond reach.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use fixture::check::{HandModel, check_grasp};
use fixture::{Item, Scene, TABLE_Z_M, block, can, scene, table_ii_object};
use interfaces::{GraspKind, GraspPlan, RejectReason, RobotGeometry};
use planner::{PlannerOptions, plan};

fn plan_scene(sc: &Scene) -> GraspPlan {
    let opts = PlannerOptions {
        with_candidates: true,
        ..Default::default()
    };
    plan(
        &sc.object,
        &sc.obstacles,
        TABLE_Z_M,
        &RobotGeometry::cosero(),
        &opts,
    )
    .unwrap()
}

fn assert_checked(p: &GraspPlan, sc: &Scene) {
    if let Some(g) = &p.chosen {
        let geometry = RobotGeometry::cosero();
        check_grasp(
            g,
            &sc.object,
            &sc.obstacles,
            TABLE_Z_M,
            &geometry,
            &HandModel::default(),
        )
        .unwrap();
    }
}

/// Cans of radius 3 cm and 12 cm height on a circle around `center`, at the given bearings.
fn ring(center: [f64; 2], radius_m: f64, bearings_deg: &[f64]) -> Vec<Item> {
    bearings_deg
        .iter()
        .map(|b| {
            let (s, c) = b.to_radians().sin_cos();
            can(
                "can",
                [center[0] + radius_m * c, center[1] + radius_m * s],
                0.03,
                0.12,
            )
        })
        .collect()
}

#[test]
fn object_behind_another_is_not_approached_through_it() {
    let cup = [0.58, -0.2];
    let front = block("box", [0.42, -0.2], [0.10, 0.06, 0.15], 0.0);
    let blocked = scene(table_ii_object("cup", cup, 0.0), vec![front], 11);
    let free = scene(table_ii_object("cup", cup, 0.0), vec![], 11);
    let p_blocked = plan_scene(&blocked);
    let p_free = plan_scene(&free);
    // The straight-ahead side grasp: feasible without the box, through the forearm cone with it.
    let ahead = |p: &GraspPlan| {
        p.candidates
            .iter()
            .filter(|c| c.grasp.kind == GraspKind::Side)
            .min_by(|a, b| {
                let ya = a.grasp.grasp_pose.rpy().2.abs();
                let yb = b.grasp.grasp_pose.rpy().2.abs();
                ya.total_cmp(&yb)
            })
            .copied()
            .unwrap()
    };
    assert_eq!(ahead(&p_free).rejected, None);
    assert_eq!(p_free.chosen.unwrap().kind, GraspKind::Side);
    assert_eq!(
        ahead(&p_blocked).rejected,
        Some(RejectReason::ForearmCollision)
    );
    assert!(
        p_blocked.rejected["forearm_collision"] >= 10,
        "{:?}",
        p_blocked.rejected
    );
    assert_checked(&p_blocked, &blocked);
}

#[test]
fn object_hemmed_in_by_clutter_has_no_feasible_grasp() {
    let cup = [0.52, -0.2];
    let bearings: Vec<f64> = (0..8).map(|k| 45.0 * k as f64).collect();
    let sc = scene(
        table_ii_object("cup", cup, 0.0),
        ring(cup, 0.13, &bearings),
        12,
    );
    let p = plan_scene(&sc);
    assert!(p.chosen.is_none(), "{:?}", p.chosen);
    let total: u32 = p.rejected.values().sum();
    assert_eq!(total, p.candidate_count);
    let collisions: u32 = ["forearm_collision", "gripper_collision"]
        .iter()
        .filter_map(|r| p.rejected.get(*r))
        .sum();
    assert!(collisions > p.candidate_count / 2, "{:?}", p.rejected);
}

#[test]
fn object_hemmed_in_with_a_gap_is_grasped_through_the_gap() {
    let cup = [0.52, -0.2];
    // Clutter behind (bearing 0°, +x) and to the left (90°); the front and the right are open.
    let sc = scene(
        table_ii_object("cup", cup, 0.0),
        ring(cup, 0.2, &[-20.0, 15.0, 50.0, 85.0, 120.0]),
        13,
    );
    let p = plan_scene(&sc);
    let g = p.chosen.unwrap();
    let yaw_deg = g.grasp_pose.rpy().2.to_degrees();
    assert!((-10.0..=100.0).contains(&yaw_deg), "yaw {yaw_deg}°");
    assert!(p.rejected.values().sum::<u32>() > 0);
    assert_checked(&p, &sc);
}

#[test]
fn object_beyond_reach_has_no_feasible_grasp() {
    let sc = scene(table_ii_object("cup", [1.0, -0.2], 0.0), vec![], 14);
    let p = plan_scene(&sc);
    assert!(p.chosen.is_none());
    assert_eq!(p.rejected.len(), 1, "{:?}", p.rejected);
    assert_eq!(p.rejected["reachability"], p.candidate_count);
}

#[test]
fn object_beyond_the_right_arms_reach_goes_to_the_left_arm() {
    // In front of the left shoulder (y = +0.2), 0.78 m from the right one.
    let sc = scene(table_ii_object("cup", [0.45, 0.32], 0.0), vec![], 15);
    let p = plan_scene(&sc);
    let g = p.chosen.unwrap();
    assert_eq!(g.arm, interfaces::Arm::Left);
    assert_checked(&p, &sc);
    let right_only = PlannerOptions {
        arms: vec![interfaces::Arm::Right],
        ..Default::default()
    };
    let p = plan(
        &sc.object,
        &sc.obstacles,
        TABLE_Z_M,
        &RobotGeometry::cosero(),
        &right_only,
    )
    .unwrap();
    assert!(p.chosen.is_none());
    assert_eq!(p.rejected["reachability"], p.candidate_count);
}
