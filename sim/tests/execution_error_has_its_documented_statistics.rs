//! Execution error (`[sim.execution_error]`) on a minimal scene: the arm's end pose, the
//! odometry of relative base moves and the head's angles end off by uniform errors within the
//! documented bounds, the robot reports what it commanded, the same seed gives the same errors
//! and a scenario without the table has none.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use interfaces::{Arm, ArmCommand, BaseCommand, BaseTarget, HeadCommand, OrientationChange, Pose2};
use sim::{Scenario, Simulation};

/// An empty room with the robot in its middle, and `extra` appended (a `[sim.…]` table).
fn scene(extra: &str) -> Scenario {
    Scenario::parse(&format!(
        r#"
[scenario]
name = "execution_error"
tree = "tree.xml"
time_limit_s = 600
[[room]]
name = "hall"
min_m = [-4.0, -4.0]
max_m = [4.0, 4.0]
{extra}
"#
    ))
    .unwrap()
}

const WITH_ERROR: &str = "[sim.execution_error]";

/// Mean and standard deviation.
fn stats(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Checks that `xs` look uniform on `[-bound, bound]`: within it, reaching near both ends,
/// centred, with the standard deviation bound/√3 (±15 %).
fn assert_uniform(name: &str, xs: &[f64], bound: f64) {
    let (mean, sd) = stats(xs);
    let max = xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        max <= bound * 1.0001,
        "{name}: |error| {max} beyond {bound}"
    );
    assert!(
        max >= 0.9 * bound,
        "{name}: largest |error| {max} of {bound}"
    );
    assert!(mean.abs() <= 0.15 * bound, "{name}: mean {mean}");
    let expected = bound / 3f64.sqrt();
    assert!(
        (sd - expected).abs() <= 0.15 * expected,
        "{name}: sd {sd}, uniform gives {expected}"
    );
}

/// Moves the right arm back and forth `n` times between two poses near its reach; returns the
/// true-minus-commanded position (base frame, metres) and rotation vector (radians) after each.
fn arm_errors(sim: &mut Simulation, n: usize) -> Vec<([f64; 3], [f64; 3])> {
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let x = if k % 2 == 0 { 0.45 } else { 0.40 };
        let cmd = ArmCommand {
            arm: Arm::Right,
            target: interfaces::Pose::from_xyz_rpy([x, -0.25, 0.95], 0.0, 0.0, 0.2),
            speed_mps: 0.3,
            yaw: OrientationChange::AtStart,
            pitch: OrientationChange::AtStart,
            guards: Vec::new(),
        };
        let r = sim.arm(&cmd);
        assert!(r.outcome.is_reached(), "{}", r.outcome);
        let reported = r.state.right.ee_pose.to_isometry();
        let commanded = cmd.target.to_isometry();
        assert!(
            (reported.translation.vector - commanded.translation.vector).norm() < 1e-5,
            "the state reports the commanded pose"
        );
        let truth = sim.world.robot.right.t_base_grasp_actual();
        let t = truth.translation - sim.world.robot.right.t_base_grasp.translation;
        let rot = truth.rotation * sim.world.robot.right.t_base_grasp.rotation.inverse();
        let v = rot.to_scaled_axis();
        out.push((
            [f64::from(t.x), f64::from(t.y), f64::from(t.z)],
            [f64::from(v.x), f64::from(v.y), f64::from(v.z)],
        ));
    }
    out
}

#[test]
fn arm_end_pose_error_is_uniform_within_5_mm_and_2_degrees() {
    let mut sim = Simulation::new(&scene(WITH_ERROR), 3)
        .unwrap()
        .with_speed(0.0);
    let errors = arm_errors(&mut sim, 600);
    for axis in 0..3 {
        let t: Vec<f64> = errors.iter().map(|e| e.0[axis]).collect();
        assert_uniform(&format!("position axis {axis}"), &t, 0.005);
    }
    // Small rotations about the three axes: each component of the rotation vector is the
    // drawn angle (within the small-angle error of composing them).
    for axis in 0..3 {
        let r: Vec<f64> = errors.iter().map(|e| e.1[axis]).collect();
        let (_, sd) = stats(&r);
        let max = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let bound = 2f64.to_radians();
        assert!(
            max <= bound * 1.01,
            "angle axis {axis}: {max} beyond {bound}"
        );
        assert!(
            (sd - bound / 3f64.sqrt()).abs() < 0.15 * bound / 3f64.sqrt(),
            "angle axis {axis}: sd {sd}"
        );
    }
    // Same seed, same errors; another seed, others.
    let mut again = Simulation::new(&scene(WITH_ERROR), 3)
        .unwrap()
        .with_speed(0.0);
    assert_eq!(arm_errors(&mut again, 20), errors[..20].to_vec());
    let mut other = Simulation::new(&scene(WITH_ERROR), 4)
        .unwrap()
        .with_speed(0.0);
    assert_ne!(arm_errors(&mut other, 20), errors[..20].to_vec());
}

#[test]
fn without_the_table_the_arm_ends_exactly_where_commanded() {
    let mut sim = Simulation::new(&scene(""), 3).unwrap().with_speed(0.0);
    for (t, r) in arm_errors(&mut sim, 10) {
        assert!(t.iter().chain(&r).all(|v| v.abs() < 1e-9), "{t:?} {r:?}");
    }
}

#[test]
fn relative_base_moves_end_off_by_2_percent_while_odometry_believes_the_command() {
    let mut sim = Simulation::new(
        &scene("[sim]\nlocalisation_error_m = 0.0\nlocalisation_error_deg = 0.0\n[sim.execution_error]"),
        5,
    )
    .unwrap()
    .with_speed(0.0);
    let (mut ex, mut ey, mut eyaw) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..400 {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let cmd = Pose2::new(0.5 * sign, 0.0, 0.0);
        let before_true = sim.world.robot.base_true;
        let before_believed = sim.state().t_map_base;
        let r = sim.base(&BaseCommand {
            target: BaseTarget::Relative(cmd),
            max_speed_mps: None,
        });
        assert!(r.outcome.is_reached(), "{}", r.outcome);
        let truly = before_true.relative_to_self(&sim.world.robot.base_true);
        let believed = before_believed.relative_to_self(&r.state.t_map_base);
        assert!(
            (believed.x_m - cmd.x_m).abs() < 1e-9 && believed.y_m.abs() < 1e-9,
            "odometry believes the commanded motion: {believed:?}"
        );
        ex.push(truly.x_m - cmd.x_m);
        ey.push(truly.y_m);
        eyaw.push(truly.yaw_rad);
    }
    // 2 % of 0.5 m in x and y; 2 % of (0 rad turned + 0.5 m driven) in heading.
    assert_uniform("odometry x", &ex, 0.01);
    assert_uniform("odometry y", &ey, 0.01);
    assert_uniform("odometry heading", &eyaw, 0.01);
}

#[test]
fn head_angles_are_off_by_half_a_degree_and_frames_report_the_commanded_camera_pose() {
    let mut sim = Simulation::new(&scene(WITH_ERROR), 7)
        .unwrap()
        .with_speed(0.0);
    let (mut pan, mut tilt) = (Vec::new(), Vec::new());
    for k in 0..400 {
        let cmd = HeadCommand {
            pan_rad: if k % 2 == 0 { 0.2 } else { -0.2 },
            tilt_rad: 0.7,
        };
        let r = sim.head(&cmd);
        assert!(r.outcome.is_reached(), "{}", r.outcome);
        assert_eq!(r.state.head_pan_rad, f64::from(cmd.pan_rad as f32));
        let e = sim.world.robot.head_error_rad;
        pan.push(f64::from(e[0]));
        tilt.push(f64::from(e[1]));
    }
    let bound = 0.5f64.to_radians();
    assert_uniform("pan", &pan, bound);
    assert_uniform("tilt", &tilt, bound);
    // The frame's extrinsics are the commanded ones; the true camera is turned by the error.
    let rendered = sim.render(32, 24);
    let reported = rendered.frame.t_base_camera.to_isometry();
    let t_map_base = sim.world.robot.t_map_base();
    let truth = t_map_base.inverse() * rendered.t_map_camera;
    let q_reported = reported.rotation;
    let q_true = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        f64::from(truth.rotation.w),
        f64::from(truth.rotation.x),
        f64::from(truth.rotation.y),
        f64::from(truth.rotation.z),
    ));
    let off = q_reported.angle_to(&q_true);
    let e = sim.world.robot.head_error_rad;
    let expected = f64::from(e[0].hypot(e[1]));
    assert!(
        off > 0.0 && off <= 2.0 * bound && (off - expected).abs() < 0.3 * expected + 1e-4,
        "camera off by {off} rad, head error {e:?}"
    );
}

/// The finger tips' downward IR reading with the right hand at `n` poses 0.3 mm apart, 0.1 m
/// above a table.
fn tip_down_readings(sim: &mut Simulation, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let x = 0.44 + 0.0003 * k as f64;
            let cmd = ArmCommand {
                arm: Arm::Right,
                target: interfaces::Pose::from_xyz_rpy([x, -0.25, 0.86], 0.0, 0.0, 0.0),
                speed_mps: 0.3,
                yaw: OrientationChange::AtStart,
                pitch: OrientationChange::AtStart,
                guards: Vec::new(),
            };
            let r = sim.arm(&cmd);
            assert!(r.outcome.is_reached(), "{}", r.outcome);
            r.state.right.ir.tip_down_m
        })
        .collect()
}

#[test]
fn ir_readings_get_gaussian_noise_of_2_mm() {
    let table = "[[furniture]]\nname = \"table\"\nkind = \"table\"\ncenter_m = [0.70, -0.25]\nsize_m = [0.6, 0.6]\nheight_m = 0.75\n";
    let noisy_scene = scene(&format!(
        "[sim.execution_error]\narm_position_m = 0.0\narm_angle_deg = 0.0\n{table}"
    ));
    let mut noisy = Simulation::new(&noisy_scene, 9).unwrap().with_speed(0.0);
    let mut exact = Simulation::new(&scene(table), 9).unwrap().with_speed(0.0);
    let a = tip_down_readings(&mut noisy, 400);
    let b = tip_down_readings(&mut exact, 400);
    assert!(b.iter().all(|z| *z > 0.05 && *z < 0.2), "{:?}", &b[..4]);
    let d: Vec<f64> = a.iter().zip(&b).map(|(a, b)| a - b).collect();
    let (mean, sd) = stats(&d);
    assert!(mean.abs() < 0.0004, "mean {mean}");
    assert!((sd - 0.002).abs() < 0.0003, "sd {sd}");
    // The same seed reads the same.
    let mut again = Simulation::new(&noisy_scene, 9).unwrap().with_speed(0.0);
    assert_eq!(tip_down_readings(&mut again, 20), a[..20].to_vec());
}

#[test]
fn out_of_range_execution_error_is_named() {
    let e = Scenario::parse(
        "[scenario]\nname = \"x\"\ntree = \"t.xml\"\ntime_limit_s = 60\n[sim.execution_error]\narm_position_m = 0.2\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("sim.execution_error.arm_position_m"), "{e}");
}
