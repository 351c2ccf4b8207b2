//! Segmentation of touching, stacked and occluded objects on the 45 labelled mOSD learn scenes
//! of shared/data/mosd_learn (learn 0–16 boxes, 17–24 stacked boxes, 25–32 occluded objects,
//! 33–44 cylindrical objects), scored against their per-pixel labels: totals and categories
//! above floors a little below what the organized segmentation reaches, and one test per rule
//! on a named scene.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/data_dir.rs"]
mod data_dir;

use std::path::PathBuf;

use perception::{
    DropReason, OrganizedCloud, Orientation, Perception, PerceptionParams, Scene,
    SegmentationMethod, SegmentationScore, read_pcd, score_segmentation,
};

/// The mosd_learn folder, or `None` (after one "skipped" line naming the test) when the shared
/// data is absent.
fn learn_dir() -> Option<PathBuf> {
    data_dir::shared_file("mosd_learn/learn0.pcd")
        .and_then(|first| first.parent().map(std::path::Path::to_path_buf))
}

fn learn(dir: &std::path::Path, i: usize) -> OrganizedCloud {
    read_pcd(&dir.join(format!("learn{i}.pcd"))).unwrap()
}

fn params(method: SegmentationMethod) -> PerceptionParams {
    PerceptionParams {
        segmentation: method,
        ..PerceptionParams::default()
    }
}

fn perceive(cloud: &OrganizedCloud, method: SegmentationMethod) -> Scene {
    Perception::new(params(method)).perceive(cloud, Orientation::Estimate)
}

fn score(cloud: &OrganizedCloud, scene: &Scene) -> SegmentationScore {
    let valid: Vec<bool> = cloud.z().iter().map(|z| !z.is_nan()).collect();
    let segments: Vec<&[u32]> = scene.objects.iter().map(|o| o.pixels.as_slice()).collect();
    score_segmentation(cloud.labels().unwrap(), &valid, &segments)
}

fn score_of(cloud: &OrganizedCloud, method: SegmentationMethod) -> SegmentationScore {
    score(cloud, &perceive(cloud, method))
}

/// Matched objects, objects and the sum of best IoUs over scenes `range`, subsampled by `step`.
fn category(
    dir: &std::path::Path,
    range: std::ops::Range<usize>,
    step: usize,
) -> (usize, usize, f64) {
    let mut total = (0, 0, 0.0);
    for i in range {
        let mut cloud = learn(dir, i);
        if step > 1 {
            cloud = cloud.subsample(step).unwrap();
        }
        let s = score_of(&cloud, SegmentationMethod::Organized);
        total.0 += s.matched;
        total.1 += s.gt_objects();
        total.2 += s.best_iou.iter().map(|(_, v)| v).sum::<f64>();
    }
    total
}

const CATEGORIES: [(&str, std::ops::Range<usize>); 4] = [
    ("boxes", 0..17),
    ("stacked", 17..25),
    ("occluded", 25..33),
    ("cylinders", 33..45),
];

/// Floors (matched per category, total matched, mean best IoU) at one resolution.
fn check_floors(step: usize, floors: [usize; 4], matched: usize, mean_iou: f64) {
    let Some(dir) = learn_dir() else { return };
    let (mut all, mut objects, mut iou) = (0, 0, 0.0);
    for ((name, range), floor) in CATEGORIES.into_iter().zip(floors) {
        let (m, n, sum) = category(&dir, range, step);
        eprintln!(
            "{name}: {m}/{n} matched, mean best IoU {:.3}",
            sum / n as f64
        );
        assert!(m >= floor, "{name}: {m}/{n} matched, floor {floor}");
        (all, objects, iou) = (all + m, objects + n, iou + sum);
    }
    let mean = iou / objects as f64;
    eprintln!("total: {all}/{objects} matched, mean best IoU {mean:.3}");
    assert_eq!(objects, 112);
    assert!(all >= matched, "{all}/{objects} matched, floor {matched}");
    assert!(
        mean >= mean_iou,
        "mean best IoU {mean:.3}, floor {mean_iou}"
    );
}

#[test]
fn learn_scenes_meet_the_floors_at_640x480() {
    check_floors(1, [37, 17, 14, 35], 106, 0.90);
}

#[test]
fn learn_scenes_meet_the_floors_at_160x120() {
    check_floors(4, [36, 13, 14, 35], 102, 0.85);
}

/// Asserts that every ground-truth object of `score` is matched by its own segment.
fn all_apart(name: &str, score: &SegmentationScore) {
    assert_eq!(score.matched, score.gt_objects(), "{name}: {score:?}");
    assert_eq!(score.under, 0, "{name}: {score:?}");
}

#[test]
fn stacked_boxes_are_two_objects() {
    // learn20: a box standing on a larger box (they touch: 1 mm apart). Euclidean clustering
    // joins them; the concave fold between the lower box's top and the upper box's front
    // separates them.
    let Some(dir) = learn_dir() else {
        return;
    };
    let cloud = learn(&dir, 20);
    all_apart("learn20", &score_of(&cloud, SegmentationMethod::Organized));
    assert!(score_of(&cloud, SegmentationMethod::Euclidean).under >= 1);
}

#[test]
fn two_touching_cylinders_are_two_objects() {
    // learn42: two cylindrical objects side by side, touching (1 mm apart).
    let Some(dir) = learn_dir() else {
        return;
    };
    let cloud = learn(&dir, 42);
    all_apart("learn42", &score_of(&cloud, SegmentationMethod::Organized));
    assert!(score_of(&cloud, SegmentationMethod::Euclidean).under >= 1);
}

#[test]
fn a_box_top_is_not_taken_for_the_support() {
    // learn21: three stacked boxes, the lowest a wide flat box whose top face is a large
    // horizontal plane 6 cm above the table. The support is the table: no object pixel among
    // its inliers, every box above it and found.
    let Some(dir) = learn_dir() else {
        return;
    };
    let cloud = learn(&dir, 21);
    let scene = perceive(&cloud, SegmentationMethod::Organized);
    let labels = cloud.labels().unwrap();
    let support = scene.support.as_ref().unwrap();
    let on_objects = support
        .fit
        .inlier_pixels
        .iter()
        .filter(|&&p| labels[p as usize] >= 20)
        .count();
    assert!(
        on_objects * 1000 < support.fit.inlier_pixels.len(),
        "{on_objects} of {} inliers on objects",
        support.fit.inlier_pixels.len()
    );
    assert!(scene.objects.iter().all(|o| o.height_m > 0.05));
    all_apart("learn21", &score(&cloud, &scene));
}

#[test]
fn a_large_joined_cluster_is_split_not_dropped() {
    // learn16: three boxes, two of them stacked, all touching. Euclidean clustering makes one
    // cluster of the three (it covers two or more objects, or is dropped: no object matched);
    // the organized segmentation returns the three boxes and drops nothing that covers one.
    let Some(dir) = learn_dir() else {
        return;
    };
    let cloud = learn(&dir, 16);
    let euclidean = score_of(&cloud, SegmentationMethod::Euclidean);
    assert!(
        euclidean.under >= 1 || euclidean.matched == 0,
        "{euclidean:?}"
    );
    let scene = perceive(&cloud, SegmentationMethod::Organized);
    all_apart("learn16", &score(&cloud, &scene));
    let large: Vec<_> = scene
        .dropped
        .iter()
        .filter(|d| d.reason != DropReason::TooSmall)
        .collect();
    assert!(large.is_empty(), "{large:?}");
}

#[test]
fn objects_5_cm_apart_are_never_joined() {
    // learn13: three boxes, the third 4.8 cm from the first and 5.3 cm from the second (the
    // closest points of their labelled pixels). Euclidean clustering at its 5 cm tolerance
    // joins two of them through the points near the table.
    let Some(dir) = learn_dir() else {
        return;
    };
    let cloud = learn(&dir, 13);
    for step in [1, 4] {
        let c = if step == 1 {
            cloud.clone()
        } else {
            cloud.subsample(step).unwrap()
        };
        all_apart("learn13", &score_of(&c, SegmentationMethod::Organized));
    }
    assert!(score_of(&cloud, SegmentationMethod::Euclidean).under >= 1);
}
