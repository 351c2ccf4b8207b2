//! An unorganized cloud (`HEIGHT 1`, as a filtered cloud is saved) is re-projected into an image
//! and perceived: the same objects as in the organized capture it was made from.
//!
//! The unorganized file is written at test time from `testdata/pcl/milk_cartoon_all_small_clorox.pcd`
//! (PCL's test cloud, BSD-3-Clause) by dropping its invalid points, as PCL's
//! `removeNaNFromPointCloud` does.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use perception::{Orientation, Perception, PerceptionParams, Scene, read_pcd};

fn testdata(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../testdata/pcl")
        .join(name)
}

/// Writes the valid points of `cloud` as an ASCII PCD of one row.
fn write_unorganized(cloud: &perception::OrganizedCloud, path: &Path) -> usize {
    let rgb = cloud.rgb().expect("the test cloud has colour");
    let mut body = String::new();
    let mut n = 0;
    for (i, &[r, g, b]) in rgb.iter().enumerate() {
        let (x, y, z) = (cloud.x()[i], cloud.y()[i], cloud.z()[i]);
        if z.is_nan() {
            continue;
        }
        let packed = (u32::from(r) << 16) | (u32::from(g) << 8) | u32::from(b);
        writeln!(body, "{x} {y} {z} {packed}").unwrap();
        n += 1;
    }
    let header = format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n\
         TYPE F F F U\nCOUNT 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA ascii\n"
    );
    std::fs::write(path, header + &body).unwrap();
    n
}

fn perceive(cloud: &perception::OrganizedCloud) -> Scene {
    Perception::new(PerceptionParams::default()).perceive(cloud, Orientation::Estimate)
}

#[test]
fn an_unorganized_cloud_yields_the_objects_of_the_organized_one() {
    let organized = read_pcd(&testdata("milk_cartoon_all_small_clorox.pcd")).unwrap();
    let path = std::env::temp_dir().join(format!(
        "mantis_unorganized_{}_milk_cartoon.pcd",
        std::process::id()
    ));
    let points = write_unorganized(&organized, &path);
    let reprojected = read_pcd(&path);
    std::fs::remove_file(&path).ok();
    let reprojected = reprojected.unwrap();
    assert!(points > 100_000, "{points} valid points");
    assert!(reprojected.height() > 1, "re-projected into an image");

    let (a, b) = (perceive(&organized), perceive(&reprojected));
    assert!(!a.objects.is_empty(), "{:?}", a.note);
    assert_eq!(
        a.objects.len(),
        b.objects.len(),
        "organized {} objects, unorganized {} ({:?})",
        a.objects.len(),
        b.objects.len(),
        b.note
    );
    // Each object of the organized capture has one in the re-projected cloud within 2 cm
    // (centroid, estimated base frame) and of about its height.
    for o in &a.objects {
        let nearest = b
            .objects
            .iter()
            .min_by(|p, q| {
                distance(p.centroid_m, o.centroid_m)
                    .total_cmp(&distance(q.centroid_m, o.centroid_m))
            })
            .unwrap();
        let d = distance(nearest.centroid_m, o.centroid_m);
        assert!(
            d < 0.02,
            "object at {:?}: nearest {d:.3} m away",
            o.centroid_m
        );
        assert!(
            (nearest.height_m - o.height_m).abs() < 0.02,
            "heights {} and {}",
            o.height_m,
            nearest.height_m
        );
    }
}

#[test]
fn an_unorganized_cloud_behind_the_camera_is_an_error_naming_the_file_once() {
    let path = std::env::temp_dir().join(format!("mantis_behind_{}.pcd", std::process::id()));
    std::fs::write(
        &path,
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n\
         POINTS 3\nDATA ascii\n0 0 -1\n0.1 0 -1\n0 0.1 -1\n",
    )
    .unwrap();
    let err = read_pcd(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).ok();
    let name = path.display().to_string();
    assert_eq!(err.matches(&name).count(), 1, "{err}");
    assert!(err.contains("in front of the camera"), "{err}");
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
