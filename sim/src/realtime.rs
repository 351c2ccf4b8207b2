//! Real-time execution of commands: a command runs over its duration ÷ the clock's speed in
//! wall time, the world shows the robot part-way along its path while it runs, and `cmd/stop`,
//! a newer command or the watchdog stop it where it is.
//!
//! A command is computed to its end when it arrives (as in instant mode, so an uninterrupted
//! command ends exactly as there); the world is put back to its start and, every
//! [`MOTION_TICK`], replaced by the command executed only up to the simulated time elapsed
//! ([`Simulation::stop_at`]). At the end the computed end is committed; a stop commits the
//! command executed up to the stop.

use std::time::{Duration, Instant};

use interfaces::{CommandResult, StopCause};
use rand_chacha::ChaCha8Rng;
use tokio::sync::oneshot;

use crate::simulation::Simulation;
use crate::world::World;

/// Interval between two updates of a running command: the world moves on, the state is
/// published (100 Hz, at least `MIN_MOVING_STATE_RATE_HZ`) and the watchdog is checked.
pub(crate) const MOTION_TICK: Duration = Duration::from_millis(10);

/// The shortest and longest watchdog timeout `mantis sim --watchdog-ms` accepts, milliseconds.
pub const WATCHDOG_RANGE_MS: (u64, u64) = (30, 10_000);

/// A command as a re-runnable function of the simulation.
pub(crate) type CommandFn = Box<dyn Fn(&mut Simulation) -> CommandResult + Send>;

/// The reply to a running command, and the acknowledgement that its caller took it.
pub(crate) type Reply = (CommandResult, oneshot::Sender<()>);

/// A command in progress in real time.
pub(crate) struct RunningCommand {
    world0: World,
    rng0: ChaCha8Rng,
    run: CommandFn,
    end_world: World,
    end_rng: ChaCha8Rng,
    result: CommandResult,
    started: Instant,
    reply: oneshot::Sender<Reply>,
}

/// What starting a command gave.
pub(crate) enum Started {
    /// It ended at once (refused, or nothing to move).
    Done(Box<CommandResult>),
    /// It runs; the reply comes on the receiver.
    Running(Box<RunningCommand>, oneshot::Receiver<Reply>),
}

impl RunningCommand {
    /// Starts `run` on `sim`: computes its end, puts the world back to the start.
    pub(crate) fn start(sim: &mut Simulation, run: CommandFn) -> Started {
        let world0 = sim.world.clone();
        let rng0 = sim.localisation_rng.clone();
        let result = run(sim);
        if result.duration_s <= 0.0 {
            return Started::Done(Box::new(result));
        }
        let end_world = std::mem::replace(&mut sim.world, world0.clone());
        let end_rng = std::mem::replace(&mut sim.localisation_rng, rng0.clone());
        sim.tick();
        let (reply, receiver) = oneshot::channel();
        let running = RunningCommand {
            world0,
            rng0,
            run,
            end_world,
            end_rng,
            result,
            started: Instant::now(),
            reply,
        };
        Started::Running(Box::new(running), receiver)
    }

    /// Simulated seconds since the start at `speed`.
    fn elapsed_s(&self, speed: f64) -> f64 {
        self.started.elapsed().as_secs_f64() * speed
    }

    /// True when the command's duration has passed at `speed`.
    pub(crate) fn is_due(&self, speed: f64) -> bool {
        self.elapsed_s(speed) >= self.result.duration_s
    }

    /// Puts the robot where the command has brought it by now.
    pub(crate) fn show_progress(&self, sim: &mut Simulation, speed: f64) {
        self.run_until(sim, self.elapsed_s(speed), StopCause::NewerCommand);
    }

    /// The command executed from its start up to `elapsed_s`.
    fn run_until(&self, sim: &mut Simulation, elapsed_s: f64, by: StopCause) -> CommandResult {
        sim.world = self.world0.clone();
        sim.localisation_rng = self.rng0.clone();
        sim.stop_at = Some((elapsed_s, by));
        let result = (self.run)(sim);
        sim.stop_at = None;
        result
    }

    /// Commits the command's end and replies; the receiver says when the caller took the reply.
    pub(crate) fn complete(self, sim: &mut Simulation) -> oneshot::Receiver<()> {
        sim.world = self.end_world;
        sim.localisation_rng = self.end_rng;
        sim.tick();
        let mut result = self.result;
        result.state = sim.state();
        send(self.reply, result)
    }

    /// Stops the command where it is now (`by` says why) and replies `Stopped` with the state
    /// it reached; the receiver says when the caller took the reply.
    pub(crate) fn stop(
        self,
        sim: &mut Simulation,
        speed: f64,
        by: StopCause,
    ) -> oneshot::Receiver<()> {
        let elapsed_s = self.elapsed_s(speed).min(self.result.duration_s);
        let result = self.run_until(sim, elapsed_s, by);
        tracing::debug!(%by, outcome = %result.outcome, moved_s = result.duration_s, "command stopped");
        send(self.reply, result)
    }
}

fn send(reply: oneshot::Sender<Reply>, result: CommandResult) -> oneshot::Receiver<()> {
    let (ack, taken) = oneshot::channel();
    // A caller that went away (its query dropped) takes nothing; the ack then fails at once.
    let _ = reply.send((result, ack));
    taken
}

/// The driver's watchdog (`interfaces::Heartbeat`): armed by a heartbeat, tripped by the end
/// of the executive's liveliness token or by heartbeats missing for the timeout.
#[derive(Debug, Clone)]
pub(crate) struct Watchdog {
    timeout: Duration,
    last_beat: Option<Instant>,
    token_gone: bool,
}

impl Watchdog {
    /// A disarmed watchdog with `timeout`.
    pub(crate) fn new(timeout: Duration) -> Self {
        Watchdog {
            timeout,
            last_beat: None,
            token_gone: false,
        }
    }

    /// A heartbeat arrived: armed, or kept armed. A token that ended stays ended until the
    /// watchdog trips: heartbeats that go on (another process, a beat already on its way) do
    /// not undo the executive's end.
    pub(crate) fn beat(&mut self) {
        self.last_beat = Some(Instant::now());
    }

    /// The executive's liveliness token ended.
    pub(crate) fn token_ended(&mut self) {
        if self.last_beat.is_some() {
            self.token_gone = true;
        }
    }

    /// Why the watchdog trips now, if it does (then it disarms). It trips `margin` before the
    /// timeout passes, so that a check every `margin` stops the robot within the timeout.
    pub(crate) fn trip(&mut self, margin: Duration) -> Option<StopCause> {
        let last = self.last_beat?;
        let cause = if self.token_gone {
            StopCause::ExecutiveGone
        } else if last.elapsed() + margin >= self.timeout {
            StopCause::HeartbeatLost
        } else {
            return None;
        };
        self.last_beat = None;
        self.token_gone = false;
        Some(cause)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn the_watchdog_arms_with_a_heartbeat_and_trips_once() {
        let mut w = Watchdog::new(Duration::from_millis(40));
        w.token_ended();
        assert_eq!(w.trip(Duration::ZERO), None, "disarmed: nothing trips it");
        w.beat();
        assert_eq!(w.trip(Duration::ZERO), None);
        std::thread::sleep(Duration::from_millis(50));
        assert_eq!(w.trip(Duration::ZERO), Some(StopCause::HeartbeatLost));
        assert_eq!(w.trip(Duration::ZERO), None, "disarmed after tripping");
        w.beat();
        w.token_ended();
        assert_eq!(w.trip(Duration::ZERO), Some(StopCause::ExecutiveGone));
    }

    #[test]
    fn a_heartbeat_after_the_token_ended_does_not_undo_it() {
        let mut w = Watchdog::new(Duration::from_secs(60));
        w.beat();
        w.token_ended();
        w.beat();
        assert_eq!(w.trip(Duration::ZERO), Some(StopCause::ExecutiveGone));
        w.beat();
        assert_eq!(
            w.trip(Duration::ZERO),
            None,
            "re-armed, the token's end already acted on"
        );
    }
}
