//! The robot interface over Zenoh in one process: commands through their queryables, state
//! and events published, frames streamed only while subscribed and rendered on trigger,
//! operator answers, and malformed requests answered with errors while the sim keeps serving.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::time::Duration;

use interfaces::service::call_raw;
use interfaces::{
    Arm, ArmCommand, CallError, CameraTrigger, CommandOutcome, CommandResult, DepthFrame,
    GripperAction, GripperCommand, HeadCommand, Keys, OperatorMessage, OrientationChange,
    RobotState, TorsoCommand, WorldEvent, ZenohOptions, call, codec,
};

const T: Duration = Duration::from_secs(5);

fn scene() -> sim::Simulation {
    common::sim(&format!(
        "{}{}",
        common::TABLE,
        r#"
[[object]]
name = "cup"
shape = { cylinder = { radius_m = 0.035, height_m = 0.10 } }
mass_kg = 0.2
colour = [200, 0, 0]
on = "table"
placement = { fixed = { x_m = 0.6, y_m = -0.2 } }

[[operator]]
topic = "door"
text = "take the left door"
when = "asked"

[[operator]]
topic = "start"
from = "referee"
text = "go"
when = { at = { time_s = 0.2 } }
"#
    ))
}

async fn arm(session: &interfaces::zenoh::Session, keys: &Keys, x: f64, z: f64) -> CommandResult {
    let cmd = ArmCommand {
        arm: Arm::Right,
        target: common::level(x, -0.2, z, 0.0),
        speed_mps: 0.2,
        yaw: OrientationChange::AlongLine,
        pitch: OrientationChange::AtStart,
        guards: vec![],
    };
    call(session, &keys.robot_cmd("arm"), &cmd, T)
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn zenoh_clients_drive_the_sim_through_its_queryables() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("simtest").unwrap();
    let service = sim::serve(&session, &keys, scene()).await.unwrap();
    let states = session
        .declare_subscriber(keys.robot_state())
        .await
        .unwrap();
    let events = session
        .declare_subscriber(keys.world_events())
        .await
        .unwrap();

    let torso: CommandResult = call(
        &session,
        &keys.robot_cmd("torso"),
        &TorsoCommand {
            lift_m: Some(0.405),
            yaw_rad: None,
        },
        T,
    )
    .await
    .unwrap();
    assert!(
        torso.outcome.is_reached() && torso.duration_s > 1.0,
        "{torso:?}"
    );
    let open: CommandResult = call(
        &session,
        &keys.robot_cmd("gripper"),
        &GripperCommand {
            arm: Arm::Right,
            action: GripperAction::Open { width_m: 0.11 },
        },
        T,
    )
    .await
    .unwrap();
    assert!(open.outcome.is_reached());
    for (x, z) in [(0.25, 0.805), (0.48, 0.805), (0.6, 0.805)] {
        assert!(arm(&session, &keys, x, z).await.outcome.is_reached());
    }
    let closed: CommandResult = call(
        &session,
        &keys.robot_cmd("gripper"),
        &GripperCommand {
            arm: Arm::Right,
            action: GripperAction::Close,
        },
        T,
    )
    .await
    .unwrap();
    assert!(closed.state.right.holding, "grasped over Zenoh");
    let lifted = arm(&session, &keys, 0.6, 0.9).await;
    assert!(lifted.outcome.is_reached() && lifted.state.right.holding);
    assert!(
        lifted.state.stamp_s > torso.state.stamp_s,
        "the clock advanced with the motions"
    );

    let state: RobotState = call(&session, &keys.robot_state_query(), &(), T)
        .await
        .unwrap();
    assert!(state.right.holding);
    let published = tokio::time::timeout(T, states.recv_async())
        .await
        .unwrap()
        .unwrap();
    let published: RobotState = codec::decode_zbytes(published.payload()).unwrap();
    assert!(published.stamp_s >= 0.0);
    let event = tokio::time::timeout(T, events.recv_async())
        .await
        .unwrap()
        .unwrap();
    let event: WorldEvent = codec::decode_zbytes(event.payload()).unwrap();
    assert_eq!(
        (event.kind.as_str(), event.subject.as_str()),
        ("grasped", "cup")
    );

    // Out of limits: a typed refusal naming the limit.
    let refused: CommandResult = call(
        &session,
        &keys.robot_cmd("head"),
        &HeadCommand {
            pan_rad: 9.0,
            tilt_rad: 0.0,
        },
        T,
    )
    .await
    .unwrap();
    assert!(
        matches!(refused.outcome, CommandOutcome::Refused { ref limit } if limit.contains("pan"))
    );
    // Malformed requests: error replies, and the sim keeps serving.
    let bad = call_raw(
        &session,
        &keys.robot_cmd("arm"),
        b"not cbor at all".to_vec(),
        T,
    )
    .await
    .unwrap_err();
    assert!(matches!(bad, CallError::BadRequest { .. }), "{bad}");
    let wrong = call::<_, CommandResult>(
        &session,
        &keys.robot_cmd("base"),
        &HeadCommand {
            pan_rad: 0.0,
            tilt_rad: 0.0,
        },
        T,
    )
    .await
    .unwrap_err();
    assert!(matches!(wrong, CallError::BadRequest { .. }), "{wrong}");
    let too_big = call::<_, DepthFrame>(
        &session,
        &keys.camera_trigger(),
        &CameraTrigger {
            resolution: Some((100_000, 10)),
        },
        T,
    )
    .await
    .unwrap_err();
    assert!(
        matches!(&too_big, CallError::Service { message, .. } if message.contains("resolution")),
        "{too_big}"
    );
    let still: CommandResult = call(
        &session,
        &keys.robot_cmd("head"),
        &HeadCommand {
            pan_rad: 0.0,
            tilt_rad: 0.8,
        },
        T,
    )
    .await
    .unwrap();
    assert!(still.outcome.is_reached());

    // On-demand frames.
    let frame: DepthFrame = call(
        &session,
        &keys.camera_trigger(),
        &CameraTrigger {
            resolution: Some((160, 120)),
        },
        T,
    )
    .await
    .unwrap();
    frame.validate().unwrap();
    assert_eq!((frame.width, frame.height), (160, 120));
    assert!(frame.depth_mm().iter().filter(|d| **d > 0).count() > 10_000);

    // The operator answers on the asked topic.
    let answer: OperatorMessage = call(
        &session,
        &keys.operator("door"),
        &OperatorMessage {
            from: "robot".into(),
            text: "which door?".into(),
        },
        T,
    )
    .await
    .unwrap();
    assert_eq!(answer.text, "take the left door");

    let score = service.with_simulation(|s| s.score());
    assert_eq!(score.penalties.iter().map(|p| p.count).sum::<usize>(), 0);
    // The score sheet over Zenoh, for a `mantis sim` in another process.
    let asked: sim::ScoreReport = call(&session, &keys.sim_score(), &(), T).await.unwrap();
    assert_eq!(asked, score);
    drop(service);
    session.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_stream_only_while_someone_subscribes() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("simstream").unwrap();
    let spoken = session
        .declare_subscriber(keys.operator("start"))
        .await
        .unwrap();
    let sim = scene().with_speed(1.0);
    let service = sim::serve(&session, &keys, sim).await.unwrap();
    let said = tokio::time::timeout(T, spoken.recv_async())
        .await
        .unwrap()
        .unwrap();
    let said: OperatorMessage = codec::decode_zbytes(said.payload()).unwrap();
    assert_eq!(
        (said.from.as_str(), said.text.as_str()),
        ("referee", "go"),
        "sent at 0.2 s simulated"
    );
    tokio::time::sleep(Duration::from_millis(300)).await;
    let rendered_unwatched = service.with_simulation(|s| s.frames_rendered());
    assert_eq!(rendered_unwatched, 0, "no subscriber, no frames");
    let frames = session
        .declare_subscriber(keys.camera_depth())
        .await
        .unwrap();
    let first = tokio::time::timeout(T, frames.recv_async())
        .await
        .unwrap()
        .unwrap();
    let first: DepthFrame = codec::decode_zbytes(first.payload()).unwrap();
    // Frames come on a 30 Hz schedule of the simulated clock; one rendered late (a loaded
    // machine) is stamped late, so judge the mean interval over several frames.
    let mut last = first.clone();
    for _ in 0..5 {
        let next = tokio::time::timeout(T, frames.recv_async())
            .await
            .unwrap()
            .unwrap();
        let next: DepthFrame = codec::decode_zbytes(next.payload()).unwrap();
        assert!(next.sequence > last.sequence && next.stamp_s > last.stamp_s);
        last = next;
    }
    let mean_s = (last.stamp_s - first.stamp_s) / 5.0;
    assert!(
        mean_s >= 0.95 / 30.0,
        "simulated 30 Hz: mean interval {mean_s} s from {} to {}",
        first.stamp_s,
        last.stamp_s
    );
    assert!(first.rgb.is_some());
    drop(frames);
    drop(service);
    session.close().await.unwrap();
}
