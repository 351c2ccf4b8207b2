//! `mantis exec --record FILE.mcap`: every Zenoh message of the run on its CBOR channel plus
//! the Foxglove channels, read back by the mcap crate and by Python's mcap package; a
//! recording process killed with SIGKILL leaves a file both read up to the last chunk; and
//! `mantis replay` prints the run's timeline.
//!
//! The test process plays the robot side: the simulator (depth frames and robot state), the
//! planner (a grasp plan through a reported service call) and a perceived scene, on a Zenoh
//! session connected to the executive.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use child::{Mantis, free_port, temp_path, tree};
use foxglove::Decode;
use foxglove::messages::{FrameTransforms, Log, RawImage, SceneUpdate};
use interfaces::{
    Arm, GraspPlan, GraspRequest, Keys, NodeTransition, PerceivedObject, PointSet, Pose2,
    SceneObjects, SupportPlane, ZenohOptions, call_reported, codec,
};

const LIMIT: Duration = Duration::from_secs(30);

/// Top and front of a 6 × 6 × 12 cm box in front of the right arm on a 0.75 m table.
fn box_points() -> Vec<[f32; 3]> {
    let mut pts = Vec::new();
    for i in 0..=12 {
        for j in 0..=12 {
            let (u, v) = (i as f32 / 12.0, j as f32 / 12.0);
            pts.push([0.42 + 0.06 * u, -0.23 + 0.06 * v, 0.87]);
            pts.push([0.42, -0.23 + 0.06 * u, 0.75 + 0.12 * v]);
        }
    }
    pts
}

fn scene(points: &[[f32; 3]]) -> SceneObjects {
    SceneObjects {
        frame_sequence: 1,
        stamp_s: 0.0,
        t_map_base: Pose2::default(),
        plane: Some(SupportPlane {
            normal: [0.0, 0.0, 1.0],
            height_m: 0.75,
            inliers: 5000,
            hull: vec![[0.3, -0.6], [1.0, -0.6], [1.0, 0.6], [0.3, 0.6]],
        }),
        objects: vec![PerceivedObject {
            id: 0,
            centroid_m: [0.44, -0.2, 0.82],
            box_center_m: [0.45, -0.2, 0.81],
            extents_m: [0.06, 0.06, 0.12],
            axes: [[1.0, 0.0], [0.0, 1.0]],
            height_m: 0.12,
            point_count: points.len() as u32,
            mean_rgb: Some([200, 30, 30]),
            age_frames: 1,
            points: PointSet::from_points(points),
            pixels: Default::default(),
        }],
        other_points: PointSet::default(),
        note: None,
        timings: Default::default(),
        dropped_frames: 0,
    }
}

/// Plays the robot side until the executive's outcome arrives.
async fn robot_side(endpoint: String, keys: Keys) {
    let session = ZenohOptions {
        connect: vec![endpoint],
        ..Default::default()
    }
    .open()
    .await
    .unwrap();
    let scenario =
        sim::Scenario::load(&child::root().join("scenarios/pick_and_place.toml")).unwrap();
    let simulation = sim::Simulation::new(&scenario, 7).unwrap();
    let _robot = sim::serve(&session, &keys, simulation).await.unwrap();
    let _planner = planner::service::serve_planner(&session, &keys, Default::default())
        .await
        .unwrap();
    // Wait until the executive's recorder is connected (it subscribes to everything).
    let probe = session
        .declare_publisher(keys.perception_objects())
        .await
        .unwrap();
    let deadline = Instant::now() + LIMIT;
    while !probe.matching_status().await.unwrap().matching() {
        assert!(Instant::now() < deadline, "the executive never subscribed");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let points = box_points();
    probe
        .put(codec::encode(&scene(&points)).unwrap())
        .await
        .unwrap();
    let request = GraspRequest {
        object: PointSet::from_points(&points),
        obstacles: PointSet::default(),
        support_height_m: 0.75,
        geometry: None,
        kinds: vec![],
        arms: vec![Arm::Right],
        with_candidates: true,
    };
    let plan: GraspPlan = call_reported(
        &session,
        &keys.executive_calls(),
        &keys.planner_grasp(),
        &request,
        Duration::from_secs(5),
    )
    .await
    .unwrap();
    assert!(plan.chosen.is_some());
    // Let a few depth frames stream, then release the executive (it waits for a monitor).
    tokio::time::sleep(Duration::from_millis(300)).await;
    let outcome = session
        .declare_subscriber(keys.executive_outcome())
        .await
        .unwrap();
    let _status = session
        .declare_subscriber(keys.executive_status())
        .await
        .unwrap();
    tokio::time::timeout(LIMIT, outcome.recv_async())
        .await
        .expect("no outcome")
        .unwrap();
}

/// Every message of `bytes` decoded by the mcap crate: topic counts, transitions, problems.
fn read_with_mcap_crate(
    bytes: &[u8],
) -> (BTreeMap<String, usize>, Vec<NodeTransition>, Vec<String>) {
    let mut topics = BTreeMap::new();
    let mut transitions = Vec::new();
    let mut problems = Vec::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        *topics.entry(topic.clone()).or_default() += 1;
        let data = &m.data[..];
        let schema = m.channel.schema.as_ref().map(|s| s.name.clone());
        let ok = match (m.channel.message_encoding.as_str(), schema.as_deref()) {
            ("cbor", None) => {
                if topic.ends_with("/executive/status") {
                    transitions.push(codec::decode::<NodeTransition>(data).unwrap());
                }
                ciborium::from_reader::<ciborium::Value, _>(data)
                    .map(drop)
                    .map_err(|e| e.to_string())
            }
            ("protobuf", Some("foxglove.RawImage")) => RawImage::decode(data)
                .map(|i| {
                    assert_eq!(i.encoding, "16UC1");
                    assert_eq!(i.data.len(), (i.width * i.height * 2) as usize);
                })
                .map_err(|e| e.to_string()),
            ("protobuf", Some("foxglove.SceneUpdate")) => SceneUpdate::decode(data)
                .map(drop)
                .map_err(|e| e.to_string()),
            ("protobuf", Some("foxglove.FrameTransforms")) => FrameTransforms::decode(data)
                .map(drop)
                .map_err(|e| e.to_string()),
            ("protobuf", Some("foxglove.Log")) => {
                Log::decode(data).map(drop).map_err(|e| e.to_string())
            }
            (encoding, schema) => Err(format!("unexpected {encoding} / {schema:?}")),
        };
        if let Err(e) = ok {
            problems.push(format!("{topic}: {e}"));
        }
    }
    (topics, transitions, problems)
}

fn read_with_python(path: &Path) -> serde_json::Value {
    let script = child::root().join("tests/python/read_mcap.py");
    let out = Command::new(child::python())
        .arg(script)
        .arg(path)
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Reads a complete recording with Python's `mcap` and checks that it decoded every message
/// the mcap crate counted, without errors; returns its report.
fn python_reads_all_of(path: &Path, topics: &BTreeMap<String, usize>) -> serde_json::Value {
    let py = read_with_python(path);
    assert_eq!(py["complete"], true);
    assert_eq!(py["errors"], serde_json::json!([]), "{py}");
    assert_eq!(
        py["messages"].as_u64().unwrap() as usize,
        topics.values().sum::<usize>()
    );
    py
}

#[test]
fn a_recorded_run_decodes_in_the_mcap_crate_and_in_python() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let file = temp_path("recorded.mcap");
    let own = temp_path("recorded.jsonl");
    let keys = Keys::new("recorded").unwrap();
    let (file_arg, own_arg) = (file.display().to_string(), own.display().to_string());
    let mut exec = Mantis::start(&[
        "exec",
        &tree("monitored_run.xml"),
        "--robot",
        "recorded",
        "--listen",
        &endpoint,
        "--wait-for-monitor",
        "20",
        "--record",
        &file_arg,
        "--log-transitions",
        &own_arg,
    ]);
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
        .block_on(robot_side(endpoint, keys.clone()));
    assert_eq!(exec.finish(LIMIT), Some(0));

    let bytes = std::fs::read(&file).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a complete file has a summary");
    assert!(!summary.chunk_indexes.is_empty());
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd")
    );
    let (topics, transitions, problems) = read_with_mcap_crate(&bytes);
    assert!(problems.is_empty(), "{problems:#?}");
    for topic in [
        keys.executive_status(),
        keys.executive_structure(),
        keys.executive_blackboard(),
        keys.executive_outcome(),
        keys.executive_calls(),
        keys.camera_depth(),
        keys.robot_state(),
        keys.perception_objects(),
        keys.planner_plans(),
        "/camera/depth".into(),
        "/perception/scene".into(),
        "/planner/grasps".into(),
        "/tf".into(),
        "/executive/log".into(),
    ] {
        assert!(topics.contains_key(&topic), "no {topic} in {topics:?}");
    }
    assert_eq!(topics["/camera/depth"], topics[&keys.camera_depth()]);
    assert_eq!(
        topics["/executive/log"],
        topics[&keys.executive_status()] + 1
    );

    // Nothing of the run was lost: the recorded transitions are the run's own record.
    let own_record: Vec<(u64, u32, String)> = std::fs::read_to_string(&own)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            (
                v["sequence"].as_u64().unwrap(),
                v["uid"].as_u64().unwrap() as u32,
                v["status"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    let recorded: Vec<(u64, u32, String)> = transitions
        .iter()
        .map(|t| (t.sequence, t.uid, t.status.to_string()))
        .collect();
    assert_eq!(recorded, own_record);

    let py = python_reads_all_of(&file, &topics);
    for (topic, n) in &topics {
        assert_eq!(py["topics"][topic].as_u64(), Some(*n as u64), "{topic}");
    }
    assert_eq!(py["schemas"]["/camera/depth"], "foxglove.RawImage");
    assert_eq!(py["schemas"]["/perception/scene"], "foxglove.SceneUpdate");
    assert_eq!(
        py["transitions"].as_array().unwrap().len(),
        own_record.len()
    );

    // The replay prints the timeline from the same file.
    let replay = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["replay", &file_arg])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&replay.stdout);
    assert_eq!(replay.status.code(), Some(0), "{text}");
    assert!(text.contains("structure Watched (10 nodes)"), "{text}");
    assert!(text.contains("ScriptCondition: IDLE -> FAILURE"), "{text}");
    assert!(
        text.contains(&format!("call {} ", keys.planner_grasp())),
        "{text}"
    );
    assert!(
        text.contains(&format!("calls {}: 1, mean", keys.planner_grasp())),
        "{text}"
    );
    assert!(
        text.contains("outcome: SUCCESS (0 monitoring messages dropped)"),
        "{text}"
    );
    assert!(
        text.contains(&format!("{} transitions", own_record.len())),
        "{text}"
    );
    let _ = std::fs::remove_file(&file);
    let _ = std::fs::remove_file(&own);
}

#[test]
fn a_recording_killed_with_sigkill_reads_up_to_its_last_chunk() {
    let file = temp_path("killed.mcap");
    let file_arg = file.display().to_string();
    let mut exec = Mantis::start(&[
        "exec",
        &tree("long_run.xml"),
        "--robot",
        "killed",
        "--record",
        &file_arg,
    ]);
    // Kill it after at least one flush interval (1 s) has written a chunk, mid-run.
    std::thread::sleep(Duration::from_millis(1800));
    let pid = exec.child.id().to_string();
    let killed = Command::new("kill").args(["-KILL", &pid]).status().unwrap();
    assert!(killed.success());
    assert_eq!(exec.finish(LIMIT), None, "killed by a signal, no exit code");

    let bytes = std::fs::read(&file).unwrap();
    assert!(mcap::Summary::read(&bytes).is_err() || mcap::Summary::read(&bytes).unwrap().is_none());
    let mut transitions = Vec::new();
    let mut ended = None;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        match m {
            Ok(m) if m.channel.topic.ends_with("/executive/status") => {
                transitions.push(codec::decode::<NodeTransition>(&m.data).unwrap());
            }
            Ok(_) => {}
            Err(e) => {
                ended = Some(e.to_string());
                break;
            }
        }
    }
    assert!(ended.is_some(), "a killed recording has no footer");
    // The chunk written after 1 s holds the run's first steps (one every 300 ms).
    assert!(
        transitions.len() >= 10,
        "{} transitions: {transitions:?}",
        transitions.len()
    );
    for (i, t) in transitions.iter().enumerate() {
        assert_eq!(t.sequence, i as u64, "recorded in order, without gaps");
    }

    let py = read_with_python(&file);
    assert_eq!(py["complete"], false);
    assert_eq!(py["errors"], serde_json::json!([]), "{py}");
    assert_eq!(
        py["transitions"].as_array().unwrap().len(),
        transitions.len(),
        "{py}"
    );

    let replay = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["replay", &file_arg])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&replay.stdout);
    assert_eq!(replay.status.code(), Some(0), "{text}");
    assert!(text.contains("the file ends early"), "{text}");
    assert!(text.contains("outcome: none recorded"), "{text}");
    let _ = std::fs::remove_file(&file);
}

#[test]
fn a_scenario_run_records_every_message_and_reads_back() {
    let file = temp_path("scenario_run.mcap");
    let file_arg = file.to_string_lossy().into_owned();
    let scenario = child::root().join("scenarios/pick_and_place.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .arg("run")
        .arg(&scenario)
        .args(["--seed", "3", "--record", &file_arg])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&file).unwrap();
    let (topics, transitions, problems) = read_with_mcap_crate(&bytes);
    assert!(problems.is_empty(), "{problems:?}");
    assert!(!transitions.is_empty());
    // The depth frames the skills triggered, the scenes and grasp plans, the robot's state.
    for wanted in ["/camera/depth", "/perception/scene", "/tf"] {
        assert!(
            topics.get(wanted).is_some_and(|n| *n > 0),
            "{wanted}: {topics:?}"
        );
    }
    assert!(
        topics.keys().any(|t| t.ends_with("/planner/plans"))
            && topics.contains_key("/planner/grasps"),
        "{topics:?}"
    );
    python_reads_all_of(&file, &topics);

    // A second run refuses to overwrite the recording.
    let again = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .arg("run")
        .arg(&scenario)
        .args(["--record", &file_arg])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("the file exists"));
    let _ = std::fs::remove_file(&file);
}
