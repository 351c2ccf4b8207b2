//! `snapshot::write` produces a 16-bit depth PNG that matches the frame, intrinsics perception
//! can read, the camera pose and per-pixel ground-truth ids.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

fn read_u16_png(path: &Path) -> (u32, u32, Vec<u16>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    let values = buf[..info.buffer_size()]
        .chunks_exact(2)
        .map(|c| u16::from_be_bytes([c[0], c[1]]))
        .collect();
    (info.width, info.height, values)
}

#[test]
fn snapshot_files_describe_the_frame_and_its_truth() {
    let text = format!(
        "{}{}",
        common::TABLE,
        r#"
[[object]]
name = "cup"
label = "mug"
shape = { cylinder = { radius_m = 0.04, height_m = 0.10 } }
mass_kg = 0.2
colour = [200, 0, 0]
on = "table"
placement = { fixed = { x_m = 0.7, y_m = 0.0 } }
"#
    );
    let mut sim = common::sim(&text);
    sim.head(&interfaces::HeadCommand {
        pan_rad: 0.0,
        tilt_rad: 0.8,
    });
    let dir = std::env::temp_dir().join(format!("mantis-sim-snapshot-{}", std::process::id()));
    let written = sim::snapshot::write(&mut sim, &dir, 160, 120).unwrap();
    assert_eq!(written.len(), 6);
    let (w, h, depth) = read_u16_png(&dir.join("depth.png"));
    assert_eq!((w, h), (160, 120));
    let (_, _, ids) = read_u16_png(&dir.join("ids.png"));
    let intr: toml::Table = std::fs::read_to_string(dir.join("intrinsics.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(intr["depth_scale"].as_float(), Some(1000.0));
    assert_eq!(intr["fx"].as_float(), Some(525.0 / 4.0));
    let camera: toml::Table = std::fs::read_to_string(dir.join("camera.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        camera["t_base_camera"]["position"]
            .as_array()
            .unwrap()
            .len()
            == 3
    );
    // The pose reads back as the frame carried it.
    let pose = sim::snapshot::read_camera_pose(&dir).unwrap().unwrap();
    let written = camera["t_base_camera"]["position"].as_array().unwrap();
    for (read, written) in pose.position.iter().zip(written) {
        assert_eq!(Some(*read), written.as_float(), "{pose:?}");
    }
    // A bad pose, a camera.toml that is not a file and a missing one.
    let bad = std::fs::read_to_string(dir.join("camera.toml"))
        .unwrap()
        .replacen("orientation = [", "orientation = [3.0, ", 1);
    let other = std::env::temp_dir().join(format!("mantis-sim-bad-pose-{}", std::process::id()));
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("camera.toml"), &bad).unwrap();
    let e = sim::snapshot::read_camera_pose(&other)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unit quaternion"), "{e}");
    std::fs::remove_file(other.join("camera.toml")).unwrap();
    assert!(sim::snapshot::read_camera_pose(&other).unwrap().is_none());
    std::fs::create_dir(other.join("camera.toml")).unwrap();
    let e = sim::snapshot::read_camera_pose(&other)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::remove_dir_all(&other).unwrap();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("ground_truth.json")).unwrap())
            .unwrap();
    let cup = truth["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["name"] == "cup")
        .unwrap();
    assert_eq!(cup["label"], "mug");
    let id = cup["id"].as_u64().unwrap() as u16;
    let cup_pixels: Vec<usize> = (0..ids.len()).filter(|k| ids[*k] == id).collect();
    assert_eq!(cup["pixels"].as_u64().unwrap() as usize, cup_pixels.len());
    assert!(cup_pixels.len() > 50, "{}", cup_pixels.len());
    // The cup's pixels back-project near its true position in the camera frame.
    let pc = &cup["pose_camera"]["position"];
    let (cx, cz) = (pc[0].as_f64().unwrap(), pc[2].as_f64().unwrap());
    let fx = 525.0 / 4.0;
    let mean_u = cup_pixels.iter().map(|k| (k % 160) as f64).sum::<f64>() / cup_pixels.len() as f64;
    let predicted_u = 79.5 + fx * cx / cz;
    assert!(
        (mean_u - predicted_u).abs() < 3.0,
        "{mean_u} vs {predicted_u}"
    );
    let valid: Vec<u16> = cup_pixels
        .iter()
        .map(|k| depth[*k])
        .filter(|d| *d > 0)
        .collect();
    let mean_z = valid.iter().map(|d| f64::from(*d)).sum::<f64>() / valid.len() as f64 / 1000.0;
    assert!(
        (mean_z - cz).abs() < 0.06,
        "depth {mean_z} vs the cup's centre at {cz}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn snapshot_into_an_unwritable_place_is_an_error() {
    let mut sim = common::sim(common::TABLE);
    let file = std::env::temp_dir().join(format!("mantis-sim-not-a-dir-{}", std::process::id()));
    std::fs::write(&file, b"x").unwrap();
    let e = sim::snapshot::write(&mut sim, &file.join("sub"), 160, 120).unwrap_err();
    assert!(e.to_string().contains("mantis-sim-not-a-dir"), "{e}");
    std::fs::remove_file(&file).unwrap();
}
