//! The monitor publisher on an in-process Zenoh session: the structure is served, every
//! transition and blackboard write arrives in order, the outcome closes the run; a queue
//! too small for a tick drops (and counts) instead of blocking it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use executive::{
    MonitorOptions, MonitorPublisher, NodeStatus, Registry, TransitionLog, TreeOptions,
};
use interfaces::{
    BlackboardChange, Keys, NodeTransition, RunOutcome, TreeStructure, ZenohOptions, call, codec,
};

const XML: &str = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
    <Sequence>
      <Script code="n := 0"/>
      <Repeat num_cycles="2"><Sequence><Sleep msec="5"/><Script code="n += 1"/></Sequence></Repeat>
      <Fallback><ScriptCondition code="n > 5"/><AlwaysSuccess/></Fallback>
    </Sequence>
</BehaviorTree></root>"#;

async fn drain<T: serde::de::DeserializeOwned>(
    sub: &interfaces::zenoh::pubsub::Subscriber<
        interfaces::zenoh::handlers::FifoChannelHandler<interfaces::zenoh::sample::Sample>,
    >,
) -> Vec<T> {
    let mut out = Vec::new();
    while let Ok(Ok(s)) = tokio::time::timeout(Duration::from_millis(300), sub.recv_async()).await {
        out.push(codec::decode_zbytes(s.payload()).unwrap());
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_transition_arrives_in_order_with_the_structure_and_the_outcome() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("published").unwrap();
    let status = session
        .declare_subscriber(keys.executive_status())
        .await
        .unwrap();
    let board = session
        .declare_subscriber(keys.executive_blackboard())
        .await
        .unwrap();
    let outcome_sub = session
        .declare_subscriber(keys.executive_outcome())
        .await
        .unwrap();
    let mut tree = Registry::with_builtins()
        .load_str(XML, &TreeOptions::default())
        .unwrap();
    let options = MonitorOptions {
        run_id: Some(42),
        ..MonitorOptions::default()
    };
    let publisher = MonitorPublisher::start(&session, &keys, &tree, options)
        .await
        .unwrap();
    let log = TransitionLog::new();
    tree.attach_observer(Box::new(publisher.observer()));
    tree.attach_observer(Box::new(log.clone()));

    let structure: TreeStructure = call(
        &session,
        &keys.executive_structure(),
        &(),
        Duration::from_secs(2),
    )
    .await
    .unwrap();
    assert_eq!((structure.run_id, structure.tree_id.as_str()), (42, "Main"));
    assert_eq!(structure.nodes.len(), tree.len());
    assert!(
        interfaces::service::is_alive(&session, &keys.executive_alive(), Duration::from_secs(1))
            .await
    );

    let outcome = tree.run().await;
    let report = publisher
        .finish(&outcome, tree.clock().now())
        .await
        .unwrap();
    assert_eq!(report.dropped, 0);

    let transitions: Vec<NodeTransition> = drain(&status).await;
    let own = log.transitions();
    assert_eq!(transitions.len(), own.len());
    assert_eq!(report.transitions as usize, own.len());
    for (i, (t, o)) in transitions.iter().zip(&own).enumerate() {
        assert_eq!(t.sequence, i as u64);
        assert_eq!(t.run_id, 42);
        assert_eq!((t.uid, t.previous, t.status), (o.uid, o.previous, o.status));
        assert_eq!(t.path, o.path);
        assert_eq!(t.stamp_s, o.stamp.as_secs_f64());
    }
    assert!(
        transitions
            .iter()
            .any(|t| t.path == "ScriptCondition" && t.status == NodeStatus::Failure)
    );
    let writes: Vec<BlackboardChange> = drain(&board).await;
    let values: Vec<&str> = writes.iter().map(|w| w.value_json.as_str()).collect();
    assert_eq!(values, ["0", "1", "2"]);
    assert!(writes.iter().all(|w| w.key == "n" && w.scope == "/"));
    let outcomes: Vec<RunOutcome> = drain(&outcome_sub).await;
    assert_eq!(outcomes.len(), 1);
    assert_eq!(
        (outcomes[0].status, outcomes[0].dropped_messages),
        (NodeStatus::Success, 0)
    );
    assert!(
        !interfaces::service::is_alive(
            &session,
            &keys.executive_alive(),
            Duration::from_millis(300)
        )
        .await,
        "the token goes away when the publisher finishes"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_drops_and_counts_instead_of_blocking_the_tick() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("dropping").unwrap();
    let status = session
        .declare_subscriber(keys.executive_status())
        .await
        .unwrap();
    // 60 leaves of which 59 fail: about 240 transitions per tick, more than the queue holds.
    let mut xml = String::from(r#"<root BTCPP_format="4"><BehaviorTree ID="Wide"><Fallback>"#);
    for _ in 0..59 {
        xml.push_str("<AlwaysFailure/>");
    }
    xml.push_str("<AlwaysSuccess/></Fallback></BehaviorTree></root>");
    let mut tree = Registry::with_builtins()
        .load_str(&xml, &TreeOptions::default())
        .unwrap();
    let options = MonitorOptions {
        queue_capacity: 100,
        run_id: Some(1),
    };
    let publisher = MonitorPublisher::start(&session, &keys, &tree, options)
        .await
        .unwrap();
    tree.attach_observer(Box::new(publisher.observer()));
    let log = TransitionLog::new();
    tree.attach_observer(Box::new(log.clone()));
    assert_eq!(tree.tick_once(), NodeStatus::Success);
    let per_tick = log.transitions().len() as u64;
    assert!(per_tick > 100, "{per_tick}");
    assert_eq!(
        publisher.dropped(),
        per_tick,
        "the whole tick's batch is dropped"
    );
    let outcome = tree.run().await;
    let report = publisher
        .finish(&outcome, tree.clock().now())
        .await
        .unwrap();
    assert!(report.dropped >= 2 * per_tick, "{report:?}");
    assert_eq!(report.transitions, 0);
    let seen: Vec<NodeTransition> = drain(&status).await;
    assert!(seen.is_empty(), "{} arrived", seen.len());
}
