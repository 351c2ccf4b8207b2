//! The robot's commands. Each checks its limits (refusing with the limit named before anything
//! moves), sweeps the motion through the world, advances the simulated clock by the motion's
//! duration at once and replies how it ended.

mod arm;
mod base;
mod gripper;
mod joints;
mod path;

use interfaces::{CommandOutcome, CommandResult};

use crate::physics::sweep::SweepOutcome;
use crate::physics::sweep::SweepStop;
use crate::simulation::Simulation;

impl Simulation {
    /// Ends a command: settles pushed bodies, records a collision, advances the clock by
    /// `duration_s`, lets people react and replies with the state.
    pub(crate) fn finish(&mut self, outcome: CommandOutcome, duration_s: f64) -> CommandResult {
        self.world.time_s = self.clock.advance(duration_s);
        self.tick();
        CommandResult {
            outcome,
            duration_s,
            state: self.state(),
        }
    }

    /// A refusal: nothing moved, no time passed.
    pub(crate) fn refuse(&mut self, limit: String) -> CommandResult {
        tracing::debug!(%limit, "command refused");
        self.finish(CommandOutcome::Refused { limit }, 0.0)
    }

    /// Turns a sweep's end into an outcome, settling pushes and recording collisions.
    pub(crate) fn sweep_outcome(&mut self, sweep: &SweepOutcome, command: &str) -> CommandOutcome {
        for push in &sweep.pushes {
            push.finish(&mut self.world);
        }
        match &sweep.stop {
            SweepStop::Completed => CommandOutcome::Reached,
            SweepStop::Guard { sensor, reading_m } => CommandOutcome::Guarded {
                sensor: *sensor,
                reading_m: f64::from(*reading_m),
            },
            SweepStop::Collided { body, piece } => {
                let with =
                    body.map_or_else(|| "floor".to_owned(), |b| self.world.bodies[b].name.clone());
                self.world
                    .event("collision", &with, format!("{piece} during {command}"));
                CommandOutcome::Collided {
                    with: format!("{with} (touched by the {piece})"),
                }
            }
        }
    }
}
