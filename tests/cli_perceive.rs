//! End-to-end: `mantis perceive` on real clouds (shared research data, skipped when absent) and
//! on broken files made from the repository's test clouds.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../perception/tests/support/data_dir.rs"]
mod data_dir;

use std::process::Command;

#[test]
fn perceive_json_on_mosd_learn0_reports_the_table_and_two_boxes() {
    let Some(file) = data_dir::shared_file("mOSD_learn0.pcd") else {
        return;
    };
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["perceive", "--json", "--repeat", "3"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["frame"]["width"], 640);
    assert_eq!(v["frame"]["height"], 480);
    let plane = &v["plane"];
    assert!(plane["inliers"].as_u64().unwrap() > 100_000);
    assert!(plane["normal"][2].as_f64().unwrap() > 0.99);
    assert!(plane["hull"].as_array().unwrap().len() >= 3);
    let objects = v["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 2);
    for o in objects {
        let pixels = o["pixels"].as_array().unwrap();
        assert_eq!(pixels.len() as u64, o["points"].as_u64().unwrap());
        assert!(pixels.iter().all(|p| p.as_u64().unwrap() < 640 * 480));
        assert_eq!(o["extents_m"].as_array().unwrap().len(), 3);
        assert_eq!(o["axes"].as_array().unwrap().len(), 2);
        assert!(o["height_m"].as_f64().unwrap() > 0.15);
    }
    let t = &v["timings_ms"];
    let sum = t["normals"].as_f64().unwrap()
        + t["plane"].as_f64().unwrap()
        + t["objects"].as_f64().unwrap();
    assert!(t["total"].as_f64().unwrap() > 0.0 && sum > 0.0);
    assert!(v["note"].is_null());
}

#[test]
fn perceive_rejects_a_truncated_file_with_exit_code_2() {
    let dir = std::env::temp_dir().join(format!("mantis-cli-perceive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bytes = std::fs::read(data_dir::repository_file(
        "table_scene_mug_stereo_textured.pcd",
    ))
    .unwrap();
    let cut = dir.join("cut.pcd");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["perceive"])
        .arg(&cut)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cut.pcd"), "{err}");
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["perceive", "--up", "0,0"])
        .arg(&cut)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
