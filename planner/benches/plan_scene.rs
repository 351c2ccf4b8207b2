//! Grasp planning on a 5-object table scene seen by the simulator's 640x480 head camera: each
//! object in turn is the target, every other point an obstacle (tens of thousands of points).
//!
//! `cargo bench -p planner --bench plan_scene -- --warm-up-time 1 --measurement-time 3`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

#[path = "../tests/fixture/mod.rs"]
mod fixture;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use fixture::{Item, TABLE_Z_M, block, can, capture, head_camera, table_ii_object};
use interfaces::RobotGeometry;
use planner::{PlannerOptions, plan};

fn five_objects() -> Vec<Item> {
    vec![
        table_ii_object("cup", [0.45, -0.20], 0.3),
        table_ii_object("tea box", [0.50, 0.05], 1.1),
        table_ii_object("filter box", [0.62, -0.30], 0.2),
        block("cereal box", [0.72, 0.0], [0.20, 0.07, 0.30], 0.1),
        can("bottle", [0.40, 0.22], 0.04, 0.25),
    ]
}

fn bench(c: &mut Criterion) {
    let items = five_objects();
    let clouds = capture(&items, &head_camera(), 42);
    let geometry = RobotGeometry::cosero();
    let opts = PlannerOptions::default();
    let mut group = c.benchmark_group("plan_5_object_scene_640x480");
    for (i, item) in items.iter().enumerate() {
        let object = clouds[i].clone();
        let obstacles: Vec<[f32; 3]> = clouds
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .flat_map(|(_, c)| c.iter().copied())
            .collect();
        let p = plan(&object, &obstacles, TABLE_Z_M, &geometry, &opts).unwrap();
        eprintln!(
            "{}: {} object points, {} obstacle points, chosen {:?}, rejected {:?}",
            item.name,
            object.len(),
            obstacles.len(),
            p.chosen.map(|g| (g.kind, g.arm)),
            p.rejected
        );
        group.bench_with_input(BenchmarkId::from_parameter(item.name), &i, |b, _| {
            b.iter(|| {
                plan(
                    black_box(&object),
                    black_box(&obstacles),
                    TABLE_Z_M,
                    &geometry,
                    &opts,
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
