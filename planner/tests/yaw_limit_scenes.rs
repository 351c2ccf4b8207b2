//! Objects at and beyond the arms' grasp-yaw limits (right arm 0°..90°, left mirrored): yaws
//! beyond are clamped to the nearer limit, or the other arm takes the grasp.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use fixture::check::{HandModel, check_grasp};
use fixture::{RIGHT_ARM_SPOT, TABLE_Z_M, scene, table_ii_object};
use interfaces::{Arm, Grasp, GraspKind, GraspPlan, RobotGeometry};
use planner::{PlannerOptions, plan};

/// The filter box (graspable only across its 5 cm side) with its long side at `yaw_deg`.
fn plan_filter_box(yaw_deg: f64, arms: Vec<Arm>, seed: u64) -> (Grasp, GraspPlan) {
    let sc = scene(
        table_ii_object("filter box", RIGHT_ARM_SPOT, yaw_deg.to_radians()),
        vec![],
        seed,
    );
    let opts = PlannerOptions {
        arms,
        with_candidates: true,
        ..Default::default()
    };
    let geometry = RobotGeometry::cosero();
    let p = plan(&sc.object, &sc.obstacles, TABLE_Z_M, &geometry, &opts).unwrap();
    let g = p.chosen.unwrap();
    check_grasp(
        &g,
        &sc.object,
        &sc.obstacles,
        TABLE_Z_M,
        &geometry,
        &HandModel::default(),
    )
    .unwrap();
    assert_eq!(g.kind, GraspKind::Side);
    (g, p)
}

#[test]
fn long_side_along_the_limit_is_approachable_at_the_limit() {
    let (g, p) = plan_filter_box(0.0, vec![Arm::Right], 21);
    let along = p.candidates.iter().find(|c| {
        c.grasp.kind == GraspKind::Side
            && c.rejected.is_none()
            && c.grasp.grasp_pose.rpy().2.to_degrees().abs() < 3.0
    });
    // Measurement noise puts the long side a little either side of 0°: clamped or not, the
    // approach along it is feasible.
    assert!(along.is_some(), "{:?}", p.rejected);
    let yaw = g.grasp_pose.rpy().2.to_degrees();
    assert!((0.0..=90.0).contains(&yaw), "yaw {yaw}°");
}

#[test]
fn yaw_beyond_the_right_limit_is_clamped_to_it() {
    // The long side at −12°: approaching along it needs yaw −12°, beyond the right arm's 0°;
    // clamped to 0° the jaws close 12° off the faces, within the 14° contact-angle limit.
    let (g, _) = plan_filter_box(-12.0, vec![Arm::Right], 22);
    assert_eq!(g.arm, Arm::Right);
    assert!(g.yaw_clamped);
    assert!(g.grasp_pose.rpy().2.abs() < 1e-9, "clamped to 0°");
}

#[test]
fn every_candidate_stays_within_its_arms_limits() {
    let sc = scene(table_ii_object("tea box", RIGHT_ARM_SPOT, 2.2), vec![], 23);
    let opts = PlannerOptions {
        with_candidates: true,
        ..Default::default()
    };
    let geometry = RobotGeometry::cosero();
    let p = plan(&sc.object, &sc.obstacles, TABLE_Z_M, &geometry, &opts).unwrap();
    assert!(p.candidates.iter().any(|c| c.grasp.arm == Arm::Left));
    for c in &p.candidates {
        let a = geometry.arm(c.grasp.arm);
        let yaw = c.grasp.grasp_pose.rpy().2;
        assert!(
            yaw >= a.yaw_min_rad - 1e-9 && yaw <= a.yaw_max_rad + 1e-9,
            "{c:?}"
        );
    }
}

#[test]
fn yaw_beyond_the_right_arms_range_goes_to_the_left_arm() {
    // The long side at −60°: the right arm reaches it only at its 90° limit, closing 30° off
    // the box's faces, beyond the 14° contact-angle limit (the jaws would slip off the
    // corners); the left arm approaches along the long side unclamped.
    let sc = scene(
        table_ii_object("filter box", RIGHT_ARM_SPOT, (-60.0f64).to_radians()),
        vec![],
        24,
    );
    let opts = PlannerOptions {
        arms: vec![Arm::Right],
        ..Default::default()
    };
    let p = plan(
        &sc.object,
        &sc.obstacles,
        TABLE_Z_M,
        &RobotGeometry::cosero(),
        &opts,
    )
    .unwrap();
    assert!(
        p.chosen.as_ref().is_none_or(|g| g.kind != GraspKind::Side),
        "{:?}",
        p.chosen
    );
    assert!(
        p.rejected.get("contact_angle").is_some_and(|n| *n > 0),
        "{:?}",
        p.rejected
    );
    let (both, _) = plan_filter_box(-60.0, vec![], 24);
    assert_eq!(both.arm, Arm::Left);
    assert!(!both.yaw_clamped);
    let yaw = both.grasp_pose.rpy().2.to_degrees();
    assert!(
        (-80.0..=-40.0).contains(&yaw),
        "left arm yaw {yaw}° (long side at −60°)"
    );
}
