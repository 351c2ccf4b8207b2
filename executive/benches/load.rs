//! `load_1001_nodes`: parse, validate and build the 1001-node tree from XML.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use executive::TreeOptions;

#[path = "fixture/tree_1001.rs"]
mod tree_1001;

fn load(c: &mut Criterion) {
    let registry = tree_1001::registry();
    let xml = tree_1001::xml();
    let options = TreeOptions::default();
    c.bench_function("load_1001_nodes", |b| {
        b.iter(|| {
            let tree = registry.load_str(black_box(&xml), &options).unwrap();
            assert_eq!(tree.len(), 1001);
            tree
        })
    });
}

criterion_group!(benches, load);
criterion_main!(benches);
