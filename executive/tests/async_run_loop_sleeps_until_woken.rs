//! The async tick loop: sleeps until a leaf's waker or a timer fires, follows a manual
//! (simulated) clock, ticks at a fixed rate on request, and stops on demand with cleanups.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fixture;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use executive::{
    LeafContext, LeafError, NodeModel, NodeStatus, Registry, RunOptions, Tree, TreeOptions,
    WallClock,
};
use fixture::{main_tree, rig};

fn assert_send<T: Send>() {}

#[test]
fn a_tree_can_move_to_another_task() {
    assert_send::<Tree>();
}

#[tokio::test]
async fn the_loop_wakes_only_when_a_leaf_or_a_timer_is_ready() {
    // Work waits on the tree's (manual) clock; the loop must not spin while it waits.
    let mut r = rig(
        r#"<Sequence><Work name="a" msec="1000"/><Sleep msec="500"/><Work name="b" msec="10"/></Sequence>"#,
    );
    let clock = r.clock.clone();
    let tree = tokio::spawn(async move {
        let outcome = r.tree.run().await;
        (outcome, r.tree.ticks())
    });
    for _ in 0..200 {
        tokio::time::sleep(Duration::from_millis(1)).await;
        clock.advance(Duration::from_millis(10));
        if tree.is_finished() {
            break;
        }
    }
    let (outcome, ticks) = tokio::time::timeout(Duration::from_secs(5), tree)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(outcome.status, NodeStatus::Success);
    assert!(
        outcome.elapsed >= Duration::from_millis(1510),
        "{:?}",
        outcome.elapsed
    );
    // one tick to start each waiting node and one when it is ready, not one per clock step
    assert!(
        ticks <= 8,
        "{ticks} ticks: the loop polled instead of sleeping"
    );
}

#[tokio::test]
async fn a_leaf_woken_by_a_channel_completes_the_run() {
    let (tx, rx) = tokio::sync::watch::channel(false);
    let mut registry = Registry::with_builtins();
    registry
        .register_async(
            NodeModel::condition("WaitForDoor"),
            move |_ctx: LeafContext| {
                let mut rx = rx.clone();
                async move {
                    rx.wait_for(|open| *open).await?;
                    Ok::<_, LeafError>(true)
                }
            },
        )
        .unwrap();
    let mut tree = registry
        .load_str(&main_tree("<WaitForDoor/>"), &TreeOptions::default())
        .unwrap();
    let run = tokio::spawn(async move { (tree.run().await, tree.ticks()) });
    tokio::time::sleep(Duration::from_millis(30)).await;
    tx.send(true).unwrap();
    let (outcome, ticks) = tokio::time::timeout(Duration::from_secs(5), run)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(outcome.status, NodeStatus::Success);
    assert_eq!(ticks, 2, "started, then woken once by the channel");
}

#[tokio::test]
async fn a_fixed_tick_rate_ticks_on_the_period() {
    let mut registry = Registry::with_builtins();
    registry
        .register_sync(NodeModel::condition("Never"), |_: &LeafContext| false)
        .unwrap();
    let mut tree = registry
        .load_str(
            &main_tree(r#"<Timeout msec="100"><KeepRunningUntilFailure><Inverter><Never/></Inverter></KeepRunningUntilFailure></Timeout>"#),
            &TreeOptions::default().with_clock(WallClock::new()),
        )
        .unwrap();
    let options = RunOptions {
        tick_period: Some(Duration::from_millis(20)),
    };
    let outcome = tree.run_until(options, std::future::pending()).await;
    assert_eq!(outcome.status, NodeStatus::Failure);
    // KeepRunningUntilFailure asks for an immediate re-tick; the fixed rate paces it instead
    // of spinning: at most one tick per 20 ms period (plus the first and the last).
    let periods = outcome.elapsed.as_millis() / 20;
    assert!(outcome.ticks >= 2, "{} ticks", outcome.ticks);
    assert!(
        u128::from(outcome.ticks) <= periods + 2,
        "{} ticks in {:?}",
        outcome.ticks,
        outcome.elapsed
    );
    assert!(outcome.elapsed >= Duration::from_millis(100));
}

#[tokio::test]
async fn stopping_a_run_halts_the_tree_and_awaits_cleanup() {
    let cleaned = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cleaned);
    let mut registry = Registry::with_builtins();
    registry
        .register_async(NodeModel::action("Drive"), move |ctx: LeafContext| {
            let flag = Arc::clone(&flag);
            async move {
                ctx.on_halt(async move {
                    tokio::time::sleep(Duration::from_millis(20)).await;
                    flag.store(true, Ordering::SeqCst);
                });
                std::future::pending::<()>().await;
            }
        })
        .unwrap();
    let mut tree = registry
        .load_str(&main_tree("<Drive/>"), &TreeOptions::default())
        .unwrap();
    let stop = tokio::time::sleep(Duration::from_millis(30));
    let outcome = tree.run_until(RunOptions::default(), stop).await;
    assert_eq!(outcome.status, NodeStatus::Failure);
    assert_eq!(
        outcome.reason.as_deref(),
        Some("stopped before the tree completed")
    );
    assert!(
        cleaned.load(Ordering::SeqCst),
        "the halt waited for the cleanup"
    );
    assert_eq!(tree.status(), NodeStatus::Idle);
}
