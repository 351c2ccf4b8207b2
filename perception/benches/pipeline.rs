//! Criterion benchmarks of each pipeline stage and of the whole pipeline, one thread, on the
//! real cloud mOSD_learn36 (estimated "up") at 640x480 and at 160x120 (every fourth pixel).
//!
//! `cargo bench -p perception --bench pipeline -- --warm-up-time 1 --measurement-time 3`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../tests/support/data_dir.rs"]
mod data_dir;

use criterion::{Criterion, criterion_group, criterion_main};
use perception::stages::{
    EuclideanClusterer, IntegralNormals, PlaneFinder, PointsAbove, describe as describe_object,
    points_above, support_hull,
};
use perception::{
    BaseFrame, NormalParams, Normals, OrganizedCloud, Orientation, Perception, PerceptionParams,
    read_pcd,
};

/// The benchmarks' cloud, from the shared research data.
fn learn36() -> std::path::PathBuf {
    data_dir::shared_file("mOSD_learn36.pcd")
        .expect("the perception benchmarks need mOSD_learn36.pcd (set MANTIS_SHARED_DATA)")
}

fn clouds() -> Vec<(&'static str, OrganizedCloud)> {
    let full = read_pcd(&learn36()).unwrap();
    let small = full.subsample(4).unwrap();
    vec![("640x480", full), ("160x120", small)]
}

/// Everything the later stages need, computed once.
struct Prepared {
    normals: Normals,
    base: BaseFrame,
    above: PointsAbove,
    fit: perception::PlaneFit,
}

fn prepare(cloud: &OrganizedCloud, params: &PerceptionParams) -> Prepared {
    let mut normals = Normals::default();
    IntegralNormals::new().estimate(cloud, &NormalParams::for_width(cloud.width()), &mut normals);
    let base = BaseFrame::resolve(Orientation::Estimate, &normals).unwrap();
    let fit = PlaneFinder::new()
        .find(cloud, &normals, &base, &params.roi_estimated, &params.plane)
        .unwrap();
    let hull = support_hull(cloud, &base, &fit);
    let mut above = PointsAbove::default();
    points_above(
        cloud,
        &base,
        &fit,
        &hull,
        &params.tabletop,
        params.roi_estimated.max_distance_m,
        &mut above,
    );
    Prepared {
        normals,
        base,
        above,
        fit,
    }
}

fn stages(c: &mut Criterion) {
    let params = PerceptionParams::default();
    for (name, cloud) in clouds() {
        let prepared = prepare(&cloud, &params);
        let mut estimator = IntegralNormals::new();
        let mut normals = Normals::default();
        let normal_params = NormalParams::for_width(cloud.width());
        c.bench_function(&format!("normals/{name}"), |b| {
            b.iter(|| estimator.estimate(&cloud, &normal_params, &mut normals))
        });
        let mut finder = PlaneFinder::new();
        let mut above = PointsAbove::default();
        c.bench_function(&format!("plane/{name}"), |b| {
            b.iter(|| {
                let base = BaseFrame::resolve(Orientation::Estimate, &prepared.normals).unwrap();
                let fit = finder
                    .find(
                        &cloud,
                        &prepared.normals,
                        &base,
                        &params.roi_estimated,
                        &params.plane,
                    )
                    .unwrap();
                let hull = support_hull(&cloud, &base, &fit);
                points_above(
                    &cloud,
                    &base,
                    &fit,
                    &hull,
                    &params.tabletop,
                    params.roi_estimated.max_distance_m,
                    &mut above,
                );
                above.len()
            })
        });
        let mut clusterer = EuclideanClusterer::new();
        let a = &prepared.above;
        c.bench_function(&format!("objects/{name}"), |b| {
            b.iter(|| {
                let labels = clusterer
                    .cluster(&a.x, &a.y, &a.z, params.cluster_tolerance_m)
                    .unwrap()
                    .to_vec();
                let mut members: Vec<Vec<u32>> = vec![Vec::new(); clusterer.component_count()];
                for (i, l) in labels.iter().enumerate() {
                    members[*l as usize].push(i as u32);
                }
                members
                    .iter()
                    .filter(|m| m.len() > 20)
                    .map(|m| describe_object(a, m, &prepared.fit, cloud.rgb()).height_m)
                    .sum::<f64>()
            })
        });
        let _ = prepared.base;
        let mut perception = Perception::new(params);
        c.bench_function(&format!("end_to_end/{name}"), |b| {
            b.iter(|| {
                perception
                    .perceive(&cloud, Orientation::Estimate)
                    .objects
                    .len()
            })
        });
    }
}

/// The normals' cost does not depend on the window radius.
fn normal_radius(c: &mut Criterion) {
    let cloud = read_pcd(&learn36()).unwrap();
    let mut estimator = IntegralNormals::new();
    let mut normals = Normals::default();
    for radius in [2usize, 8, 16] {
        let params = NormalParams {
            radius_px: radius,
            ..NormalParams::for_width(640)
        };
        c.bench_function(&format!("normals_radius/640x480/r{radius}"), |b| {
            b.iter(|| estimator.estimate(&cloud, &params, &mut normals))
        });
    }
}

criterion_group!(benches, stages, normal_radius);
criterion_main!(benches);
