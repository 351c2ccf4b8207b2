//! Every `robot/state` a test session receives, with its arrival time.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::sync::{Arc, Mutex};
use std::time::Instant;

use interfaces::zenoh::Session;
use interfaces::zenoh::pubsub::Subscriber;
use interfaces::{RobotState, codec};

/// The samples so far: arrival time and what `pick` took from the state.
pub type Samples<T> = Arc<Mutex<Vec<(Instant, T)>>>;

/// Subscribes to `key` (a `robot/state` key) and records `pick(state)` of every state; keep
/// the subscriber while recording.
pub async fn record<T: Send + 'static>(
    session: &Session,
    key: String,
    pick: fn(&RobotState) -> T,
) -> (Subscriber<()>, Samples<T>) {
    let samples: Samples<T> = Arc::default();
    let sink = samples.clone();
    let subscriber = session
        .declare_subscriber(key)
        .callback(move |s| {
            if let Ok(state) = codec::decode::<RobotState>(&s.payload().to_bytes()) {
                sink.lock().unwrap().push((Instant::now(), pick(&state)));
            }
        })
        .await
        .unwrap();
    (subscriber, samples)
}
