//! The eight household objects of the seed paper's Table II, each in 10 orientations in front
//! of the right arm, seen by the head camera: the grasp type follows the paper's pattern and
//! every chosen grasp passes an independent check of fingers and swept volume.
//!
//! As in the paper ("10 grasps with the right arm that cover the range of feasible object
//! orientations for this arm"), the long side turns through the right arm's yaw range,
//! 0° to 90° in 10° steps; `yaw_limit_scenes.rs` covers the orientations beyond.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use fixture::check::{HandModel, check_grasp};
use fixture::{Item, RIGHT_ARM_SPOT, TABLE_II, TABLE_Z_M, block, can, scene, table_ii_object};
use std::collections::BTreeMap;

use interfaces::{Arm, Grasp, GraspKind, Pose, RobotGeometry};
use planner::{PlannerOptions, plan};

/// Other things on the table: a can to the left of the spot and a box behind it.
fn distractors() -> Vec<Item> {
    vec![
        can("can", [0.47, -0.06], 0.033, 0.12),
        block("box", [0.74, -0.24], [0.12, 0.08, 0.15], 0.3),
    ]
}

struct Outcome {
    side: usize,
    top: usize,
    problems: Vec<String>,
    rejected: BTreeMap<String, u32>,
    points: usize,
}

fn run(name: &str, object_index: u64) -> Outcome {
    let geometry = RobotGeometry::cosero();
    let opts = PlannerOptions {
        arms: vec![Arm::Right],
        ..Default::default()
    };
    let mut out = Outcome {
        side: 0,
        top: 0,
        problems: Vec::new(),
        rejected: BTreeMap::new(),
        points: 0,
    };
    for k in 0..10 {
        let yaw_deg = 10.0 * k as f64;
        let seed = 1000 * object_index + k;
        let item = table_ii_object(name, RIGHT_ARM_SPOT, yaw_deg.to_radians());
        let sc = scene(item, distractors(), seed);
        assert!(
            sc.object.len() > 100 && sc.obstacles.len() > 1000,
            "{name}: too few points"
        );
        let p = plan(&sc.object, &sc.obstacles, TABLE_Z_M, &geometry, &opts).unwrap();
        out.points += sc.object.len();
        for (reason, n) in &p.rejected {
            *out.rejected.entry(reason.clone()).or_default() += n;
        }
        let Some(g) = p.chosen else {
            out.problems
                .push(format!("{name} at {yaw_deg}°: no grasp, {:?}", p.rejected));
            continue;
        };
        match g.kind {
            GraspKind::Side => out.side += 1,
            GraspKind::Top => out.top += 1,
        }
        assert_eq!(g.arm, Arm::Right);
        let check = check_grasp(
            &g,
            &sc.object,
            &sc.obstacles,
            TABLE_Z_M,
            &geometry,
            &HandModel::default(),
        );
        if let Err(e) = check {
            out.problems.push(format!(
                "{name} at {yaw_deg}°: {} grasp fails the check: {e}",
                g.kind
            ));
        }
    }
    out
}

#[test]
fn table_ii_objects_get_the_papers_grasp_types_and_pass_the_independent_check() {
    let mut problems = Vec::new();
    let mut collisions = 0;
    println!("object        side  top  points  rejected");
    for (i, name) in TABLE_II.iter().enumerate() {
        let o = run(name, i as u64);
        println!(
            "{name:<13} {:>4} {:>4} {:>7}  {:?}",
            o.side,
            o.top,
            o.points / 10,
            o.rejected
        );
        collisions += ["forearm_collision", "gripper_collision"]
            .iter()
            .filter_map(|r| o.rejected.get(*r))
            .sum::<u32>();
        let pattern_ok = match *name {
            "filter box" | "cup" => o.side == 10,
            "banana" | "chewing gums" | "pen" | "tissues" => o.top == 10,
            // The paper: tea box 9 top / 1 side, cloth 7 top / 3 side.
            _ => o.top >= 6 && o.side + o.top == 10,
        };
        if !pattern_ok {
            problems.push(format!("{name}: {} side, {} top grasps", o.side, o.top));
        }
        problems.extend(o.problems);
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(
        collisions > 0,
        "the can and the box should block some candidates"
    );
}

/// The check is not vacuous: it fails a grasp moved onto an obstacle and a grasp whose
/// fingers close across a side longer than the opening.
#[test]
fn independent_check_rejects_colliding_and_too_wide_grasps() {
    let geometry = RobotGeometry::cosero();
    let hand = HandModel::default();
    let opts = PlannerOptions {
        arms: vec![Arm::Right],
        ..Default::default()
    };
    let sc = scene(
        table_ii_object("cup", RIGHT_ARM_SPOT, 0.0),
        distractors(),
        7,
    );
    let g = plan(&sc.object, &sc.obstacles, TABLE_Z_M, &geometry, &opts)
        .unwrap()
        .chosen
        .unwrap();
    check_grasp(&g, &sc.object, &sc.obstacles, TABLE_Z_M, &geometry, &hand).unwrap();
    // A point at the pre-grasp lies in the swept gripper, one 0.2 m behind the grasp on the forearm.
    let (_, _, yaw) = g.grasp_pose.rpy();
    let [x, y, z] = g.grasp_pose.position;
    let pre = g.pregrasp_pose.position;
    let at_pregrasp = [pre[0] as f32, pre[1] as f32, pre[2] as f32];
    let behind = [
        (x - 0.2 * yaw.cos()) as f32,
        (y - 0.2 * yaw.sin()) as f32,
        z as f32,
    ];
    for (extra, part) in [(at_pregrasp, "swept gripper"), (behind, "forearm")] {
        let mut obstacles = sc.obstacles.clone();
        obstacles.push(extra);
        let e = check_grasp(&g, &sc.object, &obstacles, TABLE_Z_M, &geometry, &hand).unwrap_err();
        assert!(e.contains(part), "{e}");
    }
    // A top grasp on the tea box closing across its 13 cm length puts a finger on the box.
    let tea = scene(table_ii_object("tea box", RIGHT_ARM_SPOT, 0.0), vec![], 8);
    let across = Grasp {
        grasp_pose: Pose::from_xyz_rpy(
            [0.45, -0.2, 0.80],
            0.0,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
        ),
        pregrasp_pose: Pose::from_xyz_rpy(
            [0.45, -0.3, 0.90],
            0.0,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
        ),
        kind: GraspKind::Top,
        ..g
    };
    let e = check_grasp(
        &across,
        &tea.object,
        &tea.obstacles,
        TABLE_Z_M,
        &geometry,
        &hand,
    )
    .unwrap_err();
    assert!(e.contains("under a finger"), "{e}");
}
