//! The robot's commands. Each checks its limits (refusing with the limit named before anything
//! moves), sweeps the motion through the world, advances the simulated clock by the motion's
//! duration at once (in real-time mode the clock runs on by itself) and replies how it ended.
//!
//! A command executed with a stop set ([`Simulation::stop_at`]) moves only for the simulated
//! seconds the stop allows and then replies `Stopped` with the state it reached: the service
//! executes a command that way when `cmd/stop`, a newer command or the watchdog interrupts
//! it, and to show the robot part-way while a command runs in real time.

mod arm;
mod base;
mod gripper;
mod joints;
mod path;

use interfaces::{CommandOutcome, CommandResult};

use crate::physics::sweep::{Motion, SweepOutcome, SweepStop, sweep};
use crate::simulation::Simulation;

impl Simulation {
    /// The fraction of a motion of `duration_s` that runs before the stop, if one is set;
    /// 1 without a stop or when the motion ends before it.
    pub(crate) fn run_fraction(&self, duration_s: f32) -> f32 {
        match self.stop_at {
            Some((limit_s, _)) if f64::from(duration_s) > limit_s => {
                (limit_s / f64::from(duration_s)).clamp(0.0, 1.0) as f32
            }
            _ => 1.0,
        }
    }

    /// `outcome`, or `Stopped` when the motion ran only `fraction < 1` of its way and reached
    /// the end of that part.
    pub(crate) fn part_outcome(&self, outcome: CommandOutcome, fraction: f32) -> CommandOutcome {
        match self.stop_at {
            Some((_, by)) if fraction < 1.0 && outcome.is_reached() => {
                CommandOutcome::Stopped { by }
            }
            _ => outcome,
        }
    }

    /// Sweeps the first `fraction` of `motion`; the outcome's `s_stop` is along the whole
    /// motion.
    pub(crate) fn sweep_part(&mut self, motion: &Motion<'_>, fraction: f32) -> SweepOutcome {
        if fraction >= 1.0 {
            return sweep(
                &mut self.world,
                motion,
                &self.contact,
                self.limits.ir_range_m,
            );
        }
        let at = |s: f32| (motion.at)(s * fraction);
        let part = Motion {
            at: &at,
            travel_m: motion.travel_m * fraction,
            guards: motion.guards,
            ir_sample_m: motion.ir_sample_m,
        };
        let mut result = sweep(
            &mut self.world,
            &part,
            &self.contact,
            self.limits.ir_range_m,
        );
        result.s_stop *= fraction;
        result
    }

    /// Ends a command: settles pushed bodies, records a collision, advances the clock by
    /// `duration_s`, lets people react and replies with the state.
    pub(crate) fn finish(&mut self, outcome: CommandOutcome, duration_s: f64) -> CommandResult {
        if !self.realtime {
            self.world.time_s = self.clock.advance(duration_s);
        }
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
