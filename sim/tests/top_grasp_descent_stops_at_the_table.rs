//! A top grasp's descent guarded by the averaged `tip_down` IR reading stops with the finger
//! tips just above the table wherever the hand truly stands within the arm's error, and the
//! grasp of a pen lying on the table then holds; an object under a finger stops it high. The
//! IR noise (σ 2 mm, as large as the clearance) is on; seeds spread over a range.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use interfaces::{
    Arm, ArmCommand, CommandOutcome, CommandResult, Guard, IrSensor, OrientationChange, Pose,
};
use sim::{Scenario, Simulation};

const TABLE_Z: f64 = 0.75;
const PITCH: f64 = std::f64::consts::FRAC_PI_4;
/// Finger half length and half height (the Cosero-like gripper).
const HALF_L: f64 = 0.04;
const HALF_H: f64 = 0.025;
/// The descent of the top grasp (skills' grasp primitive): at 0.03 m/s, sixteen readings
/// averaged, aimed at the tips 5.3 mm above the table.
const AIM_M: f64 = 0.0053;
const SAMPLES: u32 = 16;
const DESCENT_SPEED_MPS: f64 = 0.03;

fn seeds() -> impl Iterator<Item = u64> {
    (0..30u64).map(|k| 11 + 337 * k)
}

/// A pen lying along x at (0.6, −0.2), with `extra` objects; the IR noise on, the arm exact.
fn scene(seed: u64, extra: &str) -> Simulation {
    scene_with(seed, extra, 0.0, 0.0)
}

/// [`scene`] with the arm's end-pose error bounded by `arm_m` and `arm_deg`.
fn scene_with(seed: u64, extra: &str, arm_m: f64, arm_deg: f64) -> Simulation {
    let (header, table) = (common::HEADER, common::TABLE);
    let text = format!(
        r#"{header}
[sim.execution_error]
arm_position_m = {arm_m}
arm_angle_deg = {arm_deg}
odometry_ratio = 0.0
head_angle_deg = 0.0
ir_sigma_m = 0.002
{table}
[[object]]
name = "pen"
shape = {{ capsule = {{ radius_m = 0.006, length_m = 0.14 }} }}
mass_kg = 0.01
colour = [20, 20, 20]
on = "table"
placement = {{ fixed = {{ x_m = 0.6, y_m = -0.2 }} }}
{extra}
"#
    );
    let scenario = Scenario::parse(&text).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&scenario, seed).unwrap_or_else(|e| panic!("{e}"));
    common::torso_for(&mut sim, 0.805);
    sim
}

/// The top-grasp pose pitched 45° along +x whose tips' lowest corner is `corner_m` above the
/// table over the pen's centre line at x = `x`.
fn top_pose(x: f64, corner_m: f64) -> Pose {
    let (sp, cp) = PITCH.sin_cos();
    let back = -HALF_L * cp + HALF_H * sp;
    let z = TABLE_Z + corner_m + HALF_L * sp + HALF_H * cp;
    Pose::from_xyz_rpy([x + back, -0.2, z], 0.0, PITCH, 0.0)
}

/// Corner height above the table of a pose from [`top_pose`]'s family.
fn corner_m(pose: &Pose) -> f64 {
    let (sp, cp) = PITCH.sin_cos();
    pose.position[2] - TABLE_Z - HALF_L * sp - HALF_H * cp
}

/// Height above the table of the lowest point of the right hand's fingers as they truly stand.
fn true_lowest_m(sim: &Simulation) -> f64 {
    let robot = &sim.world.robot;
    let a = robot.arm(Arm::Right);
    let grasp = robot.t_map_base() * a.t_base_grasp_actual();
    let half_w = a.width_m / 2.0;
    let mut lowest = f32::INFINITY;
    for y in [half_w, half_w + 0.015, -half_w, -half_w - 0.015] {
        for x in [HALF_L as f32, -(HALF_L as f32)] {
            let p = grasp * parry3d::math::Vector::new(x, y, -HALF_H as f32);
            lowest = lowest.min(p.z);
        }
    }
    f64::from(lowest) - TABLE_Z
}

/// The guard's threshold: the `tip_down` reading with the corner `AIM_M` above the table.
fn threshold_m() -> f64 {
    (AIM_M + interfaces::TIP_DOWN_IR_INSET_M * PITCH.sin()) / PITCH.cos()
}

fn move_arm(sim: &mut Simulation, target: Pose, guards: Vec<Guard>) -> CommandResult {
    move_arm_at(sim, target, guards, 0.1)
}

fn move_arm_at(
    sim: &mut Simulation,
    target: Pose,
    guards: Vec<Guard>,
    speed_mps: f64,
) -> CommandResult {
    sim.arm(&ArmCommand {
        arm: Arm::Right,
        target,
        speed_mps,
        yaw: OrientationChange::AlongLine,
        pitch: OrientationChange::AtStart,
        guards,
    })
}

/// Pre-grasp 6 cm up the approach line, then the descent to a commanded end with the corner
/// `end_corner_m` above the table; where it stopped.
fn descend(sim: &mut Simulation, end_corner_m: f64) -> CommandResult {
    common::open(sim, Arm::Right, 0.12);
    let above = common::level(0.3, -0.2, 0.9, 0.0);
    let r = move_arm(sim, above, vec![]);
    assert!(r.outcome.is_reached(), "above the table: {}", r.outcome);
    let pre = top_pose(0.6 - 0.06, 0.06);
    let r = move_arm(sim, pre, vec![]);
    assert!(r.outcome.is_reached(), "pre-grasp: {}", r.outcome);
    let end = top_pose(0.6 - end_corner_m, end_corner_m);
    let guard = Guard {
        sensor: IrSensor::TipDown,
        below_m: threshold_m(),
        samples: SAMPLES,
    };
    move_arm_at(sim, end, vec![guard], DESCENT_SPEED_MPS)
}

/// The descent ended on the `tip_down` guard.
fn stopped_by_tip_down(seed: u64, r: &CommandResult) {
    let CommandOutcome::Guarded { sensor, .. } = r.outcome else {
        panic!(
            "seed {seed}: expected the tip_down guard, got {}",
            r.outcome
        );
    };
    assert_eq!(sensor, IrSensor::TipDown, "seed {seed}");
}

#[test]
fn a_hand_five_mm_low_stops_above_the_table_and_the_pen_is_held() {
    let mut stops = Vec::new();
    let mut held = 0;
    let n = seeds().count();
    for seed in seeds() {
        let mut sim = scene(seed, "");
        // The skill commands the corner 5 mm below the table; the hand stands 5 mm lower.
        let r = descend(&mut sim, -0.010);
        stopped_by_tip_down(seed, &r);
        let h = corner_m(&r.state.right.ee_pose);
        stops.push(h);
        assert!(
            common::events(&sim, "collision").is_empty(),
            "seed {seed}: {:?}",
            common::events(&sim, "collision")
        );
        let closed = common::close(&mut sim, Arm::Right);
        let here = r.state.right.ee_pose;
        let mut lifted = here;
        lifted.position[2] += 0.06;
        let up = move_arm(&mut sim, lifted, vec![]);
        if closed.state.right.holding && up.state.right.holding && up.outcome.is_reached() {
            held += 1;
        }
    }
    stops.sort_by(f64::total_cmp);
    let (lo, med, hi) = (stops[0], stops[stops.len() / 2], stops[stops.len() - 1]);
    println!(
        "tips stopped {:.1} / {:.1} / {:.1} mm above the table (min / median / max); pen held {held} / {n}",
        lo * 1e3,
        med * 1e3,
        hi * 1e3
    );
    assert!(lo > 0.0003, "a stop touched the table: {lo}");
    assert!(
        hi < 0.0045,
        "a stop stayed too high for the pen's pads: {hi}"
    );
    assert!(held >= n - 1, "pen held {held} / {n}");
}

#[test]
fn a_hand_five_mm_high_still_reaches_down_to_the_table() {
    let n = seeds().count();
    let mut held = 0;
    for seed in seeds() {
        let mut sim = scene(seed, "");
        // Commanded 5 mm below the table, the hand 5 mm high: it ends at the table's level.
        let r = descend(&mut sim, 0.0);
        let h = corner_m(&r.state.right.ee_pose);
        assert!(
            h > 0.0 - 1e-6 && h < 0.0045,
            "seed {seed}: ended {h} m above ({})",
            r.outcome
        );
        assert!(common::events(&sim, "collision").is_empty(), "seed {seed}");
        if common::close(&mut sim, Arm::Right).state.right.holding {
            held += 1;
        }
    }
    println!("pen held {held} / {n}");
    assert!(held >= n - 1, "pen held {held} / {n}");
}

#[test]
fn an_object_under_a_finger_stops_the_descent_high() {
    // A 25 mm block under the left finger's path, beside the pen: the finger would land on it.
    let block = r#"
[[object]]
name = "block"
shape = { box = { size_m = [0.07, 0.03, 0.025] } }
mass_kg = 0.1
colour = [200, 200, 200]
on = "table"
placement = { fixed = { x_m = 0.565, y_m = -0.135 } }
"#;
    for seed in seeds() {
        let mut sim = scene(seed, block);
        let r = descend(&mut sim, -0.005);
        stopped_by_tip_down(seed, &r);
        let h = corner_m(&r.state.right.ee_pose);
        assert!(h > 0.02, "seed {seed}: stopped {h} m above the table");
        assert!(common::events(&sim, "collision").is_empty(), "seed {seed}");
        assert!(common::events(&sim, "pushed").is_empty(), "seed {seed}");
    }
}

#[test]
fn with_the_arms_error_the_descent_stops_above_the_table() {
    // The skill's descent: commanded 5 mm below the table; the hand truly within ±5 mm and
    // ±2° of where it is sent (each command draws its error).
    let mut stops = Vec::new();
    let mut touched = Vec::new();
    let mut held = 0;
    let seeds: Vec<u64> = (0..200u64).map(|k| 5 + 7919 * k).collect();
    for &seed in &seeds {
        let mut sim = scene_with(seed, "", 0.005, 2.0);
        let r = descend(&mut sim, -0.005);
        let h = true_lowest_m(&sim);
        if !common::events(&sim, "collision").is_empty() {
            touched.push((seed, r.outcome.to_string()));
            continue;
        }
        stops.push(h);
        let closed = common::close(&mut sim, Arm::Right);
        let mut lifted = r.state.right.ee_pose;
        lifted.position[2] += 0.06;
        let up = move_arm(&mut sim, lifted, vec![]);
        if closed.state.right.holding && up.state.right.holding {
            held += 1;
        }
    }
    stops.sort_by(f64::total_cmp);
    let q = |f: f64| stops[((stops.len() - 1) as f64 * f) as usize] * 1e3;
    println!(
        "{} / {} descents stopped without touching; lowest finger point {:.1} / {:.1} / {:.1} / {:.1} mm above the table (min / 5 % / median / max); pen held {held}; touched: {touched:?}",
        stops.len(),
        seeds.len(),
        q(0.0),
        q(0.05),
        q(0.5),
        q(1.0)
    );
    assert!(touched.len() <= 2, "{touched:?}");
    assert!(held + 4 >= seeds.len(), "pen held {held} / {}", seeds.len());
}
