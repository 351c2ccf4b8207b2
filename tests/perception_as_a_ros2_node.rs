//! `mantis perception --ros2` joins a ROS 2 graph on rmw_zenoh: a Python peer with
//! eclipse-zenoh plays the robot (tests/python/ros2_perception_peer.py: depth image, camera
//! info and /tf_static as CDR from mcap-ros2-support's serializer, on rmw_zenoh's key
//! expressions with its attachment), mantis perceives the block on the table in the base
//! frame the transforms give and publishes a MarkerArray that the peer decodes with the same
//! independent package; the graph's liveliness tokens announce mantis's node, its
//! subscriptions and its publication with their types and type hashes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::Command;

use child::{Mantis, free_port, python, root};
use serde_json::Value;

#[test]
fn a_ros2_peer_gets_the_objects_as_markers_and_sees_the_node() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let _perception = Mantis::start(&[
        "perception",
        "--ros2",
        "--depth",
        "/camera/depth/image_raw",
        "--camera-info",
        "/camera/depth/camera_info",
        "--listen",
        &endpoint,
    ]);
    // The peer retries for at most 40 s (connecting, discovery, the first scene).
    let out = Command::new(python())
        .arg(root().join("tests/python/ros2_perception_peer.py"))
        .arg(&endpoint)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the peer got no markers:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_str(stdout.trim()).unwrap();

    // The 0.2 m block, 24 cm square, on the table 0.75 m above base_link (the camera is
    // 1.75 m up, the table 1.0 m below it).
    let cubes = report["cubes"].as_array().unwrap();
    assert_eq!(cubes.len(), 1, "{report}");
    let cube = &cubes[0];
    assert_eq!(cube["frame"], "base_link");
    let centre: Vec<f64> = cube["center"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let size: Vec<f64> = cube["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(centre[0].abs() < 0.01 && centre[1].abs() < 0.01, "{cube}");
    assert!((centre[2] - 0.85).abs() < 0.01, "{cube}");
    assert!((size[2] - 0.2).abs() < 0.01, "{cube}");
    // A square's box lies between its side and its diagonal, whatever its yaw.
    for s in &size[..2] {
        assert!((0.23..=0.35).contains(s), "{cube}");
    }
    assert_eq!(report["attachment_bytes"], 33);
    // The camera trigger of fresh queries gets the next ROS 2 image as a mantis frame.
    let frame = &report["trigger"]["frame"];
    assert_eq!(
        (&frame[0], &frame[1]),
        (&Value::from(160), &Value::from(120)),
        "{report}"
    );

    let tokens: Vec<&str> = report["tokens"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    let has = |kind: &str, suffix: &str| {
        tokens.iter().any(|t| {
            let parts: Vec<&str> = t.split('/').collect();
            parts.get(5) == Some(&kind)
                && parts.get(8) == Some(&"mantis_perception")
                && t.contains(suffix)
        })
    };
    assert!(has("NN", "mantis_perception"), "{tokens:?}");
    assert!(
        has(
            "MS",
            "/%camera%depth%image_raw/sensor_msgs::msg::dds_::Image_/RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47/"
        ),
        "{tokens:?}"
    );
    assert!(
        has("MS", "/%tf_static/tf2_msgs::msg::dds_::TFMessage_/"),
        "{tokens:?}"
    );
    assert!(
        has(
            "MP",
            "/%mantis%objects/visualization_msgs::msg::dds_::MarkerArray_/RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf/"
        ),
        "{tokens:?}"
    );
    assert!(
        has(
            "MP",
            "/%mantis%detections/vision_msgs::msg::dds_::Detection3DArray_/RIHS01_793f5eab9595ac1c0da07873cc859db42eae51f0ee76056db8562515d830e018/"
        ),
        "{tokens:?}"
    );
}
