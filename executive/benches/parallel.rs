//! `parallel_10000_async_leaves`: one tick of a Parallel whose 10,000 async leaves are all
//! running (each awaits a notification), and the start-and-halt of all of them. Prints the
//! resident memory the tree with its 10,000 running futures adds.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use executive::{LeafContext, NodeModel, NodeStatus, Registry, Tree, TreeOptions};
use tokio::sync::Notify;

const LEAVES: usize = 10_000;

fn tree(notify: &Arc<Notify>) -> Tree {
    let mut registry = Registry::with_builtins();
    let n = Arc::clone(notify);
    registry
        .register_async(NodeModel::action("WaitForGo"), move |_ctx: LeafContext| {
            let n = Arc::clone(&n);
            async move { n.notified().await }
        })
        .unwrap();
    let mut xml = String::from(
        "<root BTCPP_format=\"4\"><BehaviorTree ID=\"P\"><Parallel success_count=\"-1\">",
    );
    for _ in 0..LEAVES {
        xml.push_str("<WaitForGo/>");
    }
    xml.push_str("</Parallel></BehaviorTree></root>");
    registry.load_str(&xml, &TreeOptions::default()).unwrap()
}

fn resident_kib() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .unwrap_or(0);
    pages * 4
}

fn parallel(c: &mut Criterion) {
    let notify = Arc::new(Notify::new());
    let before = resident_kib();
    let mut running = tree(&notify);
    assert_eq!(running.tick_once(), NodeStatus::Running);
    let after = resident_kib();
    println!(
        "parallel_10000_async_leaves: tree with {} running leaves adds about {} KiB resident ({} B per leaf)",
        LEAVES,
        after.saturating_sub(before),
        after.saturating_sub(before) * 1024 / LEAVES as u64
    );
    let mut group = c.benchmark_group("parallel");
    group.throughput(Throughput::Elements(LEAVES as u64));
    group.bench_function("parallel_10000_async_leaves", |b| {
        b.iter(|| assert_eq!(black_box(running.tick_once()), NodeStatus::Running))
    });
    let mut cycled = tree(&notify);
    group.sample_size(20);
    group.bench_function("parallel_10000_async_leaves_start_and_halt", |b| {
        b.iter(|| {
            assert_eq!(cycled.tick_once(), NodeStatus::Running);
            futures::executor::block_on(cycled.halt());
        })
    });
    group.finish();
}

criterion_group!(benches, parallel);
criterion_main!(benches);
