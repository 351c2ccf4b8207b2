//! `RobotClock` over Zenoh: it starts from the driver's state, runs at the rate of the
//! published stamps, follows a simulator's jump at once (a sleeper wakes on it), and refuses to
//! start when no driver answers.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use executive::Clock;
use interfaces::{Keys, RobotState, ZenohOptions, codec, serve};
use serde::de::IgnoredAny;
use skills::{RobotClock, RobotLink, SkillError, Timeouts};

/// A robot clock running at twice the wall's from 100 s, plus the jumps added to `jumped_s`.
#[derive(Clone)]
struct FastRobot {
    start: Instant,
    jumped_s: Arc<Mutex<f64>>,
}

impl FastRobot {
    fn stamp_s(&self) -> f64 {
        100.0 + 2.0 * self.start.elapsed().as_secs_f64() + *self.jumped_s.lock().unwrap()
    }

    fn state(&self) -> RobotState {
        RobotState {
            stamp_s: self.stamp_s(),
            ..RobotState::default()
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_clock_runs_with_the_robot_stamps_and_follows_their_jumps() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("clocktest").unwrap();
    let robot = FastRobot {
        start: Instant::now(),
        jumped_s: Arc::new(Mutex::new(0.0)),
    };
    let answering = robot.clone();
    let _state = serve(&session, &keys.robot_state_query(), move |_: IgnoredAny| {
        let state = answering.state();
        async move { Ok::<_, String>(state) }
    })
    .await
    .unwrap();
    let publisher = session.declare_publisher(keys.robot_state()).await.unwrap();
    let publishing = robot.clone();
    let stream = tokio::spawn(async move {
        loop {
            let bytes = codec::encode(&publishing.state()).unwrap();
            publisher.put(bytes).await.unwrap();
            tokio::time::sleep(Duration::from_millis(25)).await;
        }
    });

    let link = RobotLink::new(session.clone(), keys, Timeouts::default());
    let clock = RobotClock::start(&link).await.unwrap();
    assert!(
        (clock.now_s() - robot.stamp_s()).abs() < 0.2,
        "starts at the robot's time: {} vs {}",
        clock.now_s(),
        robot.stamp_s()
    );

    // One robot second passes in about half a wall second once the rate is known.
    tokio::time::sleep(Duration::from_millis(400)).await;
    assert!((clock.rate() - 2.0).abs() < 0.3, "rate {}", clock.rate());
    let from = clock.now();
    let wall = Instant::now();
    tokio::time::timeout(
        Duration::from_secs(5),
        clock.sleep_until(from + Duration::from_secs(1)),
    )
    .await
    .expect("the sleep ended");
    assert!(clock.now() >= from + Duration::from_secs(1));
    assert!(
        wall.elapsed() >= Duration::from_millis(400),
        "slept {:?} for 1 s of a clock at twice the wall's",
        wall.elapsed()
    );

    // A simulator's command moves its clock by 30 s at once: a sleeper on it wakes with the
    // next state, and the rate is not thrown off.
    let jump_to = clock.now() + Duration::from_secs(20);
    let sleeper = tokio::spawn(clock.sleep_until(jump_to));
    tokio::time::sleep(Duration::from_millis(100)).await;
    assert!(!sleeper.is_finished());
    *robot.jumped_s.lock().unwrap() += 30.0;
    tokio::time::timeout(Duration::from_secs(2), sleeper)
        .await
        .expect("the sleeper woke on the jump")
        .unwrap();
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert!((clock.rate() - 2.0).abs() < 0.3, "rate {}", clock.rate());

    stream.abort();
    drop(clock);
    session.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn without_a_driver_the_clock_does_not_start_and_names_it() {
    let session = ZenohOptions::default().open().await.unwrap();
    let keys = Keys::new("clockless").unwrap();
    let timeouts = Timeouts {
        state: Duration::from_millis(300),
        ..Timeouts::default()
    };
    let link = RobotLink::new(session.clone(), keys, timeouts);
    let asked = Instant::now();
    let err = tokio::time::timeout(Duration::from_secs(5), RobotClock::start(&link))
        .await
        .expect("gave up within the state timeout")
        .unwrap_err();
    assert!(
        asked.elapsed() >= Duration::from_millis(300),
        "retried until the state timeout"
    );
    assert!(matches!(err, SkillError::Call { .. }), "{err}");
    assert_eq!(
        err.to_string(),
        "the robot driver: no service answers on `mantis/clockless/robot/state/query`"
    );
    session.close().await.unwrap();
}
