//! A remote leaf halted while its tick is in flight sends the halt only after the tick's reply:
//! the process never sees a halt before the tick it cancels. Before, each request travelled on
//! its own and a `Timeout` that fired during a slow tick 0 sent the halt at once, so the halt
//! overtook tick 0 and the process had to remember halted runs it had never seen.
//!
//! The process here is a queryable in the test's own Zenoh session (no network) that answers
//! every tick after 300 ms and logs what it received and when it replied.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::{Arc, Mutex};
use std::time::Duration;

use executive::remote_leaf::{
    Announcement, PROTOCOL_VERSION, PortAnnouncement, RemoteLeafModel, TickReply, TickRequest,
};
use executive::{NodeStatus, Registry, TreeOptions};
use interfaces::{Keys, ZenohOptions};

/// How long the process takes to answer a tick.
const SLOW_TICK: Duration = Duration::from_millis(300);

const TREE: &str = r#"<root BTCPP_format="4"><BehaviorTree ID="HaltDuringTick">
    <Timeout msec="50"><Slow seconds="5"/></Timeout>
</BehaviorTree></root>"#;

fn model() -> RemoteLeafModel {
    RemoteLeafModel::from_announcement(&Announcement {
        v: PROTOCOL_VERSION,
        id: "Slow".into(),
        kind: "action".into(),
        description: "answers every tick after 300 ms".into(),
        process: "the test's queryable".into(),
        timeout_s: Some(5.0),
        poll_ms: None,
        ports: vec![PortAnnouncement {
            name: "seconds".into(),
            direction: "input".into(),
            type_name: "double".into(),
            default: None,
            description: String::new(),
        }],
    })
    .unwrap()
}

#[test]
fn the_halt_waits_for_the_reply_to_the_tick_in_flight() {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let log: Arc<Mutex<Vec<String>>> = Arc::default();
    let (outcome, log) = runtime.block_on(async {
        let keys = Keys::new("halt_in_flight").unwrap();
        let session = ZenohOptions::default().open().await.unwrap();
        let _token = session
            .liveliness()
            .declare_token(keys.node_model("Slow"))
            .await
            .unwrap();
        let queryable = session
            .declare_queryable(keys.node_tick("Slow"))
            .await
            .unwrap();
        let served = Arc::clone(&log);
        tokio::spawn(async move {
            while let Ok(query) = queryable.recv_async().await {
                let raw = query.payload().map(|p| p.to_bytes().into_owned());
                let request: TickRequest =
                    interfaces::codec::decode(&raw.unwrap_or_default()).unwrap();
                served
                    .lock()
                    .unwrap()
                    .push(format!("{} {} received", request.op, request.tick));
                let served = Arc::clone(&served);
                tokio::spawn(async move {
                    let status = if request.op == "halt" {
                        "halted"
                    } else {
                        tokio::time::sleep(SLOW_TICK).await;
                        "running"
                    };
                    let reply = TickReply {
                        v: PROTOCOL_VERSION,
                        run: request.run.clone(),
                        status: status.into(),
                        outputs: Default::default(),
                        reason: None,
                    };
                    served
                        .lock()
                        .unwrap()
                        .push(format!("{} {} replied", request.op, request.tick));
                    let bytes = interfaces::codec::encode(&reply).unwrap();
                    query.reply(query.key_expr().clone(), bytes).await.unwrap();
                });
            }
        });
        let mut registry = Registry::with_builtins();
        registry
            .register_remote(model(), session.clone(), &keys, None)
            .unwrap();
        let mut tree = registry.load_str(TREE, &TreeOptions::default()).unwrap();
        let outcome = tokio::time::timeout(Duration::from_secs(20), tree.run())
            .await
            .expect("the run ends");
        let log = log.lock().unwrap().clone();
        (outcome, log)
    });
    assert_eq!(outcome.status, NodeStatus::Failure, "{outcome:?}");
    assert_eq!(
        log,
        [
            "tick 0 received",
            "tick 0 replied",
            "halt 0 received",
            "halt 0 replied"
        ],
        "the halt must follow the reply to tick 0"
    );
}
