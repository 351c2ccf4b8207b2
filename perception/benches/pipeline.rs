//! Criterion benchmarks of each pipeline stage and of the whole pipeline on a real cloud.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../tests/support/data_dir.rs"]
mod data_dir;

use criterion::{Criterion, criterion_group, criterion_main};
use perception::{IntegralNormals, NormalParams, Normals, OrganizedCloud, read_pcd};

fn clouds() -> Vec<(&'static str, OrganizedCloud)> {
    let full = read_pcd(&data_dir::shared_file("mOSD_learn36.pcd")).unwrap();
    let small = full.subsample(4).unwrap();
    vec![("640x480", full), ("160x120", small)]
}

fn normals(c: &mut Criterion) {
    for (name, cloud) in clouds() {
        let mut estimator = IntegralNormals::new();
        let mut out = Normals::default();
        let params = NormalParams::for_width(cloud.width());
        c.bench_function(&format!("normals/{name}"), |b| {
            b.iter(|| estimator.estimate(&cloud, &params, &mut out))
        });
    }
}

criterion_group!(benches, normals);
criterion_main!(benches);
