//! The simulator in real time (`Simulation::with_realtime`), served over an in-process Zenoh
//! session: a running arm move stopped by `cmd/stop` and one stopped by a newer command reply
//! `Stopped` with the pose actually reached, part-way along the line, and the stop's reply
//! comes after the stopped command's; a `ReactiveSequence` whose condition turns false halts
//! a running `ArmHome`, the arm stands still part-way, and the tree's halt completes only once
//! the robot stopped (no state after it shows the arm moving).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/state_samples.rs"]
mod state_samples;

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use executive::{NodeModel, NodeStatus, Registry, Resources, RunOptions, TreeOptions};
use interfaces::zenoh::Session;
use interfaces::{
    Arm, ArmCommand, CommandOutcome, CommandResult, HeadCommand, Keys, OrientationChange, Pose,
    RobotState, StopCause, StopCommand, ZenohOptions, call,
};
use skills::{RobotLink, Timeouts};

const T: Duration = Duration::from_secs(10);

fn realtime_sim() -> sim::Simulation {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/pick_and_place.toml");
    let scenario = sim::Scenario::load(&path).unwrap();
    sim::Simulation::new(&scenario, 7)
        .unwrap()
        .with_speed(1.0)
        .with_realtime(true)
}

fn distance(a: &Pose, b: &Pose) -> f64 {
    a.position
        .iter()
        .zip(b.position)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn moved(from: &Pose, by: [f64; 3]) -> Pose {
    let mut p = *from;
    for (c, d) in p.position.iter_mut().zip(by) {
        *c += d;
    }
    p
}

async fn state(session: &Session, keys: &Keys) -> RobotState {
    call(session, &keys.robot_state_query(), &(), T)
        .await
        .unwrap()
}

fn arm_move(target: Pose, speed_mps: f64) -> ArmCommand {
    ArmCommand {
        arm: Arm::Right,
        target,
        speed_mps,
        yaw: OrientationChange::AlongLine,
        pitch: OrientationChange::AtStart,
        guards: vec![],
    }
}

/// Sends `cmd` on `cmd/arm` in a task of its own: its reply and when it arrived.
fn spawn_arm(
    session: &Session,
    keys: &Keys,
    cmd: ArmCommand,
) -> tokio::task::JoinHandle<(CommandResult, Instant)> {
    let (session, key) = (session.clone(), keys.robot_cmd("arm"));
    tokio::spawn(async move {
        let r: CommandResult = call(&session, &key, &cmd, T).await.unwrap();
        (r, Instant::now())
    })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn stop_and_a_newer_command_stop_a_running_arm_move_part_way() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("realtime").unwrap();
    let _service = sim::serve(&session, &keys, realtime_sim()).await.unwrap();
    let start = state(&session, &keys).await.right.ee_pose;
    // 0.29 m at 0.1 m/s: 2.9 s.
    let target = moved(&start, [0.25, 0.0, 0.15]);

    let running = spawn_arm(&session, &keys, arm_move(target, 0.1));
    tokio::time::sleep(Duration::from_millis(800)).await;
    let during = state(&session, &keys).await.right.ee_pose;
    let stop: CommandResult = call(&session, &keys.robot_cmd("stop"), &StopCommand {}, T)
        .await
        .unwrap();
    let stop_at = Instant::now();
    let (stopped, stopped_at) = running.await.unwrap();
    assert_eq!(
        stopped.outcome,
        CommandOutcome::Stopped {
            by: StopCause::StopCommand
        },
        "{stopped:?}"
    );
    assert!(stop.outcome.is_reached(), "{stop:?}");
    // Each reply wakes its own task: on a loaded machine the task of the earlier reply can be
    // polled a little after the other, so the order is checked to within that.
    assert!(
        stopped_at <= stop_at + Duration::from_millis(50),
        "the stop's reply came before the stopped command's ({:?} earlier)",
        stopped_at - stop_at
    );
    let reached = stopped.state.right.ee_pose;
    let (done, left) = (distance(&start, &reached), distance(&reached, &target));
    println!(
        "stopped after {:.2} s of 2.9 s: {done:.3} m done, {left:.3} m left; state at 0.8 s: {:.3} m",
        stopped.duration_s,
        distance(&start, &during)
    );
    assert!(done > 0.03 && left > 0.1, "{done} m done, {left} m left");
    assert!(
        distance(&start, &during) > 0.02,
        "the state showed the arm part-way while it moved"
    );
    assert!((0.5..2.5).contains(&stopped.duration_s), "{stopped:?}");
    tokio::time::sleep(Duration::from_millis(200)).await;
    let still = state(&session, &keys).await.right.ee_pose;
    assert!(distance(&still, &reached) < 1e-6, "the arm moved on");
    assert!(distance(&stop.state.right.ee_pose, &reached) < 1e-6);

    // A newer command stops the running one where it is and starts from there: back towards
    // the start, 0.08 m at 0.1 m/s, stopped after 0.5 s.
    let running = spawn_arm(&session, &keys, arm_move(start, 0.1));
    tokio::time::sleep(Duration::from_millis(500)).await;
    let head: CommandResult = call(
        &session,
        &keys.robot_cmd("head"),
        &HeadCommand {
            pan_rad: 0.2,
            tilt_rad: 0.6,
        },
        T,
    )
    .await
    .unwrap();
    let (preempted, _) = running.await.unwrap();
    assert_eq!(
        preempted.outcome,
        CommandOutcome::Stopped {
            by: StopCause::NewerCommand
        }
    );
    assert!(head.outcome.is_reached(), "{head:?}");
    let back = preempted.state.right.ee_pose;
    let (back_done, back_left) = (distance(&back, &reached), distance(&back, &start));
    assert!(
        back_done > 0.02 && back_left > 0.01,
        "{back_done} m done, {back_left} m left"
    );
    assert!(distance(&head.state.right.ee_pose, &back) < 1e-6);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_reactive_sequence_halts_a_running_arm_motion_and_waits_for_the_stop() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("reactive").unwrap();
    let _service = sim::serve(&session, &keys, realtime_sim()).await.unwrap();
    let home = state(&session, &keys).await.right.ee_pose;
    let away = moved(&home, [0.25, 0.0, 0.15]);
    let out: CommandResult = call(&session, &keys.robot_cmd("arm"), &arm_move(away, 0.3), T)
        .await
        .unwrap();
    assert!(out.outcome.is_reached(), "{out:?}");

    let (_states, samples) =
        state_samples::record(&session, keys.robot_state(), |s| s.right.ee_pose).await;

    let keep_moving = Arc::new(AtomicBool::new(true));
    let flag = keep_moving.clone();
    let mut registry = Registry::with_builtins();
    skills::register(&mut registry).unwrap();
    registry
        .register_sync(NodeModel::condition("KeepMoving"), move |_ctx| {
            flag.load(Ordering::SeqCst)
        })
        .unwrap();
    let link = RobotLink::new(session.clone(), keys.clone(), Timeouts::default());
    let options = TreeOptions::default().with_resources(Resources::new().with(link));
    let xml = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main">
        <ReactiveSequence>
          <KeepMoving/>
          <ArmHome arm="right"/>
        </ReactiveSequence>
      </BehaviorTree>
    </root>"#;
    let mut tree = registry.load_str(xml, &options).unwrap();
    // ArmHome's first line runs 0.25 m at 0.3 m/s (0.83 s); the condition turns after 0.4 s.
    tokio::spawn(async move {
        tokio::time::sleep(Duration::from_millis(400)).await;
        keep_moving.store(false, Ordering::SeqCst);
    });
    let run = RunOptions {
        tick_period: Some(Duration::from_millis(20)),
    };
    let outcome = tree.run_until(run, std::future::pending::<()>()).await;
    let halted_at = Instant::now();
    assert_eq!(outcome.status, NodeStatus::Failure, "{outcome:?}");

    let end = state(&session, &keys).await.right.ee_pose;
    let (done, left) = (distance(&away, &end), distance(&end, &home));
    println!("halted part-way: {done:.3} m from the start, {left:.3} m from home");
    assert!(done > 0.03, "the arm had moved: {done} m");
    assert!(left > 0.1, "the arm stopped part-way: {left} m from home");
    tokio::time::sleep(Duration::from_millis(300)).await;
    let later = state(&session, &keys).await.right.ee_pose;
    assert!(
        distance(&later, &end) < 1e-6,
        "the arm moved after the halt"
    );
    let samples = samples.lock().unwrap();
    let moving: Vec<_> = samples
        .iter()
        .filter(|(_, p)| distance(p, &end) > 1e-4)
        .collect();
    assert!(
        moving.len() >= 10,
        "the state showed the arm moving: {}",
        moving.len()
    );
    assert!(
        moving.iter().all(|(at, _)| *at <= halted_at),
        "a state after the halt completed shows the arm elsewhere: the halt did not wait for the stop"
    );
}
