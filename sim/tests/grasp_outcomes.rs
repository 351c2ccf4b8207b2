//! Grasps judged from geometry: held when straddled and antipodal, missed when not, an object
//! knocked over by a bad approach, a long object slipping, pouring and handover.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use interfaces::{Arm, CommandOutcome, PourCommand};
use sim::BodyState;

fn object(name: &str, shape: &str, mass: f64, x: f64, y: f64, yaw: f64) -> String {
    format!(
        "[[object]]\nname = \"{name}\"\nshape = {shape}\nmass_kg = {mass}\ncolour = [200, 100, 0]\non = \"table\"\nplacement = {{ fixed = {{ x_m = {x}, y_m = {y}, yaw_deg = {yaw} }} }}\n"
    )
}

fn state_of(sim: &sim::Simulation, name: &str) -> BodyState {
    sim.world.bodies[sim.world.body_id(name).unwrap()].state
}

fn z_of(sim: &sim::Simulation, name: &str) -> f32 {
    sim.world.bodies[sim.world.body_id(name).unwrap()]
        .pose
        .translation
        .z
}

#[test]
fn straddled_cup_is_held_and_lifted() {
    let mut sim = common::with_table(&object(
        "cup",
        "{ cylinder = { radius_m = 0.035, height_m = 0.10 } }",
        0.2,
        0.6,
        -0.2,
        0.0,
    ));
    let z0 = z_of(&sim, "cup");
    let (approach, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(approach.outcome.is_reached());
    assert!(closed.state.right.holding);
    assert!(
        (closed.state.right.gripper_width_m - 0.07).abs() < 0.002,
        "{}",
        closed.state.right.gripper_width_m
    );
    let lift = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.6, -0.2, 0.9, 0.0),
        vec![],
    );
    assert!(lift.outcome.is_reached() && lift.state.right.holding);
    assert!(
        (z_of(&sim, "cup") - z0 - 0.097).abs() < 0.005,
        "the cup rose with the hand"
    );
    assert_eq!(common::events(&sim, "grasped").len(), 1);
}

#[test]
fn object_outside_the_fingers_is_not_held() {
    let mut sim = common::with_table(&object(
        "cup",
        "{ cylinder = { radius_m = 0.035, height_m = 0.10 } }",
        0.2,
        0.6,
        0.0,
        0.0,
    ));
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(!closed.state.right.holding);
    assert!(
        closed.state.right.gripper_width_m < 1e-6,
        "closed fully on nothing"
    );
}

/// A standing wedge (triangular prism along x) whose sides lean `lean` m in over its height.
fn wedge(base_half_y: f64, top_half_y: f64) -> String {
    let pts: Vec<String> = [-0.03f64, 0.03]
        .iter()
        .flat_map(|x| {
            [
                format!("[{x}, {base_half_y}, -0.03]"),
                format!("[{x}, -{base_half_y}, -0.03]"),
                format!("[{x}, {top_half_y}, 0.03]"),
                format!("[{x}, -{top_half_y}, 0.03]"),
            ]
        })
        .collect();
    object(
        "wedge",
        &format!("{{ convex_hull = {{ points_m = [{}] }} }}", pts.join(", ")),
        0.1,
        0.6,
        -0.2,
        0.0,
    )
}

#[test]
fn contacts_outside_the_friction_cone_miss() {
    // Sides leaning 0.045 m over 0.06 m: the finger contacts' normals are 36.9° off the
    // closing direction, outside the cone of atan(0.5) = 26.6°.
    let mut sim = common::with_table(&wedge(0.05, 0.005));
    let (approach, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(approach.outcome.is_reached(), "{}", approach.outcome);
    assert!(!closed.state.right.holding, "the wedge squeezes out");
    // Sides leaning 0.01 m over 0.06 m (9.5°) are inside the cone.
    let mut steep = common::with_table(&wedge(0.035, 0.025));
    let (_, closed) = common::side_grasp(&mut steep, Arm::Right, 0.6, -0.2, 0.75);
    assert!(
        closed.state.right.holding,
        "a nearly vertical wedge is held"
    );
}

#[test]
fn high_approach_into_a_tall_box_knocks_it_over() {
    // The box is wider than the opening, so the fingers hit its face; at 0.2 m above the table
    // friction at its base holds (μ·h = 0.1 > b = 0.025) and it tips past its tipping point.
    let mut sim = common::with_table(&object(
        "cereal",
        "{ box = { size_m = [0.05, 0.14, 0.3] } }",
        0.4,
        0.6,
        -0.2,
        0.0,
    ));
    common::open(&mut sim, Arm::Right, 0.11);
    assert!(
        common::arm_to(
            &mut sim,
            Arm::Right,
            common::level(0.25, -0.2, 0.95, 0.0),
            vec![]
        )
        .outcome
        .is_reached()
    );
    assert!(
        common::arm_to(
            &mut sim,
            Arm::Right,
            common::level(0.45, -0.2, 0.95, 0.0),
            vec![]
        )
        .outcome
        .is_reached()
    );
    let r = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.58, -0.2, 0.95, 0.0),
        vec![],
    );
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    assert_eq!(state_of(&sim, "cereal"), BodyState::Fallen);
    assert_eq!(
        common::events(&sim, "knocked_over").len(),
        1,
        "{:?}",
        sim.world.events
    );
    let aabb = sim.world.bodies[sim.world.body_id("cereal").unwrap()].aabb();
    assert!(
        aabb.maxs.z - aabb.mins.z < 0.1,
        "it lies on its side: {aabb:?}"
    );
    assert!(
        (aabb.mins.z - 0.75).abs() < 0.01,
        "on the table top: {aabb:?}"
    );
    // Later commands leave it fallen.
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.3, -0.2, 0.95, 0.0),
        vec![],
    );
    assert_eq!(state_of(&sim, "cereal"), BodyState::Fallen);
}

#[test]
fn low_push_slides_the_box_instead() {
    let mut sim = common::with_table(&object(
        "cereal",
        "{ box = { size_m = [0.05, 0.14, 0.3] } }",
        0.4,
        0.6,
        -0.2,
        0.0,
    ));
    let x0 = sim.world.bodies[sim.world.body_id("cereal").unwrap()]
        .pose
        .translation
        .x;
    let r = common::push_low(&mut sim);
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    assert_eq!(state_of(&sim, "cereal"), BodyState::Upright);
    let x1 = sim.world.bodies[sim.world.body_id("cereal").unwrap()]
        .pose
        .translation
        .x;
    assert!(x1 - x0 > 0.02, "slid {:.3} m", x1 - x0);
    assert_eq!(common::events(&sim, "pushed").len(), 1);
}

/// A side grasp along a lying carrot's axis, 0.08 m from its centre of mass.
fn carrot_grasp(mass_kg: f64) -> sim::Simulation {
    let mut sim = common::with_table(&object(
        "carrot",
        "{ capsule = { radius_m = 0.02, length_m = 0.19 } }",
        mass_kg,
        0.665,
        -0.2,
        0.0,
    ));
    common::open(&mut sim, Arm::Right, 0.11);
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.25, -0.2, 0.79, 0.0),
        vec![],
    );
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.45, -0.2, 0.79, 0.0),
        vec![],
    );
    let a = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.585, -0.2, 0.79, 0.0),
        vec![],
    );
    assert!(a.outcome.is_reached(), "{}", a.outcome);
    let c = common::close(&mut sim, Arm::Right);
    assert!(
        c.state.right.holding,
        "the fingers hold it while it rests on the table"
    );
    sim
}

#[test]
fn long_object_grasped_far_from_its_centre_slips_when_lifted() {
    let mut sim = carrot_grasp(0.1);
    let lift = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.585, -0.2, 0.9, 0.0),
        vec![],
    );
    assert!(lift.outcome.is_reached());
    assert!(
        !lift.state.right.holding,
        "0.1 kg at 0.08 m: 0.078 N·m > 0.05 N·m"
    );
    let dropped = common::events(&sim, "dropped");
    assert!(
        dropped.len() == 1 && dropped[0].contains("slipped"),
        "{dropped:?}"
    );
    assert!(z_of(&sim, "carrot") < 0.8, "it stayed on the table");
    // A light one held the same way stays in the gripper.
    let mut light = carrot_grasp(0.04);
    let lift = common::arm_to(
        &mut light,
        Arm::Right,
        common::level(0.585, -0.2, 0.9, 0.0),
        vec![],
    );
    assert!(lift.state.right.holding);
}

/// A cup with cereal in it at (0.5, -0.2) and a bowl at (0.63, -0.3).
fn pour_scene() -> sim::Simulation {
    let text = r#"
[[container]]
name = "cup"
kind = "cup"
shape = { cylinder = { radius_m = 0.04, height_m = 0.11 } }
mass_kg = 0.15
colour = [230, 230, 230]
on = "table"
placement = { fixed = { x_m = 0.5, y_m = -0.2 } }

[[object]]
name = "cereal"
shape = { sphere = { radius_m = 0.015 } }
mass_kg = 0.02
colour = [200, 150, 60]
on = "cup"
placement = { fixed = { x_m = 0.5, y_m = -0.2 } }

[[container]]
name = "bowl"
kind = "bowl"
shape = { cylinder = { radius_m = 0.08, height_m = 0.06 } }
colour = [30, 120, 220]
on = "table"
placement = { fixed = { x_m = 0.63, y_m = -0.3 } }
"#;
    let mut sim = common::with_table(text);
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.5, -0.2, 0.75);
    assert!(closed.state.right.holding);
    let up = sim.torso(&interfaces::TorsoCommand {
        lift_m: Some(0.51),
        yaw_rad: None,
    });
    assert!(up.outcome.is_reached(), "{}", up.outcome);
    let over = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.62, -0.2, 0.95, 0.0),
        vec![],
    );
    assert!(over.outcome.is_reached(), "{}", over.outcome);
    sim
}

#[test]
fn pouring_past_the_spill_angle_moves_the_content_into_the_bowl() {
    let mut sim = pour_scene();
    let small = sim.pour(&PourCommand {
        arm: Arm::Right,
        tilt_rad: 0.5,
    });
    assert!(small.outcome.is_reached());
    assert!(
        common::events(&sim, "poured").is_empty(),
        "30° is below the 60° spill angle"
    );
    let full = sim.pour(&PourCommand {
        arm: Arm::Right,
        tilt_rad: 1.9,
    });
    assert!(full.outcome.is_reached() && full.duration_s > 2.0);
    assert_eq!(
        common::events(&sim, "poured"),
        vec!["cereal from cup into bowl".to_owned()]
    );
    let in_bowl = sim::PredicateSpec::InContainer {
        object: "cereal".into(),
        container: "bowl".into(),
    };
    assert!(sim.world.holds(&in_bowl));
}

#[test]
fn pouring_needs_a_container() {
    let mut sim = common::with_table("");
    let r = sim.pour(&PourCommand {
        arm: Arm::Left,
        tilt_rad: 1.0,
    });
    assert!(
        matches!(r.outcome, CommandOutcome::Refused { ref limit } if limit.contains("container"))
    );
}

const PEOPLE: &str = r#"
[[object]]
name = "apple"
shape = { sphere = { radius_m = 0.035 } }
mass_kg = 0.18
colour = [200, 20, 20]
on = "table"
placement = { fixed = { x_m = 0.6, y_m = -0.2 } }

[[object]]
name = "cloth"
shape = { box = { size_m = [0.1, 0.08, 0.04] } }
mass_kg = 0.05
colour = [250, 250, 250]
deformable = true

[[person]]
name = "alice"
pose = { x_m = 0.4, y_m = -0.8, yaw_deg = 90 }
takes = true

[[person]]
name = "bob"
pose = { x_m = 0.2, y_m = 0.95, yaw_deg = -90 }
holds = "cloth"
"#;

#[test]
fn a_person_takes_the_offered_object_pulling_the_compliant_hand() {
    let mut sim = common::with_table(PEOPLE);
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(closed.state.right.holding);
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.6, -0.2, 0.95, 0.0),
        vec![],
    );
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.45, -0.4, 0.95, 0.0),
        vec![],
    );
    let c = sim.compliance(&interfaces::ComplianceCommand {
        arm: Arm::Right,
        axes: [true, true, false],
    });
    let d = c.state.right.compliance_displacement_m;
    let hand = sim.world.people[0].hand_map();
    let apple = sim.world.t_map_base().inverse_transform_point(
        sim.world.bodies[sim.world.body_id("apple").unwrap()]
            .aabb()
            .center(),
    );
    let towards = sim.world.t_map_base().inverse_transform_point(hand) - apple;
    assert!(
        d[0].hypot(d[1]) > 0.03,
        "the pull displaced the hand: {d:?}"
    );
    assert!(
        d[0] * f64::from(towards.x) + d[1] * f64::from(towards.y) > 0.0,
        "towards alice's hand: {d:?} vs {towards}"
    );
    assert_eq!(d[2], 0.0, "z is stiff");
    let open = common::open(&mut sim, Arm::Right, 0.1);
    assert!(!open.state.right.holding);
    assert_eq!(
        common::events(&sim, "handed_over"),
        vec!["apple to alice".to_owned()]
    );
    let p = sim::PredicateSpec::HeldByPerson {
        object: "apple".into(),
        person: "alice".into(),
    };
    assert!(sim.world.holds(&p));
    assert_eq!(open.state.right.compliance_displacement_m, [0.0; 3]);
}

#[test]
fn the_robot_receives_what_a_person_holds_out() {
    let mut sim = common::with_table(PEOPLE);
    let cloth = sim.world.body_id("cloth").unwrap();
    let c = sim.world.bodies[cloth].aabb().center();
    let t_base = sim.world.t_map_base();
    let p = t_base.inverse_transform_point(c);
    let (x, y, z) = (f64::from(p.x), f64::from(p.y), f64::from(p.z));
    let lift = sim.torso(&interfaces::TorsoCommand {
        lift_m: Some(z - 0.47),
        yaw_rad: None,
    });
    assert!(lift.outcome.is_reached());
    common::open(&mut sim, Arm::Left, 0.11);
    // Approach along +y (yaw −90° for the left arm would point it at −y; the left arm's yaw
    // limit is −90°..0°, so come in along +x beside bob's hand).
    assert!(
        common::arm_to(&mut sim, Arm::Left, common::level(0.2, y, z, 0.0), vec![])
            .outcome
            .is_reached()
    );
    let a = common::arm_to(&mut sim, Arm::Left, common::level(x, y, z, 0.0), vec![]);
    assert!(a.outcome.is_reached(), "{}", a.outcome);
    let closed = common::close(&mut sim, Arm::Left);
    assert!(closed.state.left.holding, "the cloth is straddled");
    assert_eq!(
        common::events(&sim, "received"),
        vec!["cloth from bob".to_owned()]
    );
    assert!(sim.world.people.iter().all(|p| p.holds.is_none()));
}

#[test]
fn top_grasp_pitched_down_holds_a_small_box() {
    let mut sim = common::with_table(&object(
        "gum",
        "{ box = { size_m = [0.06, 0.06, 0.08] } }",
        0.1,
        0.6,
        -0.2,
        0.0,
    ));
    let top = |x: f64, z: f64| {
        interfaces::Pose::from_xyz_rpy([x, -0.2, z], 0.0, std::f64::consts::FRAC_PI_4, 0.0)
    };
    common::open(&mut sim, Arm::Right, 0.11);
    for (x, z) in [(0.25, 0.93), (0.6, 0.93), (0.6, 0.83)] {
        let r = common::arm_to(&mut sim, Arm::Right, top(x, z), vec![]);
        assert!(r.outcome.is_reached(), "to ({x}, {z}): {}", r.outcome);
    }
    let (_, pitch, _) = sim.state().right.ee_pose.rpy();
    assert!((pitch - std::f64::consts::FRAC_PI_4).abs() < 1e-4);
    let closed = common::close(&mut sim, Arm::Right);
    assert!(
        closed.state.right.holding && (closed.state.right.gripper_width_m - 0.06).abs() < 0.002
    );
    let lift = common::arm_to(&mut sim, Arm::Right, top(0.6, 0.95), vec![]);
    assert!(lift.outcome.is_reached() && lift.state.right.holding);
    assert!(
        common::events(&sim, "pushed").is_empty() && common::events(&sim, "collision").is_empty()
    );
}

#[test]
fn releasing_over_a_trash_bin_disposes() {
    let bin = r#"
[[container]]
name = "trash"
kind = "trash_bin"
shape = { box = { size_m = [0.3, 0.3, 0.4] } }
wall_m = 0.01
mass_kg = 3.0
colour = [80, 80, 80]
on = "floor"
placement = { fixed = { x_m = 0.2, y_m = -0.56 } }
"#;
    let mut sim = common::with_table(&format!(
        "{}{bin}",
        object(
            "can",
            "{ cylinder = { radius_m = 0.033, height_m = 0.12 } }",
            0.05,
            0.6,
            -0.2,
            0.0
        )
    ));
    let (_, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
    assert!(closed.state.right.holding);
    common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.6, -0.2, 0.9, 0.0),
        vec![],
    );
    let off = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.3, -0.45, 0.9, 0.0),
        vec![],
    );
    assert!(off.outcome.is_reached(), "{}", off.outcome);
    let over = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.2, -0.56, 0.6, 0.0),
        vec![],
    );
    assert!(over.outcome.is_reached(), "{}", over.outcome);
    common::open(&mut sim, Arm::Right, 0.11);
    assert_eq!(
        common::events(&sim, "disposed"),
        vec!["can into trash".to_owned()]
    );
    let inside = sim::PredicateSpec::InContainer {
        object: "can".into(),
        container: "trash".into(),
    };
    assert!(sim.world.holds(&inside));
    assert!(
        common::events(&sim, "dropped").is_empty(),
        "disposing is not dropping"
    );
}
