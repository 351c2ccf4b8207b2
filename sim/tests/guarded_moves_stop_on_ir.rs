//! Guarded linear moves stop as soon as the chosen IR sensor reads below its threshold, and
//! out-of-limit moves are refused with the limit named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use interfaces::{Arm, CommandOutcome, Guard, IrSensor};

fn cup_at(x: f64, y: f64) -> sim::Simulation {
    let table = common::TABLE;
    let text = format!(
        r#"{table}
[[object]]
name = "cup"
shape = {{ cylinder = {{ radius_m = 0.035, height_m = 0.10 }} }}
mass_kg = 0.2
colour = [200, 0, 0]
on = "table"
placement = {{ fixed = {{ x_m = {x}, y_m = {y} }} }}
"#
    );
    let mut sim = common::sim(&text);
    common::torso_for(&mut sim, 0.805);
    common::open(&mut sim, Arm::Right, 0.11);
    assert!(
        common::arm_to(
            &mut sim,
            Arm::Right,
            common::level(0.25, -0.2, 0.805, 0.0),
            vec![]
        )
        .outcome
        .is_reached()
    );
    assert!(
        common::arm_to(
            &mut sim,
            Arm::Right,
            common::level(0.45, -0.2, 0.805, 0.0),
            vec![]
        )
        .outcome
        .is_reached()
    );
    sim
}

#[test]
fn palm_guard_stops_the_approach_at_the_threshold() {
    let mut sim = cup_at(0.6, -0.2);
    let guard = Guard {
        sensor: IrSensor::Palm,
        below_m: 0.02,
        samples: 1,
    };
    let r = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.62, -0.2, 0.805, 0.0),
        vec![guard],
    );
    let CommandOutcome::Guarded { sensor, reading_m } = r.outcome else {
        panic!("expected a guard stop, got {}", r.outcome);
    };
    assert_eq!(sensor, IrSensor::Palm);
    assert!(reading_m <= 0.02 && reading_m > 0.015, "{reading_m}");
    // The palm (0.04 m behind the grasp origin) stops 0.02 m before the cup's surface at x = 0.565.
    let x = r.state.right.ee_pose.position[0];
    assert!(
        (x - (0.565 - 0.02 + 0.04)).abs() < 0.004,
        "stopped at x = {x}"
    );
    // It took only the time of the distance covered, not of the whole line.
    let full_s = (0.62 - 0.45) / 0.2;
    let done_s = (x - 0.45) / 0.2;
    assert!(
        (r.duration_s - done_s).abs() < 0.01 && r.duration_s < full_s,
        "{} s",
        r.duration_s
    );
    assert!(common::events(&sim, "pushed").is_empty());
}

#[test]
fn finger_tip_guard_catches_a_misaligned_object_before_contact() {
    // The cup sits 0.06 m to the left: the left finger is heading straight for it.
    let mut sim = cup_at(0.6, -0.14);
    let before = sim.world.bodies[sim.world.body_id("cup").unwrap()]
        .pose
        .translation;
    let guard = Guard {
        sensor: IrSensor::TipForward,
        below_m: 0.03,
        samples: 1,
    };
    let r = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.62, -0.2, 0.805, 0.0),
        vec![guard],
    );
    assert!(
        matches!(
            r.outcome,
            CommandOutcome::Guarded {
                sensor: IrSensor::TipForward,
                ..
            }
        ),
        "{}",
        r.outcome
    );
    let after = sim.world.bodies[sim.world.body_id("cup").unwrap()]
        .pose
        .translation;
    assert_eq!(before, after, "the cup was not touched");
    assert!(common::events(&sim, "pushed").is_empty());
    // Without the guard the same move pushes the cup.
    let mut unguarded = cup_at(0.6, -0.14);
    let r = common::arm_to(
        &mut unguarded,
        Arm::Right,
        common::level(0.62, -0.2, 0.805, 0.0),
        vec![],
    );
    assert!(r.outcome.is_reached(), "{}", r.outcome);
    assert_eq!(
        common::events(&unguarded, "pushed").len(),
        1,
        "{:?}",
        unguarded.world.events
    );
}

#[test]
fn guard_already_below_threshold_stops_at_once() {
    let mut sim = cup_at(0.6, -0.2);
    // Tip-down sees the table 0.03 m below the finger tips.
    let guard = Guard {
        sensor: IrSensor::TipDown,
        below_m: 0.1,
        samples: 1,
    };
    let r = common::arm_to(
        &mut sim,
        Arm::Right,
        common::level(0.5, -0.2, 0.805, 0.0),
        vec![guard],
    );
    assert!(
        matches!(r.outcome, CommandOutcome::Guarded { sensor: IrSensor::TipDown, reading_m } if (reading_m - 0.03).abs() < 0.002),
        "{}",
        r.outcome
    );
    assert_eq!(r.duration_s, 0.0);
}

#[test]
fn out_of_limit_moves_are_refused_naming_the_limit() {
    let mut sim = cup_at(0.6, -0.2);
    let before = sim.state();
    let cases = [
        (common::level(1.2, -0.2, 0.805, 0.0), "reach", vec![]),
        (common::level(0.5, -0.2, 0.805, -0.5), "grasp yaw", vec![]),
        (
            common::level(0.5, -0.2, 0.805, 0.0),
            "below_m",
            vec![Guard {
                sensor: IrSensor::Palm,
                below_m: 0.5,
                samples: 1,
            }],
        ),
        (
            interfaces::Pose::from_xyz_rpy([0.5, -0.2, 0.805], 0.4, 0.0, 0.0),
            "roll",
            vec![],
        ),
    ];
    for (target, limit, guards) in cases {
        let r = common::arm_to(&mut sim, Arm::Right, target, guards);
        let CommandOutcome::Refused { limit: text } = &r.outcome else {
            panic!("expected a refusal naming {limit}, got {}", r.outcome);
        };
        assert!(text.contains(limit) && text.contains("limit"), "{text}");
        assert_eq!(r.duration_s, 0.0);
    }
    let mut fast = interfaces::ArmCommand {
        arm: Arm::Right,
        target: common::level(0.5, -0.2, 0.805, 0.0),
        speed_mps: 3.0,
        yaw: interfaces::OrientationChange::AlongLine,
        pitch: interfaces::OrientationChange::AtStart,
        guards: vec![],
    };
    assert!(
        matches!(sim.arm(&fast).outcome, CommandOutcome::Refused { ref limit } if limit.contains("speed_mps"))
    );
    fast.speed_mps = 0.2;
    fast.pitch = interfaces::OrientationChange::AlongLine;
    assert!(
        matches!(sim.arm(&fast).outcome, CommandOutcome::Refused { ref limit } if limit.contains("pitch"))
    );
    assert_eq!(
        sim.state().right.ee_pose,
        before.right.ee_pose,
        "refusals moved nothing"
    );
    let torso = sim.torso(&interfaces::TorsoCommand {
        lift_m: Some(1.2),
        yaw_rad: None,
    });
    assert!(
        matches!(torso.outcome, CommandOutcome::Refused { ref limit } if limit.contains("torso lift_m") && limit.contains("0.900")),
        "{}",
        torso.outcome
    );
    let head = sim.head(&interfaces::HeadCommand {
        pan_rad: 3.0,
        tilt_rad: 0.0,
    });
    assert!(matches!(head.outcome, CommandOutcome::Refused { ref limit } if limit.contains("pan")));
    let grip = common::open(&mut sim, Arm::Right, 0.2);
    assert!(
        matches!(grip.outcome, CommandOutcome::Refused { ref limit } if limit.contains("width_m") && limit.contains("0.120"))
    );
}
