//! `tick_1001_nodes` beside the same tick watched: every transition converted to a message,
//! the monitor publisher attached, the publisher and the MCAP recorder, the Groot2 server.
//! The plain tick runs in the same process so that the ratios compare like with like.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use executive::{NodeStatus, Transition, Tree, TreeOptions};
use interfaces::{Keys, ZenohOptions};
use telemetry::{
    Groot2Options, Groot2Server, MonitorOptions, MonitorPublisher, RecordOptions, Recorder,
};

#[path = "../../executive/benches/fixture/tree_1001.rs"]
mod tree_1001;

fn tick(c: &mut Criterion) {
    let (mut group, registry, xml) = tree_1001::tick_group(c, "tick_watched");
    let options = TreeOptions::default();

    let mut transitions = 0u64;
    let mut messaged = registry.load_str(&xml, &options).unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let mut sequence = 0u64;
    messaged.attach_observer(Box::new(move |t: &Transition<'_>| {
        sequence += 1;
        let _ = tx.send(telemetry::monitoring::transition_message(t, 1, sequence));
    }));
    group.bench_function("tick_1001_nodes_observed_messages", |b| {
        b.iter(|| {
            assert_eq!(black_box(messaged.tick_once()), NodeStatus::Success);
            transitions += rx.try_iter().count() as u64;
        })
    });
    monitor_observer(&mut group, registry.load_str(&xml, &options).unwrap());
    monitored(
        &mut group,
        registry.load_str(&xml, &options).unwrap(),
        false,
    );
    monitored(&mut group, registry.load_str(&xml, &options).unwrap(), true);
    groot2(
        &mut group,
        registry.load_str(&xml, &options).unwrap(),
        &registry,
    );
    group.finish();
    black_box(transitions);
}

/// The monitor publisher's cost on the ticking thread: the observer records every
/// transition and hands the batch over at the end of the tick, but the queue is smaller than
/// one tick's batch, so every batch is dropped and the publishing task stays idle instead of
/// competing for the machine's two cores.
fn monitor_observer(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    mut tree: Tree,
) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let keys = Keys::new("bench-observer").unwrap();
    let options = MonitorOptions {
        queue_capacity: 1000,
        ..MonitorOptions::default()
    };
    let publisher = runtime.block_on(async {
        let session = ZenohOptions::default().open().await.unwrap();
        MonitorPublisher::start(&session, &keys, &tree, options)
            .await
            .unwrap()
    });
    tree.attach_observer(Box::new(publisher.observer()));
    group.bench_function("tick_1001_nodes_monitor_observer", |b| {
        b.iter(|| assert_eq!(black_box(tree.tick_once()), NodeStatus::Success))
    });
    assert!(publisher.dropped() > 0);
}

/// The tree with a monitor publisher (and the recorder) on an in-process Zenoh session; the
/// publishing and recording tasks run on a background runtime, the tick on the bench thread.
fn monitored(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    mut tree: Tree,
    record: bool,
) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let keys = Keys::new("bench").unwrap();
    let path = std::env::temp_dir().join(format!("mantis-bench-{}.mcap", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let (publisher, recorder) = runtime.block_on(async {
        let session = ZenohOptions::default().open().await.unwrap();
        let recorder = if record {
            Some(
                Recorder::start(&session, &keys, &path, RecordOptions::default())
                    .await
                    .unwrap(),
            )
        } else {
            None
        };
        let publisher = MonitorPublisher::start(&session, &keys, &tree, MonitorOptions::default())
            .await
            .unwrap();
        (publisher, recorder)
    });
    tree.attach_observer(Box::new(publisher.observer()));
    let name = if record {
        "tick_1001_nodes_monitored_recorded"
    } else {
        "tick_1001_nodes_monitored"
    };
    group.bench_function(name, |b| {
        b.iter(|| assert_eq!(black_box(tree.tick_once()), NodeStatus::Success))
    });
    let dropped = publisher.dropped();
    let outcome = runtime.block_on(tree.run());
    let report = runtime
        .block_on(publisher.finish(&outcome, tree.clock().now()))
        .unwrap();
    eprintln!(
        "{name}: published {} transitions, dropped {dropped} while ticking flat out",
        report.transitions
    );
    if let Some(recorder) = recorder {
        let summary = runtime.block_on(recorder.finish()).unwrap();
        eprintln!(
            "{name}: recorded {:?}, dropped {}",
            summary.counts, summary.dropped
        );
        let _ = std::fs::remove_file(&path);
    }
}

/// The tree with the Groot2 server attached (its task on a background runtime, no client):
/// the cost on the ticking thread of keeping the status buffer Groot2 polls.
fn groot2(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    mut tree: Tree,
    registry: &executive::Registry,
) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let server = (0..50)
        .find_map(|_| {
            let port = std::net::TcpListener::bind("127.0.0.1:0")
                .ok()?
                .local_addr()
                .ok()?
                .port();
            let options = Groot2Options {
                port,
                ..Groot2Options::default()
            };
            runtime
                .block_on(Groot2Server::start(&tree, registry, &options))
                .ok()
        })
        .expect("two free ports for the Groot2 server");
    tree.attach_observer(Box::new(server.observer()));
    group.bench_function("tick_1001_nodes_groot2", |b| {
        b.iter(|| assert_eq!(black_box(tree.tick_once()), NodeStatus::Success))
    });
    runtime.block_on(server.stop());
}

criterion_group!(benches, tick);
criterion_main!(benches);
