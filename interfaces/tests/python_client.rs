//! A Python client (eclipse-zenoh + cbor2) reads our messages: it queries a service and
//! subscribes to a published message. Needs the venv that `.ci/run` prepares (or
//! `MANTIS_PYTHON` pointing at a Python with tests/python/requirements.txt installed).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::time::Duration;

use interfaces::service::serve;
use interfaces::{
    CameraTrigger, DepthFrame, Intrinsics, Keys, Pose, RobotState, ZenohOptions, codec,
};

fn python() -> PathBuf {
    if let Ok(p) = std::env::var("MANTIS_PYTHON") {
        return PathBuf::from(p);
    }
    let home = std::env::var("HOME").unwrap_or_default();
    let venv = PathBuf::from(home).join(".cache/mantis/venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with eclipse-zenoh: run .ci/run once (it creates {}) or set MANTIS_PYTHON",
        venv.display()
    );
    venv
}

fn script() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/python/read_messages.py")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn python_reads_a_reply_and_a_publication() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let session = ZenohOptions {
        listen: vec![endpoint.clone()],
        ..Default::default()
    }
    .open()
    .await
    .unwrap();
    let keys = Keys::new("pytest").unwrap();
    let _camera = serve(
        &session,
        &keys.camera_trigger(),
        |t: CameraTrigger| async move {
            let (w, h) = t.resolution.unwrap_or((2, 2));
            let depth: Vec<u16> = (0..w * h).map(|i| 500 + i as u16).collect();
            let mut frame =
                DepthFrame::from_depth_mm(w, h, &depth, Intrinsics::kinect(w, h), Pose::IDENTITY);
            frame.sequence = 7;
            Ok::<_, String>(frame)
        },
    )
    .await
    .unwrap();
    let publisher = session.declare_publisher(keys.robot_state()).await.unwrap();
    let state_task = tokio::spawn(async move {
        let mut state = RobotState {
            torso_lift_m: 0.42,
            ..Default::default()
        };
        state.right.ir.palm_m = 0.25;
        for i in 0..400 {
            state.stamp_s = f64::from(i) * 0.05;
            publisher.put(codec::encode(&state).unwrap()).await.unwrap();
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    });
    let output = tokio::time::timeout(
        Duration::from_secs(40),
        tokio::process::Command::new(python())
            .arg(script())
            .arg(&endpoint)
            .arg("pytest")
            .kill_on_drop(true)
            .output(),
    )
    .await
    .expect("the Python client did not finish in 40 s")
    .unwrap();
    state_task.abort();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "python failed: {stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["frame"]["width"], 4);
    assert_eq!(v["frame"]["height"], 3);
    assert_eq!(v["frame"]["depth_is_bytes"], true);
    let depth: Vec<u64> = v["frame"]["depth_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_u64().unwrap())
        .collect();
    assert_eq!(depth, (500..512).collect::<Vec<u64>>());
    assert_eq!(v["frame"]["sequence"], 7);
    assert!((v["frame"]["fx"].as_f64().unwrap() - 525.0 * 4.0 / 640.0).abs() < 1e-9);
    assert_eq!(v["state"]["key"], "mantis/pytest/robot/state");
    assert_eq!(v["state"]["torso_lift_m"], 0.42);
    assert_eq!(v["state"]["right_palm_m"], 0.25);
}
