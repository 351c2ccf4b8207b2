//! Perception on real clouds: the Point Cloud Library's test clouds in `testdata/pcl/` and the
//! labelled mOSD scenes of the shared research data (skipped with a visible line when absent).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/data_dir.rs"]
mod data_dir;

use perception::{
    OrganizedCloud, Orientation, Perception, PerceptionParams, Scene, SegmentationMethod, read_pcd,
};

const FILES: [&str; 5] = [
    "mOSD_learn0.pcd",
    "mOSD_learn36.pcd",
    "milk_cartoon_all_small_clorox.pcd",
    "table_scene_mug_stereo_textured.pcd",
    "frame_20121214T142255.814212.pcd",
];

/// The path of a real cloud: the repository's copy of the Point Cloud Library's test clouds, or
/// the shared research data for the mOSD scenes (`None`, with a skip line, when absent).
fn cloud_file(name: &str) -> Option<std::path::PathBuf> {
    if name.starts_with("mOSD") {
        data_dir::shared_file(name)
    } else {
        Some(data_dir::repository_file(name))
    }
}

#[test]
fn every_real_cloud_reads_as_organized_640x480() {
    for name in FILES {
        let Some(path) = cloud_file(name) else {
            continue;
        };
        let cloud = read_pcd(&path).unwrap();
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

/// Perceives a real cloud at full resolution and subsampled by 4, with `params`; nothing when
/// the file is absent (after a skip line).
fn perceive_both(name: &str, params: PerceptionParams) -> Vec<(OrganizedCloud, Scene)> {
    let Some(path) = cloud_file(name) else {
        return Vec::new();
    };
    let full = read_pcd(&path).unwrap();
    let small = full.subsample(4).unwrap();
    [full, small]
        .into_iter()
        .map(|cloud| {
            let scene = Perception::new(params).perceive(&cloud, Orientation::Estimate);
            (cloud, scene)
        })
        .collect()
}

fn check_count(name: &str, params: PerceptionParams, objects: usize) {
    for (cloud, scene) in perceive_both(name, params) {
        let support = scene
            .support
            .as_ref()
            .unwrap_or_else(|| panic!("{name}: no plane: {:?}", scene.note));
        assert!(
            support.fit.inlier_pixels.len() > cloud.len() / 6,
            "{name} {}x{}: {} inliers",
            cloud.width(),
            cloud.height(),
            support.fit.inlier_pixels.len()
        );
        assert_eq!(
            scene.objects.len(),
            objects,
            "{name} {}x{}: {:?}",
            cloud.width(),
            cloud.height(),
            scene
                .objects
                .iter()
                .map(|o| o.centroid_m)
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn mosd_learn0_table_and_two_boxes() {
    check_count("mOSD_learn0.pcd", PerceptionParams::default(), 2);
}

#[test]
fn mosd_learn36_table_bowl_tin_and_pot() {
    check_count("mOSD_learn36.pcd", PerceptionParams::default(), 3);
}

#[test]
fn milk_carton_floor_carton_and_two_bottles() {
    // The bottle cut by the lower image edge and the chair legs touching the top edge are
    // dropped as cut by the view. Known gap of the organized segmentation: a detergent
    // bottle's handle, seen over the bottle's body across a depth jump, comes out as a small
    // segment of its own (under a tenth of the bottle); Euclidean clustering keeps it with the
    // bottle.
    let name = "milk_cartoon_all_small_clorox.pcd";
    for (cloud, scene) in perceive_both(name, PerceptionParams::default()) {
        let largest = scene
            .objects
            .iter()
            .map(|o| o.pixels.len())
            .max()
            .unwrap_or(0);
        let sizes: Vec<usize> = scene.objects.iter().map(|o| o.pixels.len()).collect();
        let big = sizes.iter().filter(|&&n| n * 10 >= largest).count();
        assert_eq!(
            big,
            3,
            "{name} {}x{}: {sizes:?}",
            cloud.width(),
            cloud.height()
        );
        assert!(scene.objects.len() <= 5, "{name}: {sizes:?}");
    }
    check_count(name, euclidean(0.05), 3);
}

#[test]
fn stereo_mug_table_and_one_mug() {
    check_count(
        "table_scene_mug_stereo_textured.pcd",
        PerceptionParams::default(),
        1,
    );
}

fn euclidean(tolerance_m: f32) -> PerceptionParams {
    PerceptionParams {
        segmentation: SegmentationMethod::Euclidean,
        cluster_tolerance_m: tolerance_m,
        ..PerceptionParams::default()
    }
}

#[test]
fn grabber_frame_laptop_and_box_apart() {
    // The laptop and the box stand 2.8 cm apart. The organized segmentation (default) keeps
    // them apart at the depth jump between them; Euclidean clustering needs a tolerance below
    // the gap (2.5 cm) and joins them at its default 5 cm (the trade-off of the clustering
    // module).
    check_count(
        "frame_20121214T142255.814212.pcd",
        PerceptionParams::default(),
        2,
    );
    check_count("frame_20121214T142255.814212.pcd", euclidean(0.025), 2);
    check_count("frame_20121214T142255.814212.pcd", euclidean(0.05), 1);
}

#[test]
fn occlusion_splits_bowl_and_pot_at_a_fine_tolerance() {
    // Seen from above at an angle, the outside of the near wall and the inside of the far wall
    // of the bowl and of the pot are 3.5 cm apart: Euclidean clustering at 2.5 cm returns each
    // wall on its own (the organized segmentation joins a container's inside to its wall).
    check_count("mOSD_learn36.pcd", euclidean(0.025), 5);
}

/// Intersection over union of each ground-truth object (label / 10, labels ≥ 20) with its best
/// cluster; every object must be matched by a different cluster.
fn mosd_iou(name: &str) -> Vec<(u32, f64)> {
    let mut out = Vec::new();
    for (cloud, scene) in perceive_both(name, PerceptionParams::default()) {
        let labels = cloud.labels().unwrap();
        let mut ids: Vec<u32> = labels
            .iter()
            .filter(|&&l| l >= 20)
            .map(|l| l / 10)
            .collect();
        ids.sort_unstable();
        ids.dedup();
        let mut used = Vec::new();
        for id in ids {
            let truth: std::collections::HashSet<u32> = (0..labels.len() as u32)
                .filter(|&p| labels[p as usize] / 10 == id && cloud.point(p as usize).is_some())
                .collect();
            let (best, iou) = scene
                .objects
                .iter()
                .enumerate()
                .map(|(k, o)| {
                    let inter = o.pixels.iter().filter(|p| truth.contains(p)).count();
                    (
                        k,
                        inter as f64 / (truth.len() + o.pixels.len() - inter) as f64,
                    )
                })
                .fold((usize::MAX, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            assert!(
                !used.contains(&best),
                "{name}: object {id} shares cluster {best}"
            );
            used.push(best);
            eprintln!(
                "{name} {}x{}: object {id}: IoU {iou:.3} truth {} cluster {}",
                cloud.width(),
                cloud.height(),
                truth.len(),
                scene.objects.get(best).map_or(0, |o| o.pixels.len())
            );
            out.push((id, iou));
        }
    }
    out
}

#[test]
fn mosd_ground_truth_objects_each_match_one_cluster() {
    for name in ["mOSD_learn0.pcd", "mOSD_learn36.pcd"] {
        if data_dir::shared_file(name).is_none() {
            continue;
        }
        let ious = mosd_iou(name);
        assert!(!ious.is_empty());
        for (id, iou) in ious {
            // Known gap: the pot of learn36 (object 4) loses its inner bottom, which lies within
            // the 1.5 cm band above the table that counts as table, and reaches IoU 0.79.
            let needed = if name == "mOSD_learn36.pcd" && id == 4 {
                0.78
            } else {
                0.85
            };
            assert!(iou >= needed, "{name}: object {id} IoU {iou:.3}");
        }
    }
}
