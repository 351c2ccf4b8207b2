//! Frame rendering (ray casts, noise, colour) of the table-top scene of
//! `scenarios/pick_and_place.toml`, at 640x480 and 160x120, on one core.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use sim::{Scenario, Simulation};

fn table_top() -> Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/pick_and_place.toml");
    let scenario = Scenario::load(&path).unwrap();
    let mut sim = Simulation::new(&scenario, 7).unwrap();
    let r = sim.head(&interfaces::HeadCommand {
        pan_rad: 0.0,
        tilt_rad: 0.75,
    });
    assert!(r.outcome.is_reached());
    sim
}

fn bench(c: &mut Criterion) {
    let mut sim = table_top();
    c.bench_function("render_640x480", |b| b.iter(|| sim.render(640, 480)));
    c.bench_function("render_160x120", |b| b.iter(|| sim.render(160, 120)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
