//! Base moves: durations from the velocity limit, a bounded seeded localisation error after
//! absolute moves, exact relative moves, walls stopping the base, doors recorded; and the same
//! seed giving the same run.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use interfaces::{BaseCommand, BaseTarget, CommandOutcome, Pose2};
use sim::{Scenario, Simulation};

fn scenario(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../scenarios")
            .join(name),
    )
    .unwrap()
}

/// A scenario of `tests/fixtures/`.
fn fixture(name: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(name),
    )
    .unwrap()
}

fn drive(sim: &mut Simulation, target: BaseTarget) -> interfaces::CommandResult {
    sim.base(&BaseCommand {
        target,
        max_speed_mps: None,
    })
}

#[test]
fn absolute_moves_end_off_by_a_bounded_seeded_error() {
    let mut errors = Vec::new();
    for seed in 0..8 {
        let mut sim = Simulation::new(&fixture("two_rooms.toml"), seed)
            .unwrap()
            .with_speed(0.0);
        let start = sim.world.robot.base_true;
        let goal = Pose2::new(1.0, 0.0, 0.3);
        let r = drive(&mut sim, BaseTarget::Absolute(goal));
        assert!(r.outcome.is_reached(), "{}", r.outcome);
        let truth = sim.world.robot.base_true;
        let travelled = (truth.x_m - start.x_m).hypot(truth.y_m - start.y_m);
        assert!(
            (r.duration_s - travelled / 0.6).abs() < 1e-3,
            "{travelled} m at 0.6 m/s: {}",
            r.duration_s
        );
        let believed = r.state.t_map_base;
        assert!(
            (believed.x_m - 1.0).abs() < 1e-6 && (believed.yaw_rad - 0.3).abs() < 1e-6,
            "localisation says it arrived: {believed:?}"
        );
        let e = truth.relative_to_self(&believed);
        assert!(
            e.x_m.abs() <= 0.05 + 1e-9
                && e.y_m.abs() <= 0.05 + 1e-9
                && e.yaw_rad.abs() <= 2f64.to_radians() + 1e-9,
            "{e:?}"
        );
        errors.push(e);
    }
    assert!(
        errors.windows(2).any(|w| w[0] != w[1]),
        "errors differ between seeds"
    );
    let spread = errors
        .iter()
        .map(|e| e.x_m.hypot(e.y_m))
        .fold(0.0, f64::max);
    assert!(
        spread > 0.01,
        "the error is large enough to matter: {spread}"
    );
}

#[test]
fn relative_moves_are_exact_in_the_base_frame() {
    let mut sim = Simulation::new(&fixture("two_rooms.toml"), 3).unwrap();
    let before = sim.world.robot.base_true;
    let believed_before = sim.state().t_map_base;
    let r = drive(&mut sim, BaseTarget::Relative(Pose2::new(0.2, 0.1, 0.0)));
    assert!(r.outcome.is_reached());
    let moved = before.relative_to_self(&sim.world.robot.base_true);
    assert!((moved.x_m - 0.2).abs() < 1e-5 && (moved.y_m - 0.1).abs() < 1e-5);
    let moved_believed = believed_before.relative_to_self(&r.state.t_map_base);
    assert!((moved_believed.x_m - 0.2).abs() < 1e-5 && (moved_believed.y_m - 0.1).abs() < 1e-5);
}

#[test]
fn walls_stop_the_base_and_doors_are_recorded() {
    let mut sim = Simulation::new(&fixture("two_rooms.toml"), 3).unwrap();
    // Through the dining door at y = 0 into the dining room.
    let r = drive(&mut sim, BaseTarget::Absolute(Pose2::new(3.0, 0.0, 0.0)));
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    assert!(sim.world.doors_passed.contains("dining_door"));
    let through = sim::PredicateSpec::RobotThroughDoor {
        door: "dining_door".into(),
    };
    assert!(sim.world.holds(&through));
    // Sideways into the dining room's south wall.
    let r = drive(&mut sim, BaseTarget::Relative(Pose2::new(0.0, -3.0, 0.0)));
    let CommandOutcome::Collided { with } = &r.outcome else {
        panic!("expected a collision, got {}", r.outcome);
    };
    assert!(with.contains("dining_wall_south"), "{with}");
    let y = sim.world.robot.base_true.y_m;
    assert!(y < -1.55 && y > -1.75, "stopped at the wall: y = {y}");
    assert!(r.duration_s < 3.0 / 0.6);
    assert_eq!(common::events(&sim, "collision").len(), 1);
}

#[test]
fn out_of_limit_base_commands_are_refused() {
    let mut sim = Simulation::new(&fixture("two_rooms.toml"), 3).unwrap();
    let r = sim.base(&BaseCommand {
        target: BaseTarget::Relative(Pose2::new(1.0, 0.0, 0.0)),
        max_speed_mps: Some(2.0),
    });
    assert!(
        matches!(r.outcome, CommandOutcome::Refused { ref limit } if limit.contains("max_speed_mps") && limit.contains("0.600")),
        "{}",
        r.outcome
    );
    let r = sim.base(&BaseCommand {
        target: BaseTarget::Relative(Pose2::new(f64::NAN, 0.0, 0.0)),
        max_speed_mps: None,
    });
    assert!(matches!(r.outcome, CommandOutcome::Refused { ref limit } if limit.contains("finite")));
}

/// A scripted run: drive, look, grasp, lift; returns every reply, event and a frame.
fn scripted_run(
    seed: u64,
) -> (
    Vec<interfaces::CommandResult>,
    Vec<interfaces::WorldEvent>,
    Vec<u16>,
) {
    let mut sim = Simulation::new(&scenario("pick_and_place.toml"), seed)
        .unwrap()
        .with_speed(0.0);
    let mut replies = vec![
        drive(&mut sim, BaseTarget::Absolute(Pose2::new(0.35, 0.0, 0.0))),
        sim.head(&interfaces::HeadCommand {
            pan_rad: 0.0,
            tilt_rad: 0.8,
        }),
    ];
    let frame = sim.render(160, 120).frame.depth_mm();
    replies.push(common::torso_for(&mut sim, 0.805));
    // The cup is drawn from x ∈ [0.85, 0.90], y ∈ [-0.30, -0.20] in the map; grasp where the
    // world put it (in the true base frame).
    let cup = sim.world.bodies[sim.world.body_id("cup").unwrap()]
        .pose
        .translation;
    let p = sim.world.t_map_base().inverse_transform_point(cup);
    let (a, c) = common::side_grasp(
        &mut sim,
        interfaces::Arm::Right,
        f64::from(p.x),
        f64::from(p.y),
        0.75,
    );
    assert!(c.state.right.holding, "{}", a.outcome);
    replies.push(a);
    replies.push(c);
    (replies, sim.world.events.clone(), frame)
}

#[test]
fn same_seed_gives_the_same_run() {
    let (a, ea, fa) = scripted_run(5);
    let (b, eb, fb) = scripted_run(5);
    assert_eq!(a, b);
    assert_eq!(ea, eb);
    assert_eq!(fa, fb);
    let (_, _, fc) = scripted_run(6);
    assert_ne!(
        fa, fc,
        "another seed draws other placements, errors and noise"
    );
}
