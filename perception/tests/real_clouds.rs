//! Perception on the real clouds of shared/data (their README states what each shows).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/data_dir.rs"]
mod data_dir;

use perception::read_pcd;

const FILES: [&str; 5] = [
    "mOSD_learn0.pcd",
    "mOSD_learn36.pcd",
    "milk_cartoon_all_small_clorox.pcd",
    "table_scene_mug_stereo_textured.pcd",
    "frame_20121214T142255.814212.pcd",
];

#[test]
fn every_shared_cloud_reads_as_organized_640x480() {
    for name in FILES {
        let cloud = read_pcd(&data_dir::shared_file(name)).unwrap();
        assert_eq!((cloud.width(), cloud.height()), (640, 480), "{name}");
        assert!(
            cloud.valid_count() > 100_000,
            "{name}: {}",
            cloud.valid_count()
        );
        assert!(cloud.rgb().is_some(), "{name}");
        eprintln!(
            "{name}: {} valid, labels {}",
            cloud.valid_count(),
            cloud.labels().is_some()
        );
    }
}
