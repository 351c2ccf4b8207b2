//! The monitor publisher on an in-process Zenoh session: the structure is served, every
//! transition and blackboard write arrives in order, the outcome closes the run; a queue
//! too small for a tick drops (and counts) instead of blocking it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::Duration;

use executive::{NodeStatus, Registry, TransitionLog, TreeOptions};
use interfaces::{
    BlackboardChange, Keys, NodeTransition, RunOutcome, TreeStructure, ZenohOptions, call, codec,
};
use telemetry::{MonitorOptions, MonitorPublisher};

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

/// A Fallback of 60 leaves of which 59 fail: about 240 transitions per tick.
fn wide_tree() -> executive::Tree {
    let mut xml = String::from(r#"<root BTCPP_format="4"><BehaviorTree ID="Wide"><Fallback>"#);
    for _ in 0..59 {
        xml.push_str("<AlwaysFailure/>");
    }
    xml.push_str("<AlwaysSuccess/></Fallback></BehaviorTree></root>");
    Registry::with_builtins()
        .load_str(&xml, &TreeOptions::default())
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_queue_drops_and_counts_instead_of_blocking_the_tick() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("dropping").unwrap();
    let status = session
        .declare_subscriber(keys.executive_status())
        .await
        .unwrap();
    // About 240 transitions per tick, more than the queue holds.
    let mut tree = wide_tree();
    let options = MonitorOptions {
        queue_capacity: 100,
        run_id: Some(1),
        max_transitions_per_s: None,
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

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_publishing_budget_drops_whole_ticks_beyond_its_rate() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("budgeted").unwrap();
    // Room for everything published: a full channel would hold the publishing task.
    let status = session
        .declare_subscriber(keys.executive_status())
        .with(interfaces::zenoh::handlers::FifoChannel::new(10_000))
        .await
        .unwrap();
    let mut tree = wide_tree();
    // A bucket of 1000 transitions refilled at 500 per second.
    let options = MonitorOptions {
        queue_capacity: 1000,
        run_id: Some(3),
        max_transitions_per_s: Some(500),
    };
    let publisher = MonitorPublisher::start(&session, &keys, &tree, options)
        .await
        .unwrap();
    tree.attach_observer(Box::new(publisher.observer()));
    let log = TransitionLog::new();
    tree.attach_observer(Box::new(log.clone()));
    let started = std::time::Instant::now();
    assert_eq!(tree.tick_once(), NodeStatus::Success);
    let per_tick = log.transitions().len() as u64;
    for _ in 1..20 {
        assert_eq!(tree.tick_once(), NodeStatus::Success);
        // Give the publishing task time to take each tick's batch on its own.
        tokio::time::sleep(Duration::from_millis(2)).await;
    }
    // The bucket refills: a tick after a pause is published again, after the dropped ones.
    tokio::time::sleep(Duration::from_millis(700)).await;
    assert_eq!(tree.tick_once(), NodeStatus::Success);
    let outcome = tree.run().await;
    let report = publisher
        .finish(&outcome, tree.clock().now())
        .await
        .unwrap();
    let elapsed = started.elapsed().as_secs_f64();
    let total = log.transitions().len() as u64;
    assert!(per_tick > 100, "{per_tick}");
    assert_eq!(report.transitions + report.dropped, total, "{report:?}");
    assert!(report.transitions >= per_tick, "{report:?}");
    let allowed = 1000.0 + 500.0 * elapsed;
    assert!(
        (report.transitions as f64) <= allowed,
        "{report:?} in {elapsed:.3} s: more than the budget of {allowed}"
    );
    assert_eq!(report.transitions % per_tick, 0, "whole ticks: {report:?}");
    let seen: Vec<NodeTransition> = drain(&status).await;
    assert_eq!(seen.len() as u64, report.transitions);
    assert!(
        seen.windows(2).any(|w| w[1].sequence > w[0].sequence + 1),
        "the receivers see the gap"
    );
}
