//! `mantis exec` against hostile or broken peers (issue 19): robot states with forged stamps
//! published over Zenoh into a running exec are dropped (counted, logged) while the tree runs
//! on; and a router frozen before the end does not cost the tree's outcome: it is printed and
//! the exit code is the tree's, the teardown only warns.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/collected.rs"]
mod collected;

use std::time::{Duration, Instant};

use collected::{Mantis, free_endpoint, root};
use interfaces::{Keys, RobotState, ZenohOptions, codec};

/// Longest a process may take to come up.
const START: Duration = Duration::from_secs(30);

fn client_config() -> String {
    root()
        .join("config/zenoh/client.json5")
        .display()
        .to_string()
}

/// Regression: a robot state with `stamp_s: 1e300` on `mantis/<robot>/robot/state` panicked
/// `mantis exec` (exit 101) in `Duration::from_secs_f64`, via `RobotClock::now`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn forged_robot_stamps_do_not_stop_a_running_exec() {
    let sim_at = free_endpoint();
    let forger_at = free_endpoint();
    let _sim = Mantis::start(&["sim", "scenarios/pick_and_place.toml", "--listen", &sim_at])
        .ready("mantis sim: serving", START);
    // The forger listens, and exec connects to it as to the sim (peers do not forward).
    let forger = ZenohOptions {
        listen: vec![forger_at.clone()],
        ..ZenohOptions::default()
    }
    .open()
    .await
    .unwrap();
    let publisher = forger
        .declare_publisher(Keys::new("cosero").unwrap().robot_state())
        .await
        .unwrap();
    let mut exec = Mantis::start(&[
        "exec",
        "tests/trees/long_run.xml",
        "--clock",
        "robot",
        "--connect",
        &sim_at,
        "--connect",
        &forger_at,
    ]);
    // The tree sleeps 10 × 300 ms of robot time; forge states all through it.
    let until = Instant::now() + Duration::from_secs(3);
    let mut sent = 0;
    while Instant::now() < until && exec.child.try_wait().unwrap().is_none() {
        for stamp_s in [1e300, f64::INFINITY, f64::NAN, -1.0, 1e12] {
            let forged = RobotState {
                stamp_s,
                ..RobotState::default()
            };
            publisher
                .put(codec::encode(&forged).unwrap())
                .await
                .unwrap();
            sent += 1;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let status = exec.wait(Duration::from_secs(60));
    let (stdout, stderr) = (exec.stdout(), exec.stderr());
    assert!(sent > 50, "{sent}");
    assert_eq!(
        status.code(),
        Some(0),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );
    assert!(stdout.starts_with("SUCCESS"), "{stdout}");
    assert!(
        stderr.contains("robot state with an implausible stamp dropped"),
        "the forged states did not reach exec: {stderr}"
    );
}

/// Regression: with the router (inside `mantis sim`) frozen, `mantis exec` exited 2 after
/// 20 s with no outcome printed: `session.close()` failing replaced the tree's result. The
/// close fails when the frozen router's socket is full, so the tree sends more monitoring
/// traffic than the socket buffers hold, to a subscriber behind the router.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_frozen_router_does_not_cost_the_outcome() {
    let router_at = free_endpoint();
    let router_config = root()
        .join("config/zenoh/router.json5")
        .display()
        .to_string();
    let sim = Mantis::start(&[
        "sim",
        "scenarios/pick_and_place.toml",
        "--zenoh-config",
        &router_config,
        "--listen",
        &router_at,
    ])
    .ready("mantis sim: serving", START);
    let watcher = ZenohOptions {
        connect: vec![router_at.clone()],
        config_file: Some(root().join("config/zenoh/client.json5")),
        ..ZenohOptions::default()
    }
    .open()
    .await
    .unwrap();
    // Every executive key, so that the blackboard writes travel to the router.
    let transitions = watcher
        .declare_subscriber("mantis/cosero/executive/**")
        .await
        .unwrap();
    let mut exec = Mantis::start(&[
        "exec",
        "tests/trees/heavy_monitoring.xml",
        "--clock",
        "wall",
        "--zenoh-config",
        &client_config(),
        "--connect",
        &router_at,
    ]);
    // Freeze the router once the tree is seen running, before it starts writing (after 1 s).
    tokio::time::timeout(START, transitions.recv_async())
        .await
        .expect("no transition from exec")
        .unwrap();
    sim.signal("STOP");
    let started = Instant::now();
    let status = exec.wait(Duration::from_secs(60));
    let waited = started.elapsed();
    sim.signal("CONT");
    let (stdout, stderr) = (exec.stdout(), exec.stderr());
    assert_eq!(
        status.code(),
        Some(0),
        "stdout:\n{stdout}\nstderr:\n{stderr}"
    );
    assert!(stdout.starts_with("SUCCESS"), "{stdout}");
    // About 8 s of ticking and at most twice the 5 s teardown limit.
    assert!(waited < Duration::from_secs(45), "{waited:?}: {stderr}");
}
