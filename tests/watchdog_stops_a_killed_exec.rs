//! The driver's watchdog across processes: `mantis sim --realtime` serves the robot,
//! `mantis exec` turns the base (3 s), the test kills `mantis exec` with SIGKILL mid-motion
//! (its liveliness token ends) or freezes it with SIGSTOP (its connection stays, its
//! heartbeats stop) and measures, from the signal, when the published state shows the base at
//! rest where it stays: well before the turn would have ended, within a bound generous for a
//! loaded 2-core machine (the watchdog's timeout is 100 ms; the measured figures are printed).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;
#[path = "support/state_samples.rs"]
mod state_samples;

use std::time::{Duration, Instant};

use child::{Mantis, free_port, tree};
use interfaces::{Keys, RobotState, ZenohOptions, call};

/// Longest a part may take to come up or the base to start turning.
const START: Duration = Duration::from_secs(30);
/// The bound on kill-to-rest: the watchdog's 100 ms, plus room for a loaded machine.
const STOP_BOUND: Duration = Duration::from_millis(1000);

/// Turns the base with `mantis exec`, sends `signal` to it mid-turn, and checks that the base
/// came to rest part-way within [`STOP_BOUND`] of the signal.
async fn interrupt_a_turn(signal: &str, robot: &str) {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let _sim = Mantis::start(&[
        "sim",
        "scenarios/pick_and_place.toml",
        "--realtime",
        "--speed",
        "1",
        "--robot",
        robot,
        "--listen",
        &endpoint,
    ]);
    let keys = Keys::new(robot).unwrap();
    let options = ZenohOptions {
        connect: vec![endpoint.clone()],
        ..ZenohOptions::default()
    };
    let session = options.open().await.unwrap();
    let deadline = Instant::now() + START;
    let start: RobotState = loop {
        match call(
            &session,
            &keys.robot_state_query(),
            &(),
            Duration::from_secs(1),
        )
        .await
        {
            Ok(s) => break s,
            Err(e) => {
                assert!(Instant::now() < deadline, "the sim did not answer: {e}");
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        }
    };
    let yaw0 = start.t_map_base.yaw_rad;
    let (_states, samples) =
        state_samples::record(&session, keys.robot_state(), |s| s.t_map_base.yaw_rad).await;

    let exec = Mantis::start(&[
        "exec",
        &tree("watchdog_turn.xml"),
        "--robot",
        robot,
        "--connect",
        &endpoint,
        "--connect-timeout",
        "1",
    ]);
    let turned = |yaw: f64| interfaces::wrap_angle(yaw - yaw0).abs();
    let deadline = Instant::now() + START;
    while !samples
        .lock()
        .unwrap()
        .iter()
        .any(|(_, y)| turned(*y) > 0.3)
    {
        assert!(Instant::now() < deadline, "the base did not start turning");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let sent = std::process::Command::new("kill")
        .args([signal, &exec.child.id().to_string()])
        .status()
        .unwrap();
    let killed = Instant::now();
    assert!(sent.success(), "kill {signal} failed");
    tokio::time::sleep(Duration::from_millis(1500)).await;

    let rest = call::<(), RobotState>(&session, &keys.robot_state_query(), &(), START)
        .await
        .unwrap()
        .t_map_base
        .yaw_rad;
    let samples = samples.lock().unwrap();
    // The first state after the kill that shows the base where it rests from then on.
    let moving_after_kill = samples
        .iter()
        .filter(|(at, y)| *at > killed && (y - rest).abs() > 1e-9)
        .count();
    let at_rest = samples
        .iter()
        .rposition(|(_, y)| (y - rest).abs() > 1e-9)
        .map_or(0, |i| i + 1);
    let (rested, _) = samples
        .get(at_rest)
        .copied()
        .expect("no state after the base came to rest");
    let latency = rested.saturating_duration_since(killed);
    println!(
        "kill {signal} to rest: {:.0} ms ({moving_after_kill} moving states after it); turned {:.2} of 3.0 rad",
        latency.as_secs_f64() * 1e3,
        turned(rest)
    );
    // Dropping `exec` kills it (a stopped process too).
    drop(exec);
    assert!(
        turned(rest) < 2.5,
        "the base turned {:.2} rad after kill {signal}: the watchdog did not stop it",
        turned(rest)
    );
    assert!(
        latency < STOP_BOUND,
        "the base came to rest {latency:?} after kill {signal}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killing_exec_mid_motion_stops_the_robot_within_the_watchdog_time() {
    interrupt_a_turn("-KILL", "watchdog_kill").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_frozen_exec_stops_the_robot_when_its_heartbeats_stop() {
    interrupt_a_turn("-STOP", "watchdog_freeze").await;
}
