//! The Python example driver (examples/python_driver/, eclipse-zenoh and cbor2, no mantis
//! code) serves the robot interface: `mantis driver-check` passes every clause against it, a
//! tree run by `mantis exec` moves its base and arms, and a tree whose Timeout halts a
//! running drive stops it part-way. With `--ignore-stop` (broken on purpose) driver-check
//! fails and names the clause. Needs the Python venv of .ci/run (or MANTIS_PYTHON).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use child::{free_port, python, root, run_bounded, tree};
use interfaces::{Keys, RobotState, ZenohOptions, call};

/// Longest a driver-check run or a tree may take.
const LIMIT: Duration = Duration::from_secs(180);
/// The drivers' watchdog timeout here, milliseconds: longer than the default 100 ms, so that a
/// heartbeat held up on a loaded 2-core CI machine does not stop a run; driver-check is told.
const WATCHDOG_MS: &str = "500";
/// driver-check's slack on its timing bounds here, milliseconds (150 by default).
const SLACK_MS: &str = "500";

/// The Python driver, listening on a free port; killed when dropped.
struct PythonDriver {
    child: Child,
    endpoint: String,
}

impl PythonDriver {
    fn start(robot: &str, extra: &[&str]) -> PythonDriver {
        let endpoint = format!("tcp/127.0.0.1:{}", free_port());
        let child = Command::new(python())
            .arg(root().join("examples/python_driver/driver.py"))
            .args([
                "--listen",
                &endpoint,
                "--robot",
                robot,
                "--watchdog-ms",
                WATCHDOG_MS,
            ])
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start the Python driver");
        PythonDriver { child, endpoint }
    }
}

impl Drop for PythonDriver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs `mantis ARGS` to its end (killed after `LIMIT`).
fn mantis(args: &[&str]) -> Output {
    run_bounded(args, LIMIT)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `mantis driver-check --json` against `driver`: the exit code and the verdicts by clause.
fn driver_check(driver: &PythonDriver, robot: &str) -> (Option<i32>, serde_json::Value, String) {
    let out = mantis(&[
        "driver-check",
        "--connect",
        &driver.endpoint,
        "--robot",
        robot,
        "--watchdog-ms",
        WATCHDOG_MS,
        "--slack-ms",
        SLACK_MS,
        "--json",
    ]);
    let stdout = text(&out.stdout);
    let json: serde_json::Value = serde_json::from_str(stdout.trim())
        .unwrap_or_else(|e| panic!("{e}: {stdout}\n{}", text(&out.stderr)));
    (out.status.code(), json, text(&out.stderr))
}

#[test]
fn driver_check_passes_every_clause_against_the_python_driver() {
    let driver = PythonDriver::start("pyrobot", &[]);
    let (code, json, stderr) = driver_check(&driver, "pyrobot");
    for clause in json["clauses"].as_array().unwrap() {
        eprintln!(
            "{} {} {}: {}",
            clause["verdict"].as_str().unwrap(),
            clause["id"].as_str().unwrap(),
            clause["title"].as_str().unwrap(),
            clause["detail"].as_str().unwrap()
        );
    }
    assert_eq!(code, Some(0), "{json:#}\n{stderr}");
    assert_eq!(json["failed"], 0, "{json:#}");
    assert_eq!(json["not_applicable"], 0, "{json:#}");
    assert!(json["passed"].as_u64().unwrap() >= 18, "{json:#}");
}

#[test]
fn driver_check_fails_a_driver_that_ignores_stop_and_names_the_clause() {
    let driver = PythonDriver::start("broken", &["--ignore-stop"]);
    let out = mantis(&[
        "driver-check",
        "--connect",
        &driver.endpoint,
        "--robot",
        "broken",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    let line = stdout
        .lines()
        .find(|l| l.starts_with("FAIL D14 "))
        .unwrap_or_else(|| panic!("no failed D14 line:\n{stdout}"));
    assert!(
        line.contains("cmd/stop preempts a running command"),
        "{line}"
    );
    assert!(
        stdout.lines().any(|l| l.starts_with("PASS D1 ")),
        "the rest of the driver is fine:\n{stdout}"
    );
    eprintln!("{line}");
}

/// The state of the driver, asked over a session of the test.
async fn state_of(session: &interfaces::zenoh::Session, keys: &Keys) -> RobotState {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        match call(
            session,
            &keys.robot_state_query(),
            &(),
            Duration::from_secs(2),
        )
        .await
        {
            Ok(state) => return state,
            Err(e) if Instant::now() > deadline => panic!("no state from the driver: {e}"),
            Err(_) => tokio::time::sleep(Duration::from_millis(100)).await,
        }
    }
}

#[test]
fn mantis_exec_moves_the_python_drivers_base_and_arms_and_a_halt_stops_a_drive() {
    let driver = PythonDriver::start("pytree", &[]);
    let keys = Keys::new("pytree").unwrap();
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let session = rt.block_on(
        ZenohOptions {
            connect: vec![driver.endpoint.clone()],
            ..ZenohOptions::default()
        }
        .open(),
    );
    let session = session.unwrap();
    let start = rt.block_on(state_of(&session, &keys));

    let out = mantis(&[
        "exec",
        "examples/python_driver/move_base_and_arm.xml",
        "--connect",
        &driver.endpoint,
        "--robot",
        "pytree",
    ]);
    let stdout = text(&out.stdout);
    assert!(
        out.status.success() && stdout.starts_with("SUCCESS"),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    let moved = rt.block_on(state_of(&session, &keys));
    let driven = (moved.t_map_base.x_m - start.t_map_base.x_m)
        .hypot(moved.t_map_base.y_m - start.t_map_base.y_m);
    assert!((driven - 0.3).abs() < 0.01, "drove {driven} m, not 0.3 m");
    assert!((moved.t_map_base.yaw_rad - start.t_map_base.yaw_rad - 0.5).abs() < 0.01);
    assert!((moved.torso_lift_m - 0.5).abs() < 0.01, "{moved:?}");
    assert!((moved.head_tilt_rad - 0.7).abs() < 0.01, "{moved:?}");
    let stderr = text(&out.stderr);
    assert!(
        !stderr.contains("perception") && !stderr.contains("planner"),
        "a tree that neither perceives nor plans waits for neither: {stderr}"
    );

    // A 5 m drive halted by a Timeout after 1 s of the robot's clock: the robot stops part-way.
    let out = mantis(&[
        "exec",
        &tree("halt_a_long_drive.xml"),
        "--connect",
        &driver.endpoint,
        "--robot",
        "pytree",
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    let halted = rt.block_on(state_of(&session, &keys));
    std::thread::sleep(Duration::from_millis(500));
    let later = rt.block_on(state_of(&session, &keys));
    let part_way = (halted.t_map_base.x_m - moved.t_map_base.x_m)
        .hypot(halted.t_map_base.y_m - moved.t_map_base.y_m);
    assert!(
        part_way > 0.1 && part_way < 2.0,
        "the halted 5 m drive went {part_way:.3} m (0.6 m/s for about 1 s)"
    );
    let drift = (later.t_map_base.x_m - halted.t_map_base.x_m)
        .hypot(later.t_map_base.y_m - halted.t_map_base.y_m);
    assert!(drift < 1e-6, "the base went on {drift} m after the halt");
    eprintln!("halted drive: {part_way:.3} m of 5 m; {stdout}");
    rt.block_on(async { session.close().await }).unwrap();
}
