//! `cmd/torso`, `cmd/head`, `cmd/compliance` and `cmd/stop`.

use interfaces::{
    CommandOutcome, CommandResult, ComplianceCommand, HeadCommand, StopCommand, TorsoCommand,
};
use parry3d::math::{Pose as Iso, Rotation, Vector};

use super::path::{angle_diff, lerp};
use crate::physics::sweep::Motion;
use crate::robot::limits::within;
use crate::simulation::Simulation;

/// How long switching an arm's compliance takes, seconds (it applies at once; a stop during
/// the switch leaves it switched).
const COMPLIANCE_SWITCH_S: f32 = 0.1;

impl Simulation {
    /// Executes a torso command; the arms move with the torso.
    pub fn torso(&mut self, cmd: &TorsoCommand) -> CommandResult {
        self.tick();
        let l = self.limits;
        let r0 = self.world.robot.clone();
        let lift = cmd.lift_m.unwrap_or(f64::from(r0.torso_lift_m));
        let yaw = cmd.yaw_rad.unwrap_or(f64::from(r0.torso_yaw_rad));
        if let Err(e) = within("torso lift_m", lift, l.lift_m[0], l.lift_m[1], "m").and(within(
            "torso yaw_rad",
            yaw,
            l.torso_yaw_rad[0],
            l.torso_yaw_rad[1],
            "rad",
        )) {
            return self.refuse(e);
        }
        let (lift, yaw) = (lift as f32, yaw as f32);
        let dlift = lift - r0.torso_lift_m;
        let dyaw = angle_diff(r0.torso_yaw_rad, yaw);
        let at = |s: f32| {
            let mut r = r0.clone();
            r.torso_lift_m = lerp(r0.torso_lift_m, lift, s);
            r.torso_yaw_rad = r0.torso_yaw_rad + dyaw * s;
            let turn = Iso::from_parts(
                Vector::new(0.0, 0.0, dlift * s),
                Rotation::from_rotation_z(dyaw * s),
            );
            r.right.t_base_grasp = turn * r0.right.t_base_grasp;
            r.left.t_base_grasp = turn * r0.left.t_base_grasp;
            r
        };
        let motion = Motion {
            at: &at,
            travel_m: dlift.abs() + dyaw.abs() * 0.8,
            guards: None,
            ir_sample_m: 0.0,
        };
        let duration = (dlift.abs() / l.lift_speed_mps).max(dyaw.abs() / l.torso_turn_radps);
        let fraction = self.run_fraction(duration);
        let result = self.sweep_part(&motion, fraction);
        self.world.robot = at(result.s_stop);
        self.world.sync_held();
        let outcome = self.sweep_outcome(&result, "cmd/torso");
        let outcome = self.part_outcome(outcome, fraction);
        self.finish(outcome, f64::from(duration * result.s_stop))
    }

    /// Executes a head command.
    pub fn head(&mut self, cmd: &HeadCommand) -> CommandResult {
        self.tick();
        let l = self.limits;
        if let Err(e) = within(
            "head pan_rad",
            cmd.pan_rad,
            l.pan_rad[0],
            l.pan_rad[1],
            "rad",
        )
        .and(within(
            "head tilt_rad",
            cmd.tilt_rad,
            l.tilt_rad[0],
            l.tilt_rad[1],
            "rad",
        )) {
            return self.refuse(e);
        }
        let (pan0, tilt0) = (
            self.world.robot.head_pan_rad,
            self.world.robot.head_tilt_rad,
        );
        let d = (cmd.pan_rad as f32 - pan0)
            .abs()
            .max((cmd.tilt_rad as f32 - tilt0).abs());
        let duration = d / l.head_radps;
        let fraction = self.run_fraction(duration);
        let error1 = self
            .settings
            .execution_error()
            .draw_head(&mut self.execution_rng);
        let r = &mut self.world.robot;
        r.head_pan_rad = lerp(pan0, cmd.pan_rad as f32, fraction);
        r.head_tilt_rad = lerp(tilt0, cmd.tilt_rad as f32, fraction);
        let error0 = r.head_error_rad;
        r.head_error_rad = [
            lerp(error0[0], error1[0], fraction),
            lerp(error0[1], error1[1], fraction),
        ];
        let outcome = self.part_outcome(CommandOutcome::Reached, fraction);
        self.finish(outcome, f64::from(duration * fraction))
    }

    /// Sets an arm's compliant axes; making it stiff again clears the displacement.
    pub fn compliance(&mut self, cmd: &ComplianceCommand) -> CommandResult {
        self.tick();
        let a = self.world.robot.arm_mut(cmd.arm);
        a.compliant = cmd.axes;
        for k in 0..3 {
            if !cmd.axes[k] {
                a.displacement_m[k] = 0.0;
            }
        }
        let fraction = self.run_fraction(COMPLIANCE_SWITCH_S);
        let outcome = self.part_outcome(CommandOutcome::Reached, fraction);
        self.finish(outcome, f64::from(COMPLIANCE_SWITCH_S * fraction))
    }

    /// Stops every motion. A command in progress is stopped by the service before this runs
    /// (in instant mode nothing is ever in progress): the reply is the state it stands in.
    pub fn stop(&mut self, _cmd: &StopCommand) -> CommandResult {
        self.tick();
        self.finish(CommandOutcome::Reached, 0.0)
    }
}
