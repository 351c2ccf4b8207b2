//! `cmd/gripper` (open to a width, or close until contact) and `cmd/pour`.

use interfaces::{CommandOutcome, CommandResult, GripperAction, GripperCommand, PourCommand};

use super::path::lerp;
use crate::physics::{grasp, pour, release};
use crate::robot::limits::within;
use crate::simulation::Simulation;
use crate::world::BodyState;

impl Simulation {
    /// Executes a gripper command.
    pub fn gripper(&mut self, cmd: &GripperCommand) -> CommandResult {
        self.tick();
        let arm = cmd.arm;
        let max = self.world.geometry.gripper.max_opening_m as f32;
        let speed = self.limits.gripper_speed_mps;
        let before = self.world.robot.arm(arm).width_m;
        match cmd.action {
            GripperAction::Open { width_m } => {
                if let Err(e) = within("gripper width_m", width_m, 0.0, max, "m") {
                    return self.refuse(e);
                }
                release::release(&mut self.world, arm, &self.contact);
                let duration = (width_m as f32 - before).abs() / speed;
                let fraction = self.run_fraction(duration);
                self.world.robot.arm_mut(arm).width_m = lerp(before, width_m as f32, fraction);
                let outcome = self.part_outcome(CommandOutcome::Reached, fraction);
                self.finish(outcome, f64::from(duration * fraction))
            }
            GripperAction::Close => {
                if self.world.robot.arm(arm).held.is_some() {
                    return self.finish(CommandOutcome::Reached, 0.0);
                }
                let closed = grasp::close(&self.world, arm, &self.contact, &self.limits);
                let duration = (before - closed.width_m).abs() / speed;
                let fraction = self.run_fraction(duration);
                if fraction < 1.0 {
                    // Stopped before the fingers met the object or each other: nothing held.
                    self.world.robot.arm_mut(arm).width_m = lerp(before, closed.width_m, fraction);
                    let outcome = self.part_outcome(CommandOutcome::Reached, fraction);
                    return self.finish(outcome, f64::from(duration * fraction));
                }
                self.world.robot.arm_mut(arm).width_m = closed.width_m;
                if let Some(mut held) = closed.held {
                    let id = held.body;
                    let grasp_pose = self.world.robot.t_map_grasp(arm);
                    self.world.bodies[id].state = BodyState::HeldByRobot(arm);
                    self.world.bodies[id].pose = grasp_pose * held.t_grasp_body;
                    held.contents = self
                        .contents_of(id)
                        .into_iter()
                        .map(|c| (c, grasp_pose.inv_mul(&self.world.bodies[c].pose)))
                        .collect();
                    for (c, _) in &held.contents {
                        self.world.bodies[*c].state = BodyState::HeldByRobot(arm);
                    }
                    let name = self.world.bodies[id].name.clone();
                    self.world.event(
                        "grasped",
                        &name,
                        format!("{arm} gripper, {:.3} m wide", closed.width_m),
                    );
                    self.world.robot.arm_mut(arm).held = Some(held);
                } else if let Some(miss) = closed.miss {
                    tracing::debug!(%arm, %miss, "grasp missed");
                    if let Some(c) = closed.collision {
                        let name = self.world.bodies[c.body].name.clone();
                        self.world.event(
                            "collision",
                            &name,
                            format!("{arm} gripper's {} closing: {miss}", c.finger.as_str()),
                        );
                    }
                }
                self.finish(CommandOutcome::Reached, f64::from(duration))
            }
        }
    }

    /// Bodies resting inside container `id`.
    fn contents_of(&self, id: usize) -> Vec<usize> {
        (0..self.world.bodies.len())
            .filter(|b| *b != id && self.world.container_of(*b) == Some(id))
            .collect()
    }

    /// Executes a pour: tilt the held container, hold, turn it back.
    pub fn pour(&mut self, cmd: &PourCommand) -> CommandResult {
        self.tick();
        let l = self.limits;
        if let Err(e) = within(
            "pour tilt_rad",
            cmd.tilt_rad,
            -l.pour_tilt_rad,
            l.pour_tilt_rad,
            "rad",
        ) {
            return self.refuse(e);
        }
        let holds_container = self
            .world
            .robot
            .arm(cmd.arm)
            .held
            .as_ref()
            .is_some_and(|h| self.world.bodies[h.body].opening().is_some());
        if !holds_container {
            return self.refuse(format!("pour needs a container in the {} gripper", cmd.arm));
        }
        let tilt_s = cmd.tilt_rad.abs() as f32 / l.wrist_radps;
        let duration = 2.0 * tilt_s + l.pour_hold_s;
        let fraction = self.run_fraction(duration);
        if fraction * duration < tilt_s {
            // Stopped before the container was fully tilted: nothing ran out; the wrist turns
            // back (the simulated hand keeps no tilt).
            let outcome = self.part_outcome(CommandOutcome::Reached, fraction);
            return self.finish(outcome, f64::from(duration * fraction));
        }
        if let Some(out) = pour::pour(&mut self.world, cmd.arm, cmd.tilt_rad as f32) {
            tracing::debug!(
                poured = out.poured.len(),
                tilt_deg = out.tilt_from_vertical_rad.to_degrees(),
                "pour"
            );
        }
        let outcome = self.part_outcome(CommandOutcome::Reached, fraction);
        self.finish(outcome, f64::from(duration * fraction))
    }
}
