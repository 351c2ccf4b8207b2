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

/// Runs `mantis ARGS` in the repository root; its stdout, after checking it succeeded.
fn mantis_ok(args: &[&str]) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "mantis {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// Snapshots `scenario` at `seed` into `dir`, perceives the snapshot and checks that every
/// object on the table (ground truth: objects and containers with more than 300 pixels in
/// view) is found once, with its height within `tolerance_m`.
fn snapshot_is_perceived(scenario: &str, seed: u64, dir: &std::path::Path, tolerance_m: f64) {
    let snapshot = dir.display().to_string();
    let seed = seed.to_string();
    mantis_ok(&["sim", scenario, "--seed", &seed, "--snapshot", &snapshot]);
    let scene: serde_json::Value =
        serde_json::from_slice(&mantis_ok(&["perceive", &snapshot, "--json"])).unwrap();
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("ground_truth.json")).unwrap()).unwrap();
    let mut on_table: Vec<f64> = truth["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| matches!(b["kind"].as_str(), Some("object" | "container")))
        .filter(|b| b["pixels"].as_u64().unwrap() > 300)
        .map(|b| b["aabb_max_m"][2].as_f64().unwrap() - b["aabb_min_m"][2].as_f64().unwrap())
        .collect();
    assert!(on_table.len() >= 3, "{scenario} seed {seed}: {truth}");
    let mut heights: Vec<f64> = scene["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["height_m"].as_f64().unwrap())
        .collect();
    assert_eq!(
        heights.len(),
        on_table.len(),
        "{scenario} seed {seed}: {scene}"
    );
    // Paired by rank: the lowest found with the lowest true height, and so on (a nearest match
    // would pair wrongly when every height comes out a little high).
    on_table.sort_by(f64::total_cmp);
    heights.sort_by(f64::total_cmp);
    for (expected, found) in on_table.into_iter().zip(heights) {
        assert!(
            (found - expected).abs() < tolerance_m,
            "{scenario} seed {seed}: an object {expected:.3} m high was found {found:.3} m high: {scene}"
        );
    }
}

/// `mantis sim --snapshot DIR` then `mantis perceive DIR --json`: the snapshot's intrinsics file
/// (which names the image size) is read, and every object on the table is found, each with the
/// height of its ground-truth body. Regression: perception refused the snapshot's
/// `intrinsics.toml` (`unknown field height`).
#[test]
fn perceive_finds_the_objects_of_a_sim_snapshot() {
    let dir = std::env::temp_dir().join(format!("mantis-cli-snapshot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    snapshot_is_perceived("scenarios/pick_and_place.toml", 7, &dir, 0.015);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A row of objects 5 cm apart at `x_m` (a low, wide plate, a cup, a box, a can) on the table of
/// `pick_and_place`, seen through a stereo camera of another resolution and field of view than
/// the Kinect's (848x480, 87° wide, as a RealSense-class depth camera) and noisier
/// (`[sim.depth_noise]`: 425 px focal length, 5 cm baseline, `sigma_px` disparity noise in
/// 1/32 px steps: at 0.08 px σ 3.8 mm at 1 m, about twice the Kinect's; at 0.2 px 9.4 mm, a
/// RealSense-class camera's).
fn stereo_row_scenario(x_m: f64, sigma_px: f64) -> String {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pick_and_place.toml"),
    )
    .unwrap();
    let head = &text[..text.find("[[container]]").unwrap()];
    let tree = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("trees/pick_and_place.xml");
    let object = |name: &str, shape: &str, y_m: f64| {
        format!(
            "[[object]]\nname = \"{name}\"\nlabel = \"{name}\"\nshape = {shape}\nmass_kg = 0.2\n\
             colour = [200, 60, 60]\non = \"table\"\nplacement = {{ fixed = {{ x_m = {x_m}, y_m = {y_m} }} }}\n\n"
        )
    };
    let mut scenario = head
        .replace(
            r#"tree = "../trees/pick_and_place.xml""#,
            &format!("tree = {:?}", tree.display().to_string()),
        )
        .replace(
            "camera = [640, 480]\n",
            "camera = [848, 480]\ncamera_hfov_deg = 87.0\n",
        )
        .replace(
            "speed = 1.0\n",
            &format!(
                "speed = 1.0\n\n[sim.depth_noise]\nfocal_px = 425.0\nbaseline_m = 0.05\n\
                 disparity_sigma_px = {sigma_px}\ndisparity_step_px = 0.03125\n\
                 min_range_m = 0.3\nmax_range_m = 3.0\n\n"
            ),
        );
    scenario += &object(
        "plate",
        "{ cylinder = { radius_m = 0.10, height_m = 0.04 } }",
        -0.30,
    );
    scenario += &object(
        "cup",
        "{ cylinder = { radius_m = 0.035, height_m = 0.10 } }",
        -0.115,
    );
    scenario += &object("box", "{ box = { size_m = [0.06, 0.09, 0.14] } }", 0.015);
    scenario += &object(
        "can",
        "{ cylinder = { radius_m = 0.033, height_m = 0.12 } }",
        0.143,
    );
    scenario
}

/// Objects 5 cm apart, seen from 0.8 to 1.2 m by a wider, noisier stereo-like sensor at
/// 848x480, are never joined, and the low, wide plate is found: two rows (near and far edge of
/// the table), four seeds each, at two noise levels. Regression: at 0.12 px and above the
/// normals' edge test (a Kinect constant) marked nearly every pixel an edge, so no normal, no
/// plane and no object was found; it now follows the noise measured on the image. The heights
/// (each object's highest points) come out higher the noisier the sensor: within 1.5 cm at
/// 0.08 px, 2.5 cm at 0.2 px.
#[test]
fn a_noisier_sensor_keeps_objects_five_cm_apart_separate() {
    let dir = std::env::temp_dir().join(format!("mantis-cli-stereo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (sigma_px, tolerance_m) in [(0.08, 0.015), (0.2, 0.025)] {
        for x_m in [0.82, 1.05] {
            let scenario = dir.join(format!("row_{x_m}_{sigma_px}.toml"));
            std::fs::write(&scenario, stereo_row_scenario(x_m, sigma_px)).unwrap();
            for seed in [1, 37, 501, 9001] {
                snapshot_is_perceived(
                    &scenario.display().to_string(),
                    seed,
                    &dir.join(format!("snap_{x_m}_{sigma_px}_{seed}")),
                    tolerance_m,
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn perceive_names_a_directory_without_a_depth_image() {
    let dir = std::env::temp_dir().join(format!("mantis-cli-empty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .arg("perceive")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("without depth.png"), "{err}");
}

/// The repository's triangle-mesh objects on the table of `pick_and_place` at `x_m`, 25 cm
/// apart, turned by `yaw_deg`: the curved banana in front of the right arm, the cup with its
/// handle in the middle, the bowl with its rim on the left.
fn mesh_objects_scenario(x_m: f64, yaw_deg: f64) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenarios/pick_and_place.toml")).unwrap();
    let head = &text[..text.find("[[container]]").unwrap()];
    let tree = root.join("trees/pick_and_place.xml");
    let mut scenario = head.replace(
        r#"tree = "../trees/pick_and_place.xml""#,
        &format!("tree = {:?}", tree.display().to_string()),
    );
    for (name, y_m) in [("banana", -0.25), ("cup", 0.0), ("bowl", 0.25)] {
        let mesh = root.join(format!("scenarios/meshes/{name}.obj"));
        scenario += &format!(
            "[[object]]\nname = \"{name}\"\nlabel = \"{name}\"\n\
             shape = {{ mesh = {{ file = {:?} }} }}\nmass_kg = 0.2\ncolour = [200, 60, 60]\n\
             on = \"table\"\nplacement = {{ fixed = {{ x_m = {x_m}, y_m = {y_m}, yaw_deg = {yaw_deg} }} }}\n\n",
            mesh.display().to_string()
        );
    }
    scenario
}

/// `mantis sim --snapshot` of the mesh objects, then `mantis perceive`: each is found once with
/// its height, and `--grasps` plans a grasp for each (the robot placed 0.4 m ahead of the
/// camera, so they are within reach), turned through the right arm's yaw range, with two seeds.
#[test]
fn mesh_objects_are_perceived_and_get_grasps() {
    let dir = std::env::temp_dir().join(format!("mantis-cli-meshes-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for yaw_deg in [0.0, 40.0, 80.0] {
        let scenario = dir.join(format!("meshes_{yaw_deg}.toml"));
        std::fs::write(&scenario, mesh_objects_scenario(0.85, yaw_deg)).unwrap();
        for seed in [3, 77] {
            let snap = dir.join(format!("snap_{yaw_deg}_{seed}"));
            snapshot_is_perceived(&scenario.display().to_string(), seed, &snap, 0.015);
            let snapshot = snap.display().to_string();
            let planned: serde_json::Value = serde_json::from_slice(&mantis_ok(&[
                "perceive",
                &snapshot,
                "--grasps",
                "--json",
                "--robot-ahead",
                "0.4",
            ]))
            .unwrap();
            let grasps = planned["grasps"].as_array().unwrap();
            assert_eq!(grasps.len(), 3, "yaw {yaw_deg}, seed {seed}: {planned}");
            for g in grasps {
                assert!(
                    g["chosen"].is_object(),
                    "yaw {yaw_deg}, seed {seed}: no grasp for {}: {g}",
                    g["object"]
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
