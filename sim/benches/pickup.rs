//! Wall time of a complete simulated pick-up from `scenarios/pick_and_place.toml`: drive to
//! the table, look, torso down, open, pre-grasp, guarded approach, close, lift, retreat, with a
//! 640x480 frame rendered at each of the four points a skill would perceive. About 15 s of
//! simulated time; the target is under 2 s of wall time (perception itself not included).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use interfaces::{
    Arm, ArmCommand, BaseCommand, BaseTarget, GripperAction, GripperCommand, Guard, HeadCommand,
    IrSensor, OrientationChange, Pose, Pose2, TorsoCommand,
};
use sim::{Scenario, Simulation};

fn arm(sim: &mut Simulation, x: f64, y: f64, z: f64, guards: Vec<Guard>) {
    let cmd = ArmCommand {
        arm: Arm::Right,
        target: Pose::from_xyz_rpy([x, y, z], 0.0, 0.0, 0.0),
        speed_mps: 0.15,
        yaw: OrientationChange::AlongLine,
        pitch: OrientationChange::AtStart,
        guards,
    };
    let r = sim.arm(&cmd);
    assert!(
        matches!(
            r.outcome,
            interfaces::CommandOutcome::Reached | interfaces::CommandOutcome::Guarded { .. }
        ),
        "{}",
        r.outcome
    );
}

/// One pick-up; returns the simulated time it took.
fn pickup(sim: &mut Simulation) -> f64 {
    let t0 = sim.clock().now_s();
    sim.base(&BaseCommand {
        target: BaseTarget::Absolute(Pose2::new(0.35, 0.0, 0.0)),
        max_speed_mps: None,
    });
    sim.head(&HeadCommand {
        pan_rad: 0.0,
        tilt_rad: 0.8,
    });
    sim.render(640, 480);
    let cup = sim.world.bodies[sim.world.body_id("cup").unwrap()]
        .pose
        .translation;
    let p = sim.world.t_map_base().inverse_transform_point(cup);
    let (x, y) = (f64::from(p.x), f64::from(p.y));
    sim.torso(&TorsoCommand {
        lift_m: Some(0.155),
        yaw_rad: None,
    });
    sim.render(640, 480);
    sim.gripper(&GripperCommand {
        arm: Arm::Right,
        action: GripperAction::Open { width_m: 0.11 },
    });
    arm(sim, 0.25, y, 0.805, vec![]);
    arm(sim, x - 0.12, y, 0.805, vec![]);
    sim.render(640, 480);
    arm(
        sim,
        x,
        y,
        0.805,
        vec![Guard {
            sensor: IrSensor::TipForward,
            below_m: 0.02,
            samples: 1,
        }],
    );
    let closed = sim.gripper(&GripperCommand {
        arm: Arm::Right,
        action: GripperAction::Close,
    });
    assert!(closed.state.right.holding);
    arm(sim, x, y, 0.9, vec![]);
    arm(sim, 0.3, y, 0.9, vec![]);
    sim.render(640, 480);
    sim.clock().now_s() - t0
}

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/pick_and_place.toml");
    let scenario = Scenario::load(&path).unwrap();
    let fresh = || Simulation::new(&scenario, 7).unwrap().with_speed(0.0);
    let simulated_s = pickup(&mut fresh());
    eprintln!("one pick-up takes {simulated_s:.1} s of simulated time");
    c.bench_function("pickup_side_grasp", |b| {
        b.iter_batched(fresh, |mut s| pickup(&mut s), BatchSize::SmallInput)
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
