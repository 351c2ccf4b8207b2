//! One minimal scene per rule of the grasp physics: friction must carry the weight, contacts on
//! an edge or a sliver of the pad do not hold, a finger closing into a neighbour is a
//! collision, a slipped object leaves the fingers clear, wrist turns are swept, and a pushed
//! body pushes or stops at the next one, each push a penalty.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use interfaces::{Arm, ArmCommand, CommandOutcome, OrientationChange};
use sim::BodyState;

/// An `[[object]]` on the table; `extra` adds fields (`friction = 0.8`, `deformable = true`).
fn object(name: &str, shape: &str, mass: f64, xy: [f64; 2], yaw: f64, extra: &str) -> String {
    format!(
        "[[object]]\nname = \"{name}\"\nshape = {shape}\nmass_kg = {mass}\ncolour = [200, 100, 0]\non = \"table\"\nplacement = {{ fixed = {{ x_m = {}, y_m = {}, yaw_deg = {yaw} }} }}\n{extra}\n",
        xy[0], xy[1]
    )
}

fn cup(mass: f64, extra: &str) -> String {
    object(
        "cup",
        "{ cylinder = { radius_m = 0.035, height_m = 0.10 } }",
        mass,
        [0.6, -0.2],
        0.0,
        extra,
    )
}

fn pose_of(sim: &sim::Simulation, name: &str) -> parry3d::math::Vector {
    sim.world.bodies[sim.world.body_id(name).unwrap()]
        .pose
        .translation
}

fn lift(sim: &mut sim::Simulation, z: f64) -> interfaces::CommandResult {
    common::arm_to(sim, Arm::Right, common::level(0.6, -0.2, z, 0.0), vec![])
}

#[test]
fn a_cup_heavier_than_the_grips_friction_slips_when_lifted() {
    // 2·μ·F = 2 × 0.5 × 10 N = 10 N < 1.3 kg × 9.81 = 12.8 N.
    let mut sim = common::with_table(&cup(1.3, ""));
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(
        closed.state.right.holding,
        "held while it rests on the table"
    );
    let up = lift(&mut sim, 0.95);
    assert!(up.outcome.is_reached(), "{}", up.outcome);
    assert!(!up.state.right.holding);
    let dropped = common::events(&sim, "dropped");
    assert!(
        dropped.len() == 1 && dropped[0].contains("exceeds the grip's friction"),
        "{dropped:?}"
    );
    // The same cup with grippier surface (2 × 0.8 × 10 N = 16 N) and a lighter one stay held.
    for (mass, extra) in [(1.3, "friction = 0.8"), (0.9, "")] {
        let mut sim = common::with_table(&cup(mass, extra));
        common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
        assert!(
            lift(&mut sim, 0.95).state.right.holding,
            "{mass} kg, {extra}"
        );
    }
}

#[test]
fn a_heavy_deformable_slips_too() {
    // A cloth conforms to the fingers (no cone), but 1.2 kg × 9.81 = 11.8 N > 10 N.
    let towel = |mass: f64| {
        object(
            "towel",
            "{ box = { size_m = [0.06, 0.08, 0.06] } }",
            mass,
            [0.6, -0.2],
            0.0,
            "deformable = true",
        )
    };
    let mut sim = common::with_table(&towel(1.2));
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(closed.state.right.holding);
    assert!(!lift(&mut sim, 0.95).state.right.holding);
    let mut light = common::with_table(&towel(0.2));
    common::side_grasp(&mut light, Arm::Right, 0.6, -0.2, 0.75);
    assert!(lift(&mut light, 0.95).state.right.holding);
}

/// A standing 4 × 4 × 30 cm rod at the given yaw.
fn rod(yaw_deg: f64) -> String {
    object(
        "rod",
        "{ box = { size_m = [0.04, 0.04, 0.30] } }",
        0.2,
        [0.6, -0.2],
        yaw_deg,
        "",
    )
}

#[test]
fn a_rod_gripped_on_its_edges_is_not_held() {
    // At 45° the fingers meet the rod's edges 0.0566 m apart; the faces under them are 45° off
    // the closing direction, outside the cone of atan(0.5) = 26.6°.
    let mut sim = common::with_table(&rod(45.0));
    let (approach, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(approach.outcome.is_reached(), "{}", approach.outcome);
    assert!(!closed.state.right.holding, "edge on edge does not hold");
    assert!(
        closed.state.right.gripper_width_m > 0.05,
        "the fingers stop at the edges, not inside the rod: {}",
        closed.state.right.gripper_width_m
    );
    // Face on, the same rod is held.
    let mut face_on = common::with_table(&rod(0.0));
    let (_, closed) = common::side_grasp(&mut face_on, Arm::Right, 0.6, -0.2, 0.75);
    assert!(closed.state.right.holding);
}

#[test]
fn a_sliver_of_finger_contact_does_not_hold() {
    // A 5 cm box whose near face is 3 mm short of the finger tips: the pads touch a 3 mm strip.
    let scene = object(
        "box",
        "{ box = { size_m = [0.05, 0.06, 0.08] } }",
        0.1,
        [0.6, -0.2],
        0.0,
        "",
    );
    let near_face = 0.6 - 0.025;
    let reach = |overlap: f64| near_face + overlap - 0.04;
    for (overlap, holds) in [(0.003, false), (0.02, true)] {
        let mut sim = common::with_table(&scene);
        let (approach, closed) =
            common::side_grasp(&mut sim, Arm::Right, reach(overlap), -0.2, 0.75);
        assert!(approach.outcome.is_reached(), "{}", approach.outcome);
        assert_eq!(
            closed.state.right.holding, holds,
            "overlap {overlap} m: {:?}",
            sim.world.events
        );
    }
}

#[test]
fn a_finger_closing_into_a_neighbour_is_a_collision_and_no_grasp() {
    // A marker stands 5 mm beside the box, inside the right finger's closing path.
    let scene = format!(
        "{}{}",
        object(
            "box",
            "{ box = { size_m = [0.05, 0.05, 0.08] } }",
            0.1,
            [0.6, -0.2],
            0.0,
            ""
        ),
        object(
            "marker",
            "{ box = { size_m = [0.02, 0.02, 0.08] } }",
            0.05,
            [0.63, -0.24],
            0.0,
            ""
        )
    );
    let mut sim = common::with_table(&scene);
    let (approach, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(approach.outcome.is_reached(), "{}", approach.outcome);
    assert!(!closed.state.right.holding, "the grasp is refused");
    let collisions = common::events(&sim, "collision");
    assert!(
        collisions.len() == 1 && collisions[0].starts_with("marker right gripper's right finger"),
        "{collisions:?}"
    );
    let sheet = sim.score();
    let c = sheet
        .penalties
        .iter()
        .find(|p| p.kind == "collision")
        .unwrap();
    assert_eq!(c.count, 1);
    // Without the marker the box is held.
    let mut alone = common::with_table(&object(
        "box",
        "{ box = { size_m = [0.05, 0.05, 0.08] } }",
        0.1,
        [0.6, -0.2],
        0.0,
        "",
    ));
    let (_, closed) = common::side_grasp(&mut alone, Arm::Right, 0.6, -0.2, 0.75);
    assert!(closed.state.right.holding);
}

#[test]
fn after_a_slip_the_next_lifts_touch_nothing() {
    // Regression: the fingers were set to width 0 after a slip, inside the object lying below
    // them, and the next lift reported a collision with it.
    let mut sim = common::with_table(&cup(1.3, ""));
    common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    let first = lift(&mut sim, 0.85);
    assert!(!first.state.right.holding);
    assert!(first.outcome.is_reached(), "{}", first.outcome);
    let second = lift(&mut sim, 0.95);
    assert!(second.outcome.is_reached(), "{}", second.outcome);
    assert!(
        common::events(&sim, "collision").is_empty(),
        "{:?}",
        sim.world.events
    );
    assert!(first.state.right.gripper_width_m > 0.06);
}

/// Turns the right wrist in place by `yaw_rad` at `(0.58, -0.2, 0.805)`.
fn turn_wrist(sim: &mut sim::Simulation, yaw_rad: f64) -> interfaces::CommandResult {
    sim.arm(&ArmCommand {
        arm: Arm::Right,
        target: common::level(0.58, -0.2, 0.805, yaw_rad),
        speed_mps: 0.2,
        yaw: OrientationChange::AtStart,
        pitch: OrientationChange::AtStart,
        guards: vec![],
    })
}

/// The open right hand level at `(0.58, -0.2, 0.805)`, a 3 cm box 5 mm outside its left
/// finger.
fn wrist_scene(mass: f64) -> sim::Simulation {
    let mut sim = common::with_table(&object(
        "box",
        "{ box = { size_m = [0.03, 0.03, 0.08] } }",
        mass,
        [0.58, -0.11],
        0.0,
        "",
    ));
    common::open(&mut sim, Arm::Right, 0.11);
    for x in [0.25, 0.58] {
        let r = common::arm_to(
            &mut sim,
            Arm::Right,
            common::level(x, -0.2, 0.805, 0.0),
            vec![],
        );
        assert!(r.outcome.is_reached(), "{}", r.outcome);
    }
    sim
}

#[test]
fn a_wrist_turning_in_place_sweeps_its_fingers() {
    // Turning 60° swings the left finger's outer corner (0.081 m from the wrist axis) through
    // the box, whose near face is 0.075 m from it.
    let mut heavy = wrist_scene(6.0);
    let r = turn_wrist(&mut heavy, 1.0);
    assert!(
        matches!(r.outcome, CommandOutcome::Collided { ref with } if with.contains("box")),
        "{}",
        r.outcome
    );
    let mut light = wrist_scene(0.1);
    let y0 = pose_of(&light, "box");
    let r = turn_wrist(&mut light, 1.0);
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    // The finger meets the box high (μ·h > b): it tips it over, on the table.
    assert_eq!(
        common::events(&light, "knocked_over"),
        vec!["box by the right left finger".to_owned()],
        "{:?}",
        light.world.events
    );
    assert!(common::events(&light, "dropped").is_empty());
    assert!((pose_of(&light, "box") - y0).length() > 0.005);
    // Turned 0.15 rad, the outer face swings within 2 mm of the box and clears it.
    let mut clear = wrist_scene(6.0);
    let r = turn_wrist(&mut clear, 0.15);
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    assert!(common::events(&clear, "collision").is_empty());
}

/// A tall box pushed low from behind into a second body 1 cm in front of it.
fn push_scene(front_mass: f64) -> (sim::Simulation, interfaces::CommandResult) {
    let scene = format!(
        "{}{}",
        object(
            "cereal",
            "{ box = { size_m = [0.05, 0.14, 0.3] } }",
            0.4,
            [0.6, -0.2],
            0.0,
            ""
        ),
        object(
            "front",
            "{ box = { size_m = [0.05, 0.1, 0.1] } }",
            front_mass,
            [0.66, -0.2],
            0.0,
            ""
        )
    );
    let mut sim = common::with_table(&scene);
    let r = common::push_low(&mut sim);
    (sim, r)
}

#[test]
fn a_pushed_body_pushes_the_next_one_and_each_push_costs() {
    let (sim, r) = push_scene(0.2);
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    let front = pose_of(&sim, "front").x;
    assert!(
        front - 0.66 > 0.02,
        "the front box moved {:.3} m",
        front - 0.66
    );
    let gap = front - pose_of(&sim, "cereal").x;
    assert!(gap >= 0.0499, "they do not overlap: {gap}");
    let pushed = common::events(&sim, "pushed");
    assert_eq!(pushed.len(), 2, "{pushed:?}");
    let sheet = sim.score();
    let p = sheet.penalties.iter().find(|p| p.kind == "pushed").unwrap();
    assert_eq!((p.count, p.points), (2, 4), "2 points per push by default");
    assert_eq!(
        sim.world.bodies[sim.world.body_id("front").unwrap()].state,
        BodyState::Upright
    );
}

#[test]
fn a_pushed_body_stops_at_one_too_heavy_to_push_and_so_does_the_arm() {
    let (sim, r) = push_scene(6.0);
    assert!(
        matches!(r.outcome, CommandOutcome::Collided { ref with } if with.contains("front")),
        "{}",
        r.outcome
    );
    assert!(
        (pose_of(&sim, "front").x - 0.66).abs() < 1e-6,
        "the heavy box stayed"
    );
    let gap = pose_of(&sim, "front").x - pose_of(&sim, "cereal").x;
    assert!(
        (0.0499..0.052).contains(&gap),
        "the cereal stopped at it: {gap}"
    );
    assert_eq!(common::events(&sim, "collision").len(), 1);
}
