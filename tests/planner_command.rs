//! `mantis planner` as its own process: it answers grasp requests over TCP on loopback, stops
//! cleanly on Ctrl-C (SIGINT), and refuses a bad geometry file naming its line and column.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use interfaces::service::is_alive;
use interfaces::{Arm, GraspKind, GraspPlan, GraspRequest, Keys, PointSet, ZenohOptions, call};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Waits at most `limit` for the child to exit; kills it (by its id) and fails if it does not.
fn wait_bounded(child: &mut Child, limit: Duration) -> ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("mantis planner did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Top and front of a 6 × 6 × 12 cm box in front of the right arm on a 0.75 m table.
fn request() -> GraspRequest {
    let mut pts = Vec::new();
    for i in 0..=12 {
        for j in 0..=12 {
            let (u, v) = (i as f32 / 12.0, j as f32 / 12.0);
            pts.push([0.42 + 0.06 * u, -0.23 + 0.06 * v, 0.87]);
            pts.push([0.42, -0.23 + 0.06 * u, 0.75 + 0.12 * v]);
        }
    }
    GraspRequest {
        object: PointSet::from_points(&pts),
        obstacles: PointSet::default(),
        support_height_m: 0.75,
        geometry: None,
        kinds: vec![],
        arms: vec![Arm::Right],
        with_candidates: false,
    }
}

#[test]
fn planner_process_answers_over_zenoh_and_stops_on_sigint() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut child = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["planner", "--listen", &endpoint, "--robot", "e2e"])
        .stdin(Stdio::null())
        .spawn()
        .unwrap();
    let key = Keys::new("e2e").unwrap().planner_grasp();
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let answer = runtime.block_on(async {
        let options = ZenohOptions {
            connect: vec![endpoint.clone()],
            ..Default::default()
        };
        let session = options.open().await.map_err(|e| e.to_string())?;
        let deadline = Instant::now() + Duration::from_secs(20);
        while !is_alive(&session, &key, Duration::from_millis(500)).await {
            if Instant::now() > deadline {
                return Err(format!("no liveliness token on {key} within 20 s"));
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let plan: Result<GraspPlan, _> =
            call(&session, &key, &request(), Duration::from_secs(5)).await;
        let _ = session.close().await;
        plan.map_err(|e| e.to_string())
    });
    let interrupted = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(interrupted.success());
    let status = wait_bounded(&mut child, Duration::from_secs(10));
    let plan = answer.unwrap();
    assert_eq!(plan.chosen.unwrap().kind, GraspKind::Side);
    assert!(status.success(), "exit status {status}");
}

#[test]
fn bad_geometry_file_is_named_with_line_and_column() {
    let path = std::env::temp_dir().join(format!(
        "mantis-planner-geometry-{}.json",
        std::process::id()
    ));
    std::fs::write(&path, "{\n  \"right\": 3\n}\n").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["planner", "--geometry"])
        .arg(&path)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = wait_bounded(&mut child, Duration::from_secs(10));
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(status.code(), Some(2), "{stderr}");
    let expected = format!("{}:2:", path.display());
    assert!(stderr.contains(&expected), "{stderr}");
}
