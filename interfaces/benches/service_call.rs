//! Round trips of `call` between two Zenoh sessions over loopback TCP, against raw Zenoh
//! `get`/`reply` of the same payload sizes measured in the same run.
//!
//! Ids: `service_round_trip_<transport>/{raw,raw_shared,call}/<size>`, size `1KiB` (request
//! and reply of 1 KiB) or `depth_640x480` (a small trigger request, a 640x480 depth frame
//! reply, 614 KB), transport `shm` (implicit shared memory) or `tcp` (shared memory off).
//! `raw` copies the reply bytes per reply, `raw_shared` replies with shared bytes (no copy on
//! the server), `call` is the typed layer serving a shared frame.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use interfaces::service::{call, serve};
use interfaces::zenoh::Session;
use interfaces::zenoh::bytes::ZBytes;
use interfaces::zenoh::query::{ConsolidationMode, QueryTarget};
use interfaces::{CameraTrigger, DepthFrame, Intrinsics, Pose, ZenohOptions};
use tokio::runtime::Runtime;

const TIMEOUT: Duration = Duration::from_secs(5);

fn pair(rt: &Runtime, shm: bool) -> (Session, Session) {
    rt.block_on(async {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let server = ZenohOptions {
            listen: vec![endpoint.clone()],
            no_shared_memory: !shm,
            ..Default::default()
        }
        .open()
        .await
        .unwrap();
        let client = ZenohOptions {
            connect: vec![endpoint],
            no_shared_memory: !shm,
            ..Default::default()
        }
        .open()
        .await
        .unwrap();
        tokio::time::sleep(Duration::from_millis(500)).await;
        (server, client)
    })
}

fn depth_frame() -> DepthFrame {
    let depth: Vec<u16> = (0..640 * 480).map(|i| 600 + (i % 3000) as u16).collect();
    DepthFrame::from_depth_mm(
        640,
        480,
        &depth,
        Intrinsics::kinect(640, 480),
        Pose::IDENTITY,
    )
}

/// Raw Zenoh: a queryable that replies with `reply`; the client copies the reply out of the
/// payload, as a user of raw Zenoh would to own it. `reply` is either a copy of the bytes per
/// reply (`ZBytes::from(Vec)`) or, for the `raw_shared` ids, the same shared bytes each time
/// (`ZBytes::from(Bytes)`, no copy): the best raw Zenoh can do.
fn raw_queryable(
    rt: &Runtime,
    server: &Session,
    key: &'static str,
    reply: impl Fn() -> ZBytes + Send + 'static,
) {
    let queryable = rt
        .block_on(async { server.declare_queryable(key).await })
        .unwrap();
    rt.spawn(async move {
        while let Ok(query) = queryable.recv_async().await {
            query.reply(key, reply()).await.unwrap();
        }
    });
}

async fn raw_get(client: &Session, key: &str, payload: Vec<u8>) -> Vec<u8> {
    let replies = client
        .get(key)
        .payload(payload)
        .target(QueryTarget::BestMatching)
        .consolidation(ConsolidationMode::None)
        .timeout(TIMEOUT)
        .await
        .unwrap();
    let reply = replies.recv_async().await.unwrap();
    reply.result().unwrap().payload().to_bytes().into_owned()
}

/// A frame shared between the driver and its replies, serialized as the frame itself.
#[derive(Clone)]
struct LatestFrame(Arc<DepthFrame>);

impl serde::Serialize for LatestFrame {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

fn bench_transport(c: &mut Criterion, rt: &Runtime, shm: bool) {
    let transport = if shm { "shm" } else { "tcp" };
    let (server, client) = pair(rt, shm);
    let kib = vec![7u8; 1024];
    let frame = depth_frame();

    let raw_kib = kib.clone();
    raw_queryable(rt, &server, "bench/raw/kib", move || raw_kib.clone().into());
    let raw_depth = frame.depth_mm_le.to_vec();
    raw_queryable(rt, &server, "bench/raw/depth", move || {
        raw_depth.clone().into()
    });
    let shared_depth = frame.depth_mm_le.clone();
    raw_queryable(rt, &server, "bench/raw_shared/depth", move || {
        shared_depth.clone().into()
    });
    let _typed_kib = rt
        .block_on(serve(
            &server,
            "bench/typed/kib",
            |req: serde_bytes::ByteBuf| async move { Ok::<_, String>(req) },
        ))
        .unwrap();
    // The camera driver keeps its latest frame shared and serves it: the reply is encoded
    // from it, one copy of the depth bytes, as raw Zenoh's queryable copies its reply bytes.
    let served_frame = LatestFrame(Arc::new(frame.clone()));
    let _typed_depth = rt
        .block_on(serve(
            &server,
            "bench/typed/depth",
            move |_: CameraTrigger| {
                let f = served_frame.clone();
                async move { Ok::<_, String>(f) }
            },
        ))
        .unwrap();
    rt.block_on(async { tokio::time::sleep(Duration::from_millis(300)).await });

    let mut group = c.benchmark_group(format!("service_round_trip_{transport}"));
    group
        .sample_size(60)
        .measurement_time(Duration::from_secs(4));
    group.bench_function("raw/1KiB", |b| {
        b.iter(|| rt.block_on(raw_get(&client, "bench/raw/kib", kib.clone())))
    });
    group.bench_function("call/1KiB", |b| {
        let req = serde_bytes::ByteBuf::from(kib.clone());
        b.iter(|| {
            let rep: serde_bytes::ByteBuf = rt
                .block_on(call(&client, "bench/typed/kib", &req, TIMEOUT))
                .unwrap();
            black_box(rep)
        })
    });
    group.bench_function("raw/depth_640x480", |b| {
        b.iter(|| rt.block_on(raw_get(&client, "bench/raw/depth", vec![0u8; 8])))
    });
    group.bench_function("raw_shared/depth_640x480", |b| {
        b.iter(|| rt.block_on(raw_get(&client, "bench/raw_shared/depth", vec![0u8; 8])))
    });
    group.bench_function("call/depth_640x480", |b| {
        let trig = CameraTrigger::default();
        b.iter(|| {
            let rep: DepthFrame = rt
                .block_on(call(&client, "bench/typed/depth", &trig, TIMEOUT))
                .unwrap();
            black_box(rep)
        })
    });
    group.finish();

    // The same round trips in pairs, raw then typed, so both see the same load: the median of
    // the per-pair ratios is the overhead least disturbed by a shared machine's drift.
    let trig = CameraTrigger::default();
    let req = serde_bytes::ByteBuf::from(kib.clone());
    let mut kib_pairs = Vec::new();
    let mut depth_pairs = Vec::new();
    for _ in 0..PAIRS {
        // Alternate which goes first, so neither always follows the other's payload.
        let raw_first = kib_pairs.len() % 2 == 0;
        kib_pairs.push(rt.block_on(async {
            let raw = async {
                let t = Instant::now();
                black_box(raw_get(&client, "bench/raw/kib", kib.clone()).await);
                t.elapsed()
            };
            let typed = async {
                let t = Instant::now();
                let rep: serde_bytes::ByteBuf = call(&client, "bench/typed/kib", &req, TIMEOUT)
                    .await
                    .unwrap();
                black_box(rep);
                t.elapsed()
            };
            in_order(raw_first, raw, typed).await
        }));
        depth_pairs.push(rt.block_on(async {
            let raw = async {
                let t = Instant::now();
                black_box(raw_get(&client, "bench/raw/depth", vec![0u8; 8]).await);
                t.elapsed()
            };
            let typed = async {
                let t = Instant::now();
                let rep: DepthFrame = call(&client, "bench/typed/depth", &trig, TIMEOUT)
                    .await
                    .unwrap();
                black_box(rep);
                t.elapsed()
            };
            in_order(raw_first, raw, typed).await
        }));
    }
    report_pairs(&format!("{transport}/1KiB"), &kib_pairs);
    report_pairs(&format!("{transport}/depth_640x480"), &depth_pairs);
}

/// Runs the raw and the typed round trip one after the other, in the order asked; returns
/// their times as `(raw, typed)`.
async fn in_order(
    raw_first: bool,
    raw: impl Future<Output = Duration>,
    typed: impl Future<Output = Duration>,
) -> (Duration, Duration) {
    if raw_first {
        let r = raw.await;
        (r, typed.await)
    } else {
        let t = typed.await;
        (raw.await, t)
    }
}

/// Pairs measured per payload and transport.
const PAIRS: usize = 400;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn report_pairs(name: &str, pairs: &[(Duration, Duration)]) {
    let us = |d: &Duration| d.as_secs_f64() * 1e6;
    let raw = median(pairs.iter().map(|p| us(&p.0)).collect());
    let typed = median(pairs.iter().map(|p| us(&p.1)).collect());
    let ratio = median(pairs.iter().map(|p| us(&p.1) / us(&p.0)).collect());
    println!(
        "paired {name}: raw median {raw:.1} µs, call median {typed:.1} µs, median call/raw {ratio:.3} ({} pairs)",
        pairs.len()
    );
}

fn service_round_trips(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    bench_transport(c, &rt, true);
    bench_transport(c, &rt, false);
}

fn codec_depth_frame(c: &mut Criterion) {
    let frame = depth_frame();
    let bytes = interfaces::codec::encode(&frame).unwrap();
    let mut group = c.benchmark_group("codec_depth_640x480");
    group.bench_function("clone", |b| b.iter(|| black_box(frame.clone())));
    group.bench_function("encode", |b| {
        b.iter(|| black_box(interfaces::codec::encode(&frame).unwrap()))
    });
    group.bench_function("encode_zbytes", |b| {
        b.iter(|| black_box(interfaces::codec::encode_zbytes(&frame).unwrap()))
    });
    group.bench_function("decode", |b| {
        b.iter(|| black_box(interfaces::codec::decode::<DepthFrame>(&bytes).unwrap()))
    });
    let mut w = ZBytes::writer();
    for piece in bytes.chunks(65_000) {
        w.append(piece.to_vec().into());
    }
    let fragmented = w.finish();
    group.bench_function("decode_fragmented", |b| {
        b.iter(|| black_box(interfaces::codec::decode_zbytes::<DepthFrame>(&fragmented).unwrap()))
    });
    group.bench_function("gather_fragmented", |b| {
        b.iter(|| black_box(fragmented.to_bytes().into_owned()))
    });
    group.finish();
}

criterion_group!(benches, codec_depth_frame, service_round_trips);
criterion_main!(benches);
