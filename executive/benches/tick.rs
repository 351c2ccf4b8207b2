//! `tick_1001_nodes`: one complete tick of the 1001-node tree, without and with an observer
//! (the telemetry crate's `tick_watched` bench measures the monitor, recorder and Groot2).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use executive::{NodeStatus, Transition, TreeOptions};

#[path = "fixture/tree_1001.rs"]
mod tree_1001;

fn tick(c: &mut Criterion) {
    let (mut group, registry, xml) = tree_1001::tick_group(c, "tick");
    let options = TreeOptions::default();
    let mut counted = registry.load_str(&xml, &options).unwrap();
    let mut seen = 0u64;
    counted.attach_observer(Box::new(move |t: &Transition<'_>| {
        seen += 1;
        black_box((seen, t.uid, t.status));
    }));
    group.bench_function("tick_1001_nodes_observed", |b| {
        b.iter(|| assert_eq!(black_box(counted.tick_once()), NodeStatus::Success))
    });

    group.finish();
}

criterion_group!(benches, tick);
criterion_main!(benches);
