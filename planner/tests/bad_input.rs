//! Bad input gets a clear answer, never a panic: a validation error naming the field, or a
//! plan without a chosen grasp and with the rejection counts.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use interfaces::RobotGeometry;
use planner::{PlanError, PlannerOptions, plan};
use proptest::prelude::*;

/// Top and front of a 6 × 6 × 12 cm box in front of the right arm on a 0.75 m table.
fn small_box(x: f32) -> Vec<[f32; 3]> {
    let mut pts = Vec::new();
    for i in 0..=12 {
        for j in 0..=12 {
            let (u, v) = (i as f32 / 12.0, j as f32 / 12.0);
            pts.push([x + 0.06 * u, -0.23 + 0.06 * v, 0.87]);
            pts.push([x, -0.23 + 0.06 * u, 0.75 + 0.12 * v]);
        }
    }
    pts
}

fn plan_default(
    object: &[[f32; 3]],
    obstacles: &[[f32; 3]],
) -> Result<interfaces::GraspPlan, PlanError> {
    plan(
        object,
        obstacles,
        0.75,
        &RobotGeometry::cosero(),
        &PlannerOptions::default(),
    )
}

#[test]
fn fewer_than_three_points_name_the_object() {
    let e = plan_default(&[[0.4, -0.2, 0.8], [0.41, -0.2, 0.8]], &[]).unwrap_err();
    assert_eq!(
        e,
        PlanError::TooFewPoints {
            field: "object",
            count: 2
        }
    );
    assert!(e.to_string().contains("at least 3"), "{e}");
}

#[test]
fn collinear_and_coincident_points_are_named() {
    let line: Vec<[f32; 3]> = (0..50)
        .map(|i| [0.4 + 0.002 * i as f32, -0.2, 0.8])
        .collect();
    let e = plan_default(&line, &[]).unwrap_err().to_string();
    assert!(e.contains("`object`") && e.contains("collinear"), "{e}");
    let vertical: Vec<[f32; 3]> = (0..50)
        .map(|i| [0.4, -0.2, 0.76 + 0.002 * i as f32])
        .collect();
    let e = plan_default(&vertical, &[]).unwrap_err().to_string();
    assert!(e.contains("coincident"), "{e}");
}

#[test]
fn non_finite_values_are_named_with_their_index() {
    let mut object = small_box(0.42);
    object[2][1] = f32::NAN;
    let e = plan_default(&object, &[]).unwrap_err().to_string();
    assert!(e.contains("`object[2]`") && e.contains("finite"), "{e}");
    let obstacles = vec![[0.6, 0.0, 0.8], [f32::INFINITY, 0.0, 0.8]];
    let e = plan_default(&small_box(0.42), &obstacles)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`obstacles[1]`"), "{e}");
    let e = plan(
        &small_box(0.42),
        &[],
        f64::NAN,
        &RobotGeometry::cosero(),
        &PlannerOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("support_height_m"), "{e}");
}

#[test]
fn object_below_the_support_is_named() {
    let e = plan(
        &small_box(0.42),
        &[],
        1.0,
        &RobotGeometry::cosero(),
        &PlannerOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("support_height_m"), "{e}");
}

#[test]
fn no_obstacles_is_a_normal_plan() {
    let p = plan_default(&small_box(0.42), &[]).unwrap();
    let g = p.chosen.unwrap();
    // Across the 6 cm box, straight or diagonal (up to 6·√2 = 8.5 cm).
    assert!(
        g.score > 0.0 && g.width_m > 0.055 && g.width_m < 0.09,
        "{g:?}"
    );
    assert!(p.planning_ms >= 0.0);
}

#[test]
fn out_of_reach_is_no_feasible_grasp_with_counts() {
    let p = plan_default(&small_box(1.3), &[]).unwrap();
    assert!(p.chosen.is_none());
    assert_eq!(p.rejected.get("reachability"), Some(&p.candidate_count));
}

#[test]
fn negative_geometry_and_bad_options_are_named() {
    let mut g = RobotGeometry::cosero();
    g.right.upper_arm_m = -0.3;
    let e = plan(&small_box(0.42), &[], 0.75, &g, &PlannerOptions::default()).unwrap_err();
    assert!(e.to_string().contains("right.upper_arm_m"), "{e}");
    let mut g = RobotGeometry::cosero();
    g.gripper.finger_thickness_m = -0.01;
    let e = plan(&small_box(0.42), &[], 0.75, &g, &PlannerOptions::default()).unwrap_err();
    assert!(e.to_string().contains("gripper.finger_thickness_m"), "{e}");
    let opts = PlannerOptions {
        top_candidates_per_axis: 0,
        ..Default::default()
    };
    let e = plan(&small_box(0.42), &[], 0.75, &RobotGeometry::cosero(), &opts).unwrap_err();
    assert!(e.to_string().contains("top_candidates_per_axis"), "{e}");
}

fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -2.0f32..2.0,
        1 => Just(f32::NAN),
        1 => prop::num::f32::ANY,
        1 => Just(0.75f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Whatever the points, the planner answers without panicking, and a plan's counts add up.
    #[test]
    fn arbitrary_points_never_panic(
        object in prop::collection::vec([coordinate(), coordinate(), coordinate()], 0..40),
        obstacles in prop::collection::vec([coordinate(), coordinate(), coordinate()], 0..40),
        support in prop_oneof![4 => 0.0f64..1.0, 1 => prop::num::f64::ANY],
    ) {
        let opts = PlannerOptions { with_candidates: true, ..Default::default() };
        if let Ok(p) = plan(&object, &obstacles, support, &RobotGeometry::cosero(), &opts) {
            let rejected: u32 = p.rejected.values().sum();
            let feasible = p.candidates.iter().filter(|c| c.rejected.is_none()).count() as u32;
            prop_assert_eq!(rejected + feasible, p.candidate_count);
            prop_assert_eq!(p.chosen.is_some(), feasible > 0);
        }
    }
}
