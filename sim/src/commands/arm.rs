//! `cmd/arm`: a guarded linear move of one gripper in the base frame.
//!
//! The position moves on a straight line at the commanded speed; the yaw turns at the start,
//! along the line or at the end; roll and pitch turn only at the start or at the end (this
//! driver refuses `pitch = along_line`). The target must lie within the arm's reach from its
//! shoulder, with its yaw (relative to the torso) inside the arm's limits. Guards stop the move
//! as soon as their IR sensor reads below the threshold.

use interfaces::{Arm, ArmCommand, CommandResult, OrientationChange};
use parry3d::math::{Pose as Iso, Vector};

use super::path::{angle_diff, lerp, phase_at};
use crate::convert::{iso_from_pose, rotation_from_rpy, rpy};
use crate::physics::sweep::Motion;
use crate::robot::Robot;
use crate::robot::kinematics::shoulder_base;
use crate::robot::limits::within;
use crate::simulation::Simulation;
use crate::world::BodyState;

/// Most readings a guard may average.
const MAX_GUARD_SAMPLES: u32 = 32;

/// Orientation of a gripper as roll, pitch, yaw.
#[derive(Debug, Clone, Copy)]
struct Rpy {
    roll: f32,
    pitch: f32,
    yaw: f32,
}

impl Simulation {
    /// Checks an arm command against the limits; `Err` names the limit.
    fn check_arm(&self, cmd: &ArmCommand, target: &Iso) -> Result<(), String> {
        let l = &self.limits;
        if !cmd.target.is_finite() {
            return Err("arm target pose must be finite".to_owned());
        }
        if cmd.speed_mps.is_nan() || cmd.speed_mps <= 0.0 {
            return Err(format!(
                "arm speed_mps {} m/s must be > 0 (limit {} m/s)",
                cmd.speed_mps, l.arm_speed_mps
            ));
        }
        within("arm speed_mps", cmd.speed_mps, 0.0, l.arm_speed_mps, "m/s")?;
        if cmd.pitch == OrientationChange::AlongLine {
            return Err("arm pitch change `along_line` is not supported by this driver; use `at_start` or `at_end`".to_owned());
        }
        for g in &cmd.guards {
            within(
                &format!("guard {} below_m", g.sensor),
                g.below_m,
                0.0,
                l.ir_range_m,
                "m",
            )?;
            if !(1..=MAX_GUARD_SAMPLES).contains(&g.samples) {
                return Err(format!(
                    "guard {} samples {} is outside the limit [1, {MAX_GUARD_SAMPLES}]",
                    g.sensor, g.samples
                ));
            }
        }
        let o = rpy(&target.rotation);
        within(
            "arm target roll",
            f64::from(o.0),
            -l.roll_rad,
            l.roll_rad,
            "rad (tilt with cmd/pour)",
        )?;
        within(
            "arm target pitch",
            f64::from(o.1),
            l.pitch_rad[0],
            l.pitch_rad[1],
            "rad",
        )?;
        let g = self.world.geometry.arm(cmd.arm);
        let yaw_rel = angle_diff(self.world.robot.torso_yaw_rad, o.2);
        let yaw_name = format!("{} arm grasp yaw (relative to the torso)", cmd.arm);
        within(
            &yaw_name,
            f64::from(yaw_rel),
            g.yaw_min_rad as f32,
            g.yaw_max_rad as f32,
            "rad",
        )?;
        self.check_workspace(cmd.arm, target.translation)
    }

    /// The line from the current grasp position to `p1` stays within the arm's reach.
    fn check_workspace(&self, arm: Arm, p1: Vector) -> Result<(), String> {
        let r = &self.world.robot;
        let g = self.world.geometry.arm(arm);
        let shoulder = shoulder_base(&self.world.geometry, arm, r.torso_lift_m, r.torso_yaw_rad);
        let reach = (g.upper_arm_m + g.forearm_m) as f32;
        let min = self.limits.arm_min_reach_m;
        let p0 = r.arm(arm).t_base_grasp.translation;
        let name = format!("{arm} arm reach (target distance from the shoulder)");
        within(&name, f64::from((p1 - shoulder).length()), min, reach, "m")?;
        let closest = closest_on_segment(p0, p1, shoulder);
        let name = format!("{arm} arm reach along the line (closest approach to the shoulder)");
        within(
            &name,
            f64::from((closest - shoulder).length()),
            min,
            f32::MAX,
            "m",
        )?;
        if p1.z < 0.02 {
            return Err(format!(
                "arm target height {:.3} m is below the limit 0.02 m above the floor",
                p1.z
            ));
        }
        Ok(())
    }

    /// Executes an arm command.
    pub fn arm(&mut self, cmd: &ArmCommand) -> CommandResult {
        self.tick();
        let target = iso_from_pose(&cmd.target);
        if let Err(limit) = self.check_arm(cmd, &target) {
            return self.refuse(limit);
        }
        let arm = cmd.arm;
        let start = self.world.robot.arm(arm).t_base_grasp;
        if target.translation.z > start.translation.z + 0.01 {
            self.slip_if_marked(arm);
        }
        let path = ArmPath::new(start, target, cmd, self.limits.wrist_radps);
        let error0 = self.world.robot.arm(arm).pose_error;
        let error1 = self
            .settings
            .execution_error()
            .draw_arm(&mut self.execution_rng);
        let robot0 = self.world.robot.clone();
        let at = |s: f32| {
            let mut r: Robot = robot0.clone();
            let a = r.arm_mut(arm);
            a.t_base_grasp = path.pose_at(s);
            a.pose_error = error0.lerp(&error1, s);
            r
        };
        let motion = Motion {
            at: &at,
            travel_m: path.travel_m(),
            guards: Some((arm, &cmd.guards)),
            ir_sample_m: cmd.speed_mps as f32 / self.limits.ir_rate_hz,
        };
        let fraction = self.run_fraction(path.duration_s());
        let result = self.sweep_part(&motion, fraction);
        let a = self.world.robot.arm_mut(arm);
        a.t_base_grasp = path.pose_at(result.s_stop);
        a.pose_error = error0.lerp(&error1, result.s_stop);
        self.world.sync_held();
        let outcome = self.sweep_outcome(&result, &format!("cmd/arm {arm}"));
        let outcome = self.part_outcome(outcome, fraction);
        self.finish(outcome, f64::from(path.duration_s() * result.s_stop))
    }

    /// A grasp marked to slip loses its object as the lift begins.
    fn slip_if_marked(&mut self, arm: Arm) {
        let Some(held) = self.world.robot.arm(arm).held.clone() else {
            return;
        };
        let Some(reason) = held.slip else {
            return;
        };
        // The fingers stay where they gripped: closing them further would put them inside
        // the body lying just below them, and the next lift would report a collision.
        self.world.robot.arm_mut(arm).held = None;
        let id = held.body;
        self.world.bodies[id].state = BodyState::Fallen;
        for (c, _) in &held.contents {
            self.world.bodies[*c].state = BodyState::Upright;
        }
        let (fall, _) = self.world.drop_to_rest(id);
        let name = self.world.bodies[id].name.clone();
        self.world.event(
            "dropped",
            &name,
            format!("{reason}; fell {fall:.2} m out of the {arm} gripper"),
        );
    }
}

/// A three-phase arm move: orientation changes at the start, the line (with the yaw along it
/// when asked), orientation changes at the end.
#[derive(Debug, Clone, Copy)]
struct ArmPath {
    start: Iso,
    target: Iso,
    o0: Rpy,
    o1: Rpy,
    dyaw: f32,
    dtilt: f32,
    durations: [f32; 3],
    yaw: OrientationChange,
    pitch: OrientationChange,
}

impl ArmPath {
    fn new(start: Iso, target: Iso, cmd: &ArmCommand, wrist_radps: f32) -> ArmPath {
        let rpy_of = |iso: &Iso| {
            let (roll, pitch, yaw) = rpy(&iso.rotation);
            Rpy { roll, pitch, yaw }
        };
        let (o0, o1) = (rpy_of(&start), rpy_of(&target));
        let dyaw = angle_diff(o0.yaw, o1.yaw);
        let dtilt = (o1.pitch - o0.pitch).abs().max((o1.roll - o0.roll).abs());
        let turn = |phase: OrientationChange| {
            let yaw = if cmd.yaw == phase { dyaw.abs() } else { 0.0 };
            let tilt = if cmd.pitch == phase { dtilt } else { 0.0 };
            yaw.max(tilt) / wrist_radps
        };
        let dist = (target.translation - start.translation).length();
        let durations = [
            turn(OrientationChange::AtStart),
            dist / cmd.speed_mps as f32,
            turn(OrientationChange::AtEnd),
        ];
        ArmPath {
            start,
            target,
            o0,
            o1,
            dyaw,
            dtilt,
            durations,
            yaw: cmd.yaw,
            pitch: cmd.pitch,
        }
    }

    /// Largest distance a piece of the hand travels, metres (rotations counted at 0.15 m).
    fn travel_m(&self) -> f32 {
        (self.target.translation - self.start.translation).length()
            + (self.dyaw.abs() + self.dtilt) * 0.15
    }

    /// Duration of the whole move, seconds.
    fn duration_s(&self) -> f32 {
        self.durations.iter().sum()
    }

    /// The grasp pose at `s ∈ [0, 1]`.
    fn pose_at(&self, s: f32) -> Iso {
        let (phase, f) = phase_at(&self.durations, s);
        let pos = match phase {
            0 => self.start.translation,
            1 => self.start.translation.lerp(self.target.translation, f),
            _ => self.target.translation,
        };
        let yaw_f = match (self.yaw, phase) {
            (OrientationChange::AtStart, 0)
            | (OrientationChange::AlongLine, 1)
            | (OrientationChange::AtEnd, 2) => f,
            (OrientationChange::AtStart, _) | (OrientationChange::AlongLine, 2) => 1.0,
            _ => 0.0,
        };
        let tilt_f = match (self.pitch, phase) {
            (OrientationChange::AtStart, 0) => f,
            (OrientationChange::AtStart, _) => 1.0,
            (_, 2) => f,
            _ => 0.0,
        };
        let (o0, o1) = (self.o0, self.o1);
        let rotation = rotation_from_rpy(
            lerp(o0.roll, o1.roll, tilt_f),
            lerp(o0.pitch, o1.pitch, tilt_f),
            o0.yaw + self.dyaw * yaw_f,
        );
        Iso::from_parts(pos, rotation)
    }
}

/// The point of segment `a–b` closest to `p`.
fn closest_on_segment(a: Vector, b: Vector, p: Vector) -> Vector {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 < 1e-12 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::Pose;

    #[test]
    fn pitch_turns_only_in_its_phase_and_yaw_along_the_line() {
        let start = iso_from_pose(&Pose::from_xyz_rpy([0.3, -0.2, 0.8], 0.0, 0.0, 0.0));
        let target = iso_from_pose(&Pose::from_xyz_rpy([0.5, -0.2, 0.9], 0.0, 0.7, 0.4));
        let mut cmd = ArmCommand {
            arm: Arm::Right,
            target: Pose::IDENTITY,
            speed_mps: 0.1,
            yaw: OrientationChange::AlongLine,
            pitch: OrientationChange::AtEnd,
            guards: vec![],
        };
        let path = ArmPath::new(start, target, &cmd, 1.0);
        let mid = path.pose_at(0.4);
        let (_, pitch, yaw) = rpy(&mid.rotation);
        assert!(pitch.abs() < 1e-5, "pitch waits for the end: {pitch}");
        assert!(yaw > 0.05 && yaw < 0.35, "yaw turns along the line: {yaw}");
        let (_, pitch, yaw) = rpy(&path.pose_at(1.0).rotation);
        assert!((pitch - 0.7).abs() < 1e-4 && (yaw - 0.4).abs() < 1e-4);
        cmd.pitch = OrientationChange::AtStart;
        let path = ArmPath::new(start, target, &cmd, 1.0);
        let early = path.pose_at(0.3);
        assert!(
            early.translation.x > 0.3,
            "the line started after the pitch turn"
        );
        assert!((rpy(&early.rotation).1 - 0.7).abs() < 1e-4);
        assert!((path.duration_s() - (0.7 + (0.04f32 + 0.01).sqrt() / 0.1)).abs() < 1e-3);
    }
}
