//! The clauses only a driver whose commands take their duration in wall time shows (D14–D18):
//! `cmd/stop` and a newer command preempt a running one, the state rate while moving, and the
//! watchdog on the executive's heartbeat and liveliness token.

use std::time::{Duration, Instant};

use interfaces::{
    Arm, CommandOutcome, CommandResult, HeadCommand, MIN_MOVING_STATE_RATE_HZ, Pose, StopCause,
    StopCommand, topics,
};

use super::clauses::Checked;
use super::motion_checks::{arm_to, moved_by, raised, rate_hz};
use super::probe::{Probe, Replied};

/// How far and how fast the slow arm move goes: 0.15 m at 0.05 m/s, three seconds.
const SLOW_MOVE_M: f64 = 0.15;
const SLOW_SPEED_MPS: f64 = 0.05;
/// How long the slow move runs before driver-check interrupts it.
const INTERRUPT_AFTER: Duration = Duration::from_millis(600);
/// How soon after `cmd/stop` the running command must have replied `stopped`.
pub const STOP_WITHIN: Duration = Duration::from_millis(100);
/// A moving state rate this far below [`MIN_MOVING_STATE_RATE_HZ`] is still taken as it
/// (network jitter on one measurement).
const RATE_TOLERANCE: f64 = 0.9;
/// How long the robot must stand still after a stop.
const STILL_FOR: Duration = Duration::from_millis(300);

/// The timing bounds of one check run.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// The driver's watchdog timeout.
    pub watchdog: Duration,
    /// Added to every bound for the network and a loaded machine.
    pub slack: Duration,
}

/// A slow move of the right gripper that the driver accepts: up, or down when up is refused.
struct SlowMove {
    start: Pose,
    target: Pose,
}

impl SlowMove {
    fn command(&self) -> interfaces::ArmCommand {
        arm_to(Arm::Right, self.target, SLOW_SPEED_MPS, vec![])
    }

    /// The gripper stopped part-way: at least 5 mm from both ends of the line.
    fn part_way(&self, result: &CommandResult) -> Result<f64, String> {
        let z = result.state.right.ee_pose.position[2];
        let (z0, z1) = (self.start.position[2], self.target.position[2]);
        let (lo, hi) = (z0.min(z1), z0.max(z1));
        if z > lo + 0.005 && z < hi - 0.005 {
            Ok((z - z0).abs())
        } else {
            Err(format!(
                "the reply's state puts the gripper at z = {z:.4} m, not part-way from {z0:.4} to {z1:.4} m"
            ))
        }
    }
}

/// Finds the slow move from where the right gripper stands.
async fn slow_move(probe: &Probe) -> Result<SlowMove, String> {
    let start = probe.state().await?.right.ee_pose;
    Ok(SlowMove {
        start,
        target: raised(start, SLOW_MOVE_M),
    })
}

/// Starts the slow move and lets it run for [`INTERRUPT_AFTER`]; `Err` when it has already
/// ended (a driver that completes commands at once).
async fn start_slow_move(
    probe: &Probe,
    slow: &SlowMove,
) -> Result<tokio::task::JoinHandle<Replied>, String> {
    let sent = Instant::now();
    let running = probe.command_in_background(topics::ARM_COMMAND, slow.command());
    tokio::time::sleep(INTERRUPT_AFTER).await;
    if running.is_finished() {
        let (result, at) = running
            .await
            .map_err(|e| format!("the command task failed: {e}"))?;
        let outcome = match result {
            Ok(r) => r.outcome.to_string(),
            Err(e) => e,
        };
        return Err(format!(
            "a {:.0} s arm move ({SLOW_MOVE_M} m at {SLOW_SPEED_MPS} m/s) ended after {:.3} s ({outcome}): \
             the driver does not run commands in wall time (with --instant these clauses are not checked)",
            SLOW_MOVE_M / SLOW_SPEED_MPS,
            at.duration_since(sent).as_secs_f64()
        ));
    }
    Ok(running)
}

/// The reply of a command started in the background.
async fn reply_of(
    running: tokio::task::JoinHandle<Replied>,
) -> Result<(CommandResult, Instant), String> {
    let (result, at) = running
        .await
        .map_err(|e| format!("the command task failed: {e}"))?;
    Ok((result?, at))
}

/// The reply must be `stopped` by `cause`.
fn stopped_by(result: &CommandResult, cause: StopCause) -> Result<(), String> {
    match &result.outcome {
        CommandOutcome::Stopped { by } if *by == cause => Ok(()),
        other => Err(format!(
            "the running command replied `{other}`; expected stopped by {cause}"
        )),
    }
}

/// D14 and D16: a slow arm move, `cmd/stop` after 0.6 s; and the state rate while it moved.
pub async fn stop_preempts(probe: &Probe, timing: Timing) -> (Checked, Checked) {
    let log = match probe.states().await {
        Ok(log) => log,
        Err(e) => return (Err(e.clone()), Err(e)),
    };
    let slow = match slow_move(probe).await {
        Ok(s) => s,
        Err(e) => return (Err(e.clone()), Err(e)),
    };
    let moving_from = Instant::now();
    let running = match start_slow_move(probe, &slow).await {
        Ok(r) => r,
        Err(e) => return (Err(e.clone()), Err(e)),
    };
    let stop_sent = Instant::now();
    let rate = moving_rate(&log.between(moving_from, stop_sent), &slow);
    let stop = probe.command(topics::STOP_COMMAND, &StopCommand {}).await;
    let stopped = async {
        let (moving, moving_at) = reply_of(running).await?;
        stopped_by(&moving, StopCause::StopCommand)?;
        let stop = stop.map_err(|e| format!("cmd/stop: {e}"))?;
        if !stop.outcome.is_reached() {
            return Err(format!(
                "cmd/stop replied `{}`; expected reached",
                stop.outcome
            ));
        }
        // Both replies arrive within a few milliseconds; which task of this process wakes
        // first says nothing about the driver. What the order guarantees does: when the stop
        // replies, the robot stands where the stopped command ended.
        let apart = moved_by(&moving.state, &stop.state);
        if apart > 1e-3 {
            return Err(format!(
                "cmd/stop replied with the robot {apart:.4} m or rad from where the stopped command ended: \
                 the stop replies once nothing moves"
            ));
        }
        let latency = moving_at.saturating_duration_since(stop_sent);
        if latency > STOP_WITHIN + timing.slack {
            return Err(format!(
                "the stopped reply came {:.0} ms after cmd/stop was sent, later than {} ms + slack {} ms",
                latency.as_secs_f64() * 1e3,
                STOP_WITHIN.as_millis(),
                timing.slack.as_millis()
            ));
        }
        let travelled = slow.part_way(&moving)?;
        tokio::time::sleep(STILL_FOR).await;
        let after = probe.state().await?;
        let drift = moved_by(&moving.state, &after);
        if drift > 1e-3 {
            return Err(format!(
                "the robot moved {drift:.4} m or rad in the {} ms after the stop",
                STILL_FOR.as_millis()
            ));
        }
        Ok(format!(
            "stopped by cmd/stop {:.0} ms after it was sent (bound {} ms), {travelled:.3} m along the line, then still",
            latency.as_secs_f64() * 1e3,
            STOP_WITHIN.as_millis()
        ))
    };
    (stopped.await, rate)
}

/// D16 from the states published while the slow move ran.
fn moving_rate(states: &[(Instant, interfaces::RobotState)], slow: &SlowMove) -> Checked {
    let rate = rate_hz(states);
    let z0 = slow.start.position[2];
    let mut heights: Vec<f64> = states
        .iter()
        .map(|(_, s)| s.right.ee_pose.position[2])
        .filter(|z| (z - z0).abs() > 1e-4)
        .collect();
    heights.dedup_by(|a, b| (*a - *b).abs() < 1e-5);
    if rate < MIN_MOVING_STATE_RATE_HZ * RATE_TOLERANCE {
        return Err(format!(
            "{rate:.1} Hz while the arm moved ({} states), below {MIN_MOVING_STATE_RATE_HZ} Hz",
            states.len()
        ));
    }
    if heights.len() < 3 {
        return Err(format!(
            "{} states while the arm moved, {} of them with the gripper part-way: the state does not follow the motion",
            states.len(),
            heights.len()
        ));
    }
    Ok(format!(
        "{rate:.1} Hz while the arm moved, {} distinct heights part-way",
        heights.len()
    ))
}

/// D15: a slow arm move, then a head command after 0.6 s.
pub async fn newer_command_preempts(probe: &Probe) -> Checked {
    let slow = slow_move(probe).await?;
    let running = start_slow_move(probe, &slow).await?;
    let head = probe.state().await?.head_pan_rad;
    let pan = if head.abs() > 0.1 { 0.0 } else { 0.2 };
    let newer = probe
        .command(
            topics::HEAD_COMMAND,
            &HeadCommand {
                pan_rad: pan,
                tilt_rad: probe.state().await?.head_tilt_rad,
            },
        )
        .await;
    let newer_at = Instant::now();
    let (moving, moving_at) = reply_of(running).await?;
    stopped_by(&moving, StopCause::NewerCommand)?;
    let travelled = slow.part_way(&moving)?;
    let newer = newer.map_err(|e| format!("the newer cmd/head: {e}"))?;
    if !newer.outcome.is_reached() {
        return Err(format!(
            "the newer cmd/head replied `{}`; expected reached",
            newer.outcome
        ));
    }
    if moving_at > newer_at {
        return Err("the newer command replied before the one it preempted".to_owned());
    }
    if (newer.state.head_pan_rad - pan).abs() > 0.01 {
        return Err(format!(
            "the newer cmd/head ended at pan {:.4} rad, not {pan} rad",
            newer.state.head_pan_rad
        ));
    }
    Ok(format!(
        "the arm move stopped by the newer cmd/head {travelled:.3} m along the line; the head then reached its target"
    ))
}

/// D17: heartbeats while a slow arm move runs, then none: the watchdog stops it.
pub async fn watchdog_heartbeat(probe: &Probe, timing: Timing) -> Checked {
    let heartbeat = probe.heartbeat();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let slow = slow_move(probe).await?;
    let running = start_slow_move(probe, &slow).await?;
    let last = heartbeat
        .stop()
        .await
        .ok_or("no heartbeat could be published")?;
    let (moving, at) = reply_of(running).await?;
    stopped_by(&moving, StopCause::HeartbeatLost)?;
    let travelled = slow.part_way(&moving)?;
    within_watchdog(
        at.saturating_duration_since(last),
        timing,
        "the last heartbeat",
    )
    .map(|d| format!("{d}; {travelled:.3} m along the line"))
}

/// D18: the executive's liveliness token ends (heartbeats go on) while a slow move runs.
pub async fn watchdog_liveliness(probe: &Probe, timing: Timing) -> Checked {
    let key = probe.keys.executive_alive();
    let token = probe
        .session
        .liveliness()
        .declare_token(key.clone())
        .await
        .map_err(|e| format!("cannot declare a liveliness token on `{key}`: {e}"))?;
    let heartbeat = probe.heartbeat();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let checked = async {
        let slow = slow_move(probe).await?;
        let running = start_slow_move(probe, &slow).await?;
        let ended = Instant::now();
        token
            .undeclare()
            .await
            .map_err(|e| format!("cannot end the liveliness token on `{key}`: {e}"))?;
        let (moving, at) = reply_of(running).await?;
        stopped_by(&moving, StopCause::ExecutiveGone)?;
        let travelled = slow.part_way(&moving)?;
        within_watchdog(
            at.saturating_duration_since(ended),
            timing,
            "the token's end",
        )
        .map(|d| format!("{d}; {travelled:.3} m along the line"))
    };
    let result = checked.await;
    let _ = heartbeat.stop().await;
    result
}

/// The stop came within the watchdog timeout (plus the slack).
fn within_watchdog(latency: Duration, timing: Timing, since: &str) -> Checked {
    let bound = timing.watchdog + timing.slack;
    let ms = latency.as_secs_f64() * 1e3;
    if latency <= bound {
        Ok(format!(
            "stopped {ms:.0} ms after {since} (watchdog {} ms + slack {} ms)",
            timing.watchdog.as_millis(),
            timing.slack.as_millis()
        ))
    } else {
        Err(format!(
            "stopped {ms:.0} ms after {since}, later than the watchdog {} ms + slack {} ms",
            timing.watchdog.as_millis(),
            timing.slack.as_millis()
        ))
    }
}

/// Puts the right gripper back at `pose` after the preemption clauses.
pub async fn restore_arm(probe: &Probe, pose: Pose) -> Result<(), String> {
    let r = probe
        .command(topics::ARM_COMMAND, &arm_to(Arm::Right, pose, 0.2, vec![]))
        .await?;
    if r.outcome.is_reached() {
        Ok(())
    } else {
        Err(format!("putting the right arm back: {}", r.outcome))
    }
}
