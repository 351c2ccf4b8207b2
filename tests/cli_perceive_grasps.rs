//! End-to-end: `mantis perceive --grasps` on a real cloud from testdata/pcl plans a grasp for
//! every perceived object, reports it as JSON and draws it with `--render`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../perception/tests/support/data_dir.rs"]
mod data_dir;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The carton between two detergent bottles on a carpet (Kinect, 640x480).
fn milk_carton_scene() -> PathBuf {
    data_dir::repository_file("milk_cartoon_all_small_clorox.pcd")
}

fn mantis(args: &[&str], file: &Path) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .arg(file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), 3, "{v}");
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// A finite pose with a unit quaternion; its position.
fn checked_pose(p: &Value) -> [f64; 3] {
    let position = vec3(&p["position"]);
    let q: Vec<f64> = p["orientation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(q.len(), 4);
    assert!(position.iter().chain(&q).all(|v| v.is_finite()), "{p}");
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-4, "{p}");
    position
}

/// Checks a chosen grasp against the robot the command placed and the plane, and returns it.
fn check_chosen(chosen: &Value, robot: &Value, plane_height_m: f64) {
    // Cosero: r_u = 0.30 m, r_f = 0.33 m; the gripper opens 0.12 m.
    let (reach_min_m, reach_max_m) = (0.03, 0.63);
    let arm = chosen["arm"].as_str().unwrap();
    let shoulder = vec3(&robot[format!("{arm}_shoulder_m")]);
    for key in ["grasp_pose", "pregrasp_pose"] {
        let p = checked_pose(&chosen[key]);
        let d = distance(p, shoulder);
        assert!(
            (reach_min_m - 1e-3..=reach_max_m + 1e-3).contains(&d),
            "{key} {p:?} is {d:.3} m from the {arm} shoulder {shoulder:?}"
        );
        assert!(p[2] > plane_height_m, "{key} {p:?} below the plane");
    }
    assert!(["side", "top"].contains(&chosen["kind"].as_str().unwrap()));
    let width = chosen["width_m"].as_f64().unwrap();
    assert!(width > 0.0 && width <= 0.12 + 1e-9, "width {width}");
    let score = chosen["score"].as_f64().unwrap();
    assert!(score > 0.0 && score <= 1.0, "score {score}");
}

/// The rejection counts, the feasible count and the candidate list agree with the total.
fn check_counts(g: &Value) {
    let total = g["candidates"].as_u64().unwrap();
    let rejected: BTreeMap<String, u64> = g["rejected"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.clone(), v.as_u64().unwrap()))
        .collect();
    let feasible = g["feasible"].as_u64().unwrap();
    assert!(total > 0);
    assert_eq!(rejected.values().sum::<u64>() + feasible, total, "{g}");
    let all = g["candidate_grasps"].as_array().unwrap();
    assert_eq!(all.len() as u64, total);
    let mut listed: BTreeMap<String, u64> = BTreeMap::new();
    for c in all {
        if let Some(reason) = c["rejected"].as_str() {
            *listed.entry(reason.to_owned()).or_default() += 1;
        }
    }
    assert_eq!(listed, rejected);
    assert_eq!(g["chosen"].is_null(), feasible == 0, "{g}");
    if !g["chosen"].is_null() {
        // The chosen grasp is one of the feasible candidates.
        let pose = &g["chosen"]["grasp_pose"];
        assert!(
            all.iter()
                .any(|c| c["rejected"].is_null() && &c["grasp_pose"] == pose)
        );
    }
}

#[test]
fn grasps_json_on_the_milk_carton_scene_plans_every_object_within_reach() {
    let out = mantis(
        &[
            "perceive",
            "--json",
            "--grasps",
            "--candidates",
            "--repeat",
            "3",
            // The organized default splits a bottle's handle off as a small fourth segment
            // (perception/README.md, known gap); this test is about the grasps of three objects.
            "--segmentation",
            "euclidean",
        ],
        &milk_carton_scene(),
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let objects = v["objects"].as_array().unwrap();
    let grasps = v["grasps"].as_array().unwrap();
    assert_eq!(objects.len(), 3, "the carton and the two bottles");
    assert_eq!(grasps.len(), objects.len());
    let plane_height_m = v["plane"]["height_m"].as_f64().unwrap();
    let robot = &v["robot"];
    // The shoulders stand 0.3 m above the floor, below the camera.
    for arm in ["right", "left"] {
        let s = vec3(&robot[format!("{arm}_shoulder_m")]);
        assert!((s[2] - plane_height_m - 0.3).abs() < 0.01, "{s:?}");
        assert!(s[0].abs() < 1e-9);
    }
    let mut chosen = 0;
    for (id, g) in grasps.iter().enumerate() {
        assert_eq!(g["object"], id);
        assert!(g.get("error").is_none(), "{g}");
        check_counts(g);
        if !g["chosen"].is_null() {
            check_chosen(&g["chosen"], robot, plane_height_m);
            chosen += 1;
        }
    }
    // The two bottles in front are within reach; the carton further back is not.
    assert!(
        chosen >= 2,
        "{}",
        serde_json::to_string_pretty(grasps).unwrap()
    );
    let planning = v["timings_ms"]["planning"].as_f64().unwrap();
    assert!(planning > 0.0 && planning.is_finite());
}

/// Perception reports the principal axes the planner grasps along: both measure them on the
/// area of the footprint's convex hull (`interfaces::ConvexHull::principal_axes`).
#[test]
fn perceived_axes_are_the_axes_the_planner_uses() {
    let out = mantis(&["perceive", "--grasps", "--json"], &milk_carton_scene());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let objects = v["objects"].as_array().unwrap();
    let grasps = v["grasps"].as_array().unwrap();
    assert!(objects.len() >= 3, "{v}");
    let axes = |a: &Value| -> Vec<f64> {
        a.as_array()
            .unwrap()
            .iter()
            .flat_map(|axis| axis.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    };
    for g in grasps {
        let id = g["object"].as_u64().unwrap() as usize;
        let perceived = axes(&objects[id]["axes"]);
        let planned = axes(&g["object_properties"]["axes"]);
        assert_eq!(perceived.len(), 4);
        assert!(
            perceived
                .iter()
                .zip(&planned)
                .all(|(a, b)| (a - b).abs() < 1e-3),
            "object {id}: perceived {perceived:?}, planned {planned:?}"
        );
    }
}

#[test]
fn grasps_text_prints_the_choice_and_the_rejections_by_reason() {
    let out = mantis(
        &["perceive", "--grasps", "--segmentation", "euclidean"],
        &milk_carton_scene(),
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("object ") && l.contains("candidates"))
        .collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(
        lines
            .iter()
            .any(|l| l.contains(" grasp, ") && l.contains(" arm"))
    );
    assert!(lines.iter().all(|l| l.contains("rejected: ")), "{text}");
    assert!(
        text.contains("planning (3 objects, median of 1 runs): "),
        "{text}"
    );
}

#[test]
fn a_robot_placed_far_behind_the_camera_reaches_nothing() {
    let out = mantis(
        &["perceive", "--json", "--grasps", "--robot-ahead", "-1.0"],
        &milk_carton_scene(),
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    for g in v["grasps"].as_array().unwrap() {
        assert!(g["chosen"].is_null(), "{g}");
        assert!(g.get("candidate_grasps").is_none());
        let rejected = g["rejected"].as_object().unwrap();
        let reach = rejected["reachability"].as_u64().unwrap();
        let width = rejected
            .get("grasp_width")
            .map_or(0, |n| n.as_u64().unwrap());
        assert_eq!(reach + width, g["candidates"].as_u64().unwrap(), "{g}");
    }
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

#[test]
fn render_with_grasps_adds_a_top_down_panel_per_object_beside_the_segmentation() {
    let dir = std::env::temp_dir().join(format!("mantis-cli-grasps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (plain, with_grasps) = (dir.join("plain.png"), dir.join("grasps.png"));
    let file = milk_carton_scene();
    mantis(&["perceive", "--render", plain.to_str().unwrap()], &file);
    let out = mantis(
        &[
            "perceive",
            "--grasps",
            "--json",
            "--render",
            with_grasps.to_str().unwrap(),
        ],
        &file,
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // --render alone keeps the candidates out of the JSON.
    assert!(v["grasps"][0].get("candidate_grasps").is_none());
    assert_eq!(png_size(&std::fs::read(&plain).unwrap()), (640, 480));
    let (width, height) = png_size(&std::fs::read(&with_grasps).unwrap());
    assert_eq!(height, 480);
    // Three panels, each with a gap and a frame, at least 100 pixels wide.
    assert!(width >= 640 + 3 * (8 + 12 + 100), "{width}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn candidates_without_grasps_is_a_usage_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["perceive", "--candidates"])
        .arg(milk_carton_scene())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--grasps"), "{err}");
}
