//! `mantis perceive BAG.mcap --topic T` and `mantis replay BAG.mcap` on a ROS 2 bag that an
//! independent writer made: Python's `mcap-ros2-support` (tests/python/write_ros2_bag.py)
//! writes the real depth clouds of testdata/pcl (and the shared mOSD scenes when present) as
//! 16UC1 and 32FC1 images with camera info and as organized and unorganized point clouds,
//! and perception on every topic finds the objects it finds on the source PCD.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;
#[path = "../perception/tests/support/data_dir.rs"]
mod data_dir;

use std::path::{Path, PathBuf};
use std::process::Command;

use child::{python, root, temp_path};
use serde_json::Value;

/// Runs `mantis ARGS` to its end (one-shot commands: they read a file and exit), its output
/// captured while it runs (a JSON scene with its pixel lists fills a pipe).
fn mantis(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .current_dir(root())
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap()
}

/// The sources: the repository's real clouds, then the shared scenes that are present.
fn sources() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = [
        "milk_cartoon_all_small_clorox.pcd",
        "table_scene_mug_stereo_textured.pcd",
        "frame_20121214T142255.814212.pcd",
    ]
    .iter()
    .map(|name| data_dir::repository_file(name))
    .collect();
    files.extend(
        ["mOSD_learn0.pcd", "mOSD_learn36.pcd"]
            .iter()
            .filter_map(|n| data_dir::shared_file(n)),
    );
    files
}

/// Writes the sources' points as the raw planes the Python writer reads, then the bag;
/// frame `k` is recorded at `0.5 k` seconds.
fn write_bag(sources: &[PathBuf], name: &str) -> PathBuf {
    let mut frames = Vec::new();
    for (k, source) in sources.iter().enumerate() {
        let cloud = perception::read_pcd(source).unwrap();
        let mut planes = Vec::new();
        for plane in [cloud.x(), cloud.y(), cloud.z()] {
            planes.extend(plane.iter().flat_map(|v| v.to_le_bytes()));
        }
        let path = temp_path(&format!("{name}-{k}.xyz"));
        std::fs::write(&path, planes).unwrap();
        frames.push(format!(
            "{}:{}:{}:{}",
            path.display(),
            cloud.width(),
            cloud.height(),
            0.5 * k as f64
        ));
    }
    let bag = temp_path(&format!("{name}.mcap"));
    let out = Command::new(python())
        .arg(root().join("tests/python/write_ros2_bag.py"))
        .arg(&bag)
        .args(&frames)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "write_ros2_bag.py failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    bag
}

fn mantis_json_lines(args: &[&str]) -> Vec<Value> {
    let out = mantis(args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "mantis {args:?}: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Largest box-centre and extents difference between the objects of two scenes, paired by
/// nearest centre; panics with both scenes when the object counts differ.
fn compare(what: &str, source: &Value, bag: &Value) -> (f64, f64) {
    let (a, b) = (
        source["objects"].as_array().unwrap(),
        bag["objects"].as_array().unwrap(),
    );
    assert_eq!(
        a.len(),
        b.len(),
        "{what}: object counts differ\nsource {source}\nbag {bag}"
    );
    let (mut centre, mut size) = (0.0f64, 0.0f64);
    for o in a {
        let c = vector(&o["box_center_m"]);
        let nearest = b
            .iter()
            .min_by(|p, q| {
                distance(&vector(&p["box_center_m"]), &c)
                    .total_cmp(&distance(&vector(&q["box_center_m"]), &c))
            })
            .unwrap();
        centre = centre.max(distance(&vector(&nearest["box_center_m"]), &c));
        let (mut e1, mut e2) = (vector(&o["extents_m"]), vector(&nearest["extents_m"]));
        e1.sort_by(f64::total_cmp);
        e2.sort_by(f64::total_cmp);
        size = size.max(
            e1.iter()
                .zip(&e2)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max),
        );
    }
    (centre, size)
}

fn check_topic(bag: &Path, sources: &[PathBuf], expected: &[Value], topic: &str, tolerance_m: f64) {
    let frames = mantis_json_lines(&[
        "perceive",
        bag.to_str().unwrap(),
        "--topic",
        topic,
        "--all",
        "--json",
    ]);
    assert_eq!(frames.len(), sources.len(), "{topic}: one result per frame");
    for (k, ((frame, source), want)) in frames.iter().zip(sources).zip(expected).enumerate() {
        assert_eq!(frame["bag"]["topic"], topic);
        assert_eq!(frame["bag"]["index"], k);
        let what = format!("{topic} frame {k} ({})", source.display());
        let (centre, size) = compare(&what, want, frame);
        eprintln!(
            "{what}: {} objects, box centres within {:.1} mm, extents within {:.1} mm",
            want["objects"].as_array().unwrap().len(),
            centre * 1e3,
            size * 1e3
        );
        assert!(
            centre <= tolerance_m && size <= tolerance_m,
            "{what}: {centre} m, {size} m"
        );
    }
}

/// The objects perception finds in the valid points of `source` as an unorganized cloud,
/// in the JSON form of `mantis perceive --json` (`objects[].box_center_m`, `extents_m`).
fn unorganized_scene(source: &Path) -> Value {
    let cloud = perception::read_pcd(source).unwrap();
    let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..cloud.len() {
        if let Some([px, py, pz]) = cloud.point(i) {
            x.push(px);
            y.push(py);
            z.push(pz);
        }
    }
    let organized = perception::reproject(perception::UnorganizedPoints {
        x: &x,
        y: &y,
        z: &z,
        rgb: None,
        labels: None,
    })
    .unwrap();
    let scene = perception::Perception::new(perception::PerceptionParams::default())
        .perceive(&organized, perception::Orientation::Estimate);
    let objects: Vec<Value> = scene
        .objects
        .iter()
        .map(|o| serde_json::json!({"box_center_m": o.box_center_m, "extents_m": o.extents_m}))
        .collect();
    serde_json::json!({ "objects": objects })
}

#[test]
fn perception_on_a_ros2_bag_finds_the_objects_of_its_source_clouds() {
    let sources = sources();
    let bag = write_bag(&sources, "depth-bag");
    let expected: Vec<Value> = sources
        .iter()
        .map(|s| mantis_json_lines(&["perceive", s.to_str().unwrap(), "--json"]).remove(0))
        .collect();
    for e in &expected {
        assert!(
            !e["objects"].as_array().unwrap().is_empty(),
            "a source with objects"
        );
    }
    // The organized cloud carries the very points of the PCD: the same scene.
    check_topic(&bag, &sources, &expected, "/camera/depth/points", 1e-4);
    // Images re-project whole millimetres through the fitted camera info; 32FC1 is rounded
    // to millimetres too (mantis's depth frames are millimetres).
    check_topic(&bag, &sources, &expected, "/camera/depth/image_raw", 0.005);
    check_topic(
        &bag,
        &sources,
        &expected,
        "/camera/depth/image_float",
        0.005,
    );
    // Only the valid points, height 1: perceived as perception perceives those points
    // re-projected (onto their camera's pixel grid where they still lie on one).
    let unorganized: Vec<Value> = sources.iter().map(|s| unorganized_scene(s)).collect();
    check_topic(
        &bag,
        &sources,
        &unorganized,
        "/camera/depth/points_valid",
        2e-4,
    );

    // --at picks the frame recorded nearest to that time; without it, the first.
    let second = mantis_json_lines(&[
        "perceive",
        bag.to_str().unwrap(),
        "--topic",
        "/camera/depth/image_raw",
        "--at",
        "0.6",
        "--json",
    ]);
    assert_eq!(second.len(), 1);
    assert_eq!(second[0]["bag"]["index"], 1);
    assert!((second[0]["bag"]["log_time_s"].as_f64().unwrap() - 0.5).abs() < 1e-6);
    let first = mantis_json_lines(&[
        "perceive",
        bag.to_str().unwrap(),
        "--topic",
        "/camera/depth/image_raw",
        "--json",
    ]);
    assert_eq!(first[0]["bag"]["index"], 0);

    // replay lists the topics and the objects of every frame.
    let out = mantis(&[
        "replay",
        bag.to_str().unwrap(),
        "--topic",
        "/camera/depth/image_raw",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let n = sources.len();
    for (topic, ty) in [
        ("/camera/depth/camera_info", "sensor_msgs/msg/CameraInfo"),
        ("/camera/depth/image_raw", "sensor_msgs/msg/Image"),
        ("/camera/depth/points", "sensor_msgs/msg/PointCloud2"),
    ] {
        assert!(
            text.lines().any(|l| {
                let words: Vec<&str> = l.split_whitespace().collect();
                words == [topic, ty, &n.to_string()]
            }),
            "{topic} listed with its type and {n} messages:\n{text}"
        );
    }
    for (k, want) in expected.iter().enumerate() {
        let objects = want["objects"].as_array().unwrap().len();
        assert!(
            text.lines().any(|l| {
                let words: Vec<&str> = l.split_whitespace().collect();
                words.get(1) == Some(&k.to_string().as_str())
                    && words.get(2).map(|w| w.trim_end_matches(':')) == Some(&objects.to_string())
            }),
            "frame {k} with {objects} objects:\n{text}"
        );
    }
    assert!(
        text.contains(&format!("summary: {n} frames of /camera/depth/image_raw")),
        "{text}"
    );
    let _ = std::fs::remove_file(&bag);
}

#[test]
fn bad_bag_requests_say_what_would_be_valid() {
    let source = data_dir::repository_file("milk_cartoon_all_small_clorox.pcd");
    let bag = write_bag(&[source], "bad-requests");
    let bag_arg = bag.to_str().unwrap();
    let fails = |args: &[&str], says: &[&str]| {
        let out = mantis(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        for s in says {
            assert!(stderr.contains(s), "{args:?} says {s}: {stderr}");
        }
    };
    fails(
        &["perceive", bag_arg, "--topic", "/camera/rgb/image"],
        &[
            "no topic /camera/rgb/image",
            "/camera/depth/image_raw (sensor_msgs/msg/Image)",
        ],
    );
    fails(
        &["perceive", bag_arg, "--topic", "/camera/depth/camera_info"],
        &[
            "is sensor_msgs/msg/CameraInfo, not depth",
            "/camera/depth/points",
        ],
    );
    fails(
        &["perceive", bag_arg],
        &[
            "give the depth topic with --topic",
            "/camera/depth/image_raw",
        ],
    );
    fails(
        &[
            "perceive",
            bag_arg,
            "--topic",
            "/camera/depth/image_raw",
            "--camera-info",
            "/nope",
        ],
        &["--camera-info /nope is not", "/camera/depth/camera_info"],
    );
    fails(
        &[
            "perceive",
            bag_arg,
            "--topic",
            "/camera/depth/image_raw",
            "--at",
            "-1",
        ],
        &["0 or more"],
    );
    let pcd = data_dir::repository_file("milk_cartoon_all_small_clorox.pcd");
    fails(
        &["perceive", pcd.to_str().unwrap(), "--topic", "/x"],
        &["not one"],
    );
    let _ = std::fs::remove_file(&bag);
}
