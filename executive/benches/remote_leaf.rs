//! A remote Python leaf against a local async leaf, in the same run:
//!
//! - `remote_leaf_tick_round_trip`: one tick request to examples/python_skill/skill.py over
//!   Zenoh on 127.0.0.1 and its reply (a `Countdown` of 0 s, which succeeds on its first tick),
//!   encoded and decoded as the executive does;
//! - `remote_leaf_tree_run`: a whole run of a tree whose one node is that remote leaf (its
//!   liveliness watch, the tick, the reply checked and its outputs written);
//! - `local_async_leaf_tree_run`: the same tree with a local async leaf that yields once.
//!
//! Needs the Python of the tests (`MANTIS_PYTHON`, else ~/.cache/mantis/venv); without it only
//! the local bench runs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use executive::remote_leaf::{PROTOCOL_VERSION, TickReply, TickRequest, WireValue};
use executive::{LeafContext, NodeModel, NodeStatus, Registry, TreeOptions};
use interfaces::{Keys, ZenohOptions};

const TREE: &str = r#"<root BTCPP_format="4"><BehaviorTree ID="One">
    <Countdown seconds="0" label="bench"/>
</BehaviorTree></root>"#;

/// The Python skill, killed when dropped.
struct Skill(Child);

impl Drop for Skill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MANTIS_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let venv = PathBuf::from(std::env::var_os("HOME")?).join(".cache/mantis/venv/bin/python");
    venv.exists().then_some(venv)
}

fn start_skill(python: &PathBuf, endpoint: &str) -> Skill {
    let script =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/python_skill/skill.py");
    let mut child = Command::new(python)
        .arg(script)
        .args(["--listen", endpoint, "--robot", "bench"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Python skill");
    let stdout = child.stdout.take().unwrap();
    let mut lines = BufReader::new(stdout).lines();
    // The skill prints this once it serves; its later lines (one per run) are drained.
    let first = lines.next().and_then(Result::ok).unwrap_or_default();
    assert!(first.starts_with("python skill: serving"), "{first}");
    std::thread::spawn(move || for _ in lines.map_while(Result::ok) {});
    Skill(child)
}

fn local_registry() -> Registry {
    let mut registry = Registry::with_builtins();
    let model = NodeModel::action("Countdown")
        .input_default::<f64>("seconds", "1.0", "")
        .input_default::<String>("label", "countdown", "")
        .output::<f64>("remaining_s", "")
        .output::<String>("message", "");
    registry
        .register_async(model, |ctx: LeafContext| async move {
            let seconds: f64 = ctx.input("seconds")?;
            tokio::task::yield_now().await;
            ctx.output("remaining_s", seconds)?;
            Ok::<_, executive::PortError>(())
        })
        .unwrap();
    registry
}

fn remote_leaf(c: &mut Criterion) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let mut group = c.benchmark_group("remote_leaf");

    let mut local = local_registry()
        .load_str(TREE, &TreeOptions::default())
        .unwrap();
    group.bench_function("local_async_leaf_tree_run", |b| {
        b.iter(|| assert_eq!(runtime.block_on(local.run()).status, NodeStatus::Success))
    });

    let Some(python) = python() else {
        eprintln!(
            "remote_leaf: no Python with eclipse-zenoh (MANTIS_PYTHON or the venv of .ci/run): remote benches skipped"
        );
        group.finish();
        return;
    };
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let _skill = start_skill(&python, &endpoint);
    let keys = Keys::new("bench").unwrap();
    let session = runtime
        .block_on(
            ZenohOptions {
                connect: vec![endpoint],
                ..ZenohOptions::default()
            }
            .open(),
        )
        .unwrap();
    let found = runtime.block_on(async {
        for _ in 0..50 {
            let d = executive::discover_remote_leaves(&session, &keys, Duration::from_secs(1))
                .await
                .unwrap();
            if !d.leaves.is_empty() {
                return d.leaves;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        panic!("the Python skill announced nothing");
    });
    let leaf = found.into_iter().next().unwrap();
    let mut registry = Registry::with_builtins();
    registry
        .register_remote(leaf, session.clone(), &keys, None)
        .unwrap();
    let mut remote = registry.load_str(TREE, &TreeOptions::default()).unwrap();

    let tick_key = keys.node_tick("Countdown");
    let mut run = 0u64;
    group.bench_function("remote_leaf_tick_round_trip", |b| {
        b.iter(|| {
            run += 1;
            let request = TickRequest {
                v: PROTOCOL_VERSION,
                op: "tick".into(),
                run: format!("bench-{run}"),
                tick: 0,
                inputs: [("seconds".to_string(), WireValue::Double(0.0))].into(),
            };
            let bytes = interfaces::codec::encode(&request).unwrap();
            let raw = runtime
                .block_on(interfaces::service::call_raw(
                    &session,
                    &tick_key,
                    bytes,
                    Duration::from_secs(5),
                ))
                .unwrap();
            let reply: TickReply = interfaces::codec::decode(&raw).unwrap();
            assert_eq!(reply.status, "success");
        })
    });
    group.bench_function("remote_leaf_tree_run", |b| {
        b.iter(|| assert_eq!(runtime.block_on(remote.run()).status, NodeStatus::Success))
    });
    group.finish();
    drop(remote);
    runtime.block_on(async { session.close().await }).unwrap();
}

criterion_group!(benches, remote_leaf);
criterion_main!(benches);
