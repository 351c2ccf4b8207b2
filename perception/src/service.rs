//! The perception service on Zenoh.
//!
//! - Subscribes to the robot's depth frames (`Keys::camera_depth`). The subscriber only parks
//!   the newest frame in a one-slot mailbox; a frame still parked when a newer one arrives is
//!   dropped and counted (latest frame wins, nothing queues).
//! - A worker perceives each parked frame, updates the tracker and publishes the tracked scene,
//!   without points, on `Keys::perception_objects`.
//! - Serves `Keys::perception_query` ([`PerceptionQuery`]): the latest scene, or with `fresh`
//!   a frame triggered now on `Keys::camera_trigger` with an explicit timeout; each object's
//!   points and pixels when `with_points`. While something subscribes to
//!   `Keys::perception_input` (a recorder), each triggered frame is put there with the query's
//!   settings ([`PerceptionInput`]), so that `mantis replay --perception` can perceive it again.
//!
//! Both paths run a [`crate::Perceiver`]: the pipeline and the tracker.
//!
//! A frame that cannot be decoded or perceived yields a scene whose `note` says why; the
//! service keeps serving.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use interfaces::codec::CodecError;
use interfaces::topics::{self, TopicPublisher};
use interfaces::zenoh::Session;
use interfaces::{
    BaseBox, CameraTrigger, DepthFrame, Keys, PerceptionInput, PerceptionQuery, PointSet,
    SceneObjects, service,
};
use tokio::sync::Notify;

use crate::perceiver::{Perceiver, Tracking, note_scene};
use crate::pipeline::PerceptionParams;
use crate::tracker::TrackerParams;

/// How the service runs.
#[derive(Debug, Clone)]
pub struct ServiceConfig {
    /// Key expressions of the robot.
    pub keys: Keys,
    /// Pipeline parameters.
    pub params: PerceptionParams,
    /// Tracker parameters.
    pub tracker: TrackerParams,
    /// How long a `fresh` query waits for the camera trigger.
    pub trigger_timeout: Duration,
    /// Subscribe to the camera stream. Off, the service perceives only the frames `fresh`
    /// queries trigger (and publishes their scenes): what an in-process run needs, since the
    /// camera then renders nothing nobody asked for.
    pub subscribe: bool,
}

impl ServiceConfig {
    /// Defaults for the robot of `keys`.
    pub fn new(keys: Keys) -> Self {
        ServiceConfig {
            keys,
            params: Self::default_params(),
            tracker: TrackerParams::default(),
            trigger_timeout: Duration::from_secs(2),
            subscribe: true,
        }
    }
}

impl ServiceConfig {
    /// The pipeline parameters the service runs with by default (the organized segmentation;
    /// `mantis run --segmentation euclidean` and `mantis perception --segmentation euclidean`
    /// select the seed paper's clustering); `mantis replay --perception` perceives recorded
    /// frames again with the same.
    pub fn default_params() -> PerceptionParams {
        PerceptionParams::default()
    }
}

/// The service could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StartError {
    /// A subscriber, publisher or queryable could not be declared.
    #[error("cannot declare `{key}`: {message}")]
    Declare {
        /// The key expression.
        key: String,
        /// Zenoh's message.
        message: String,
    },
}

/// State shared by the subscriber, the worker and the queryable.
#[derive(Debug)]
struct Shared {
    engine: Mutex<Perceiver>,
    mailbox: Mutex<Option<DepthFrame>>,
    wake: Notify,
    dropped: AtomicU64,
    /// Frames whose perception failed (a panic in the pipeline), each logged and answered with
    /// a note scene.
    failed: AtomicU64,
    /// The latest scene, with points.
    latest: Mutex<Option<SceneObjects>>,
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    // A panic while holding the lock cannot leave these values half-updated in a way that
    // matters (each is replaced whole), so a poisoned lock is used as it is.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A running perception service; dropping it stops everything.
#[derive(Debug)]
pub struct PerceptionService {
    shared: Arc<Shared>,
    worker: tokio::task::JoinHandle<()>,
    _subscriber: Option<interfaces::zenoh::pubsub::Subscriber<()>>,
    _query: service::Service,
}

impl Drop for PerceptionService {
    fn drop(&mut self) {
        self.worker.abort();
    }
}

impl PerceptionService {
    /// Frames dropped so far because a newer one arrived first.
    pub fn dropped_frames(&self) -> u64 {
        self.shared.dropped.load(Ordering::Relaxed)
    }

    /// Frames whose perception failed so far (each logged, and answered with a note scene).
    pub fn failed_frames(&self) -> u64 {
        self.shared.failed.load(Ordering::Relaxed)
    }
}

/// Starts the service on `session` (inside a tokio runtime).
pub async fn start(
    session: &Session,
    config: ServiceConfig,
) -> Result<PerceptionService, StartError> {
    let keys = config.keys.clone();
    let shared = Arc::new(Shared {
        engine: Mutex::new(Perceiver::new(config.params, config.tracker)),
        mailbox: Mutex::new(None),
        wake: Notify::new(),
        dropped: AtomicU64::new(0),
        failed: AtomicU64::new(0),
        latest: Mutex::new(None),
    });
    let declared = |e: topics::DeclareError| StartError::Declare {
        key: e.key,
        message: e.message,
    };
    let publisher = topics::PERCEPTION_OBJECTS
        .publisher(session, &keys)
        .await
        .map_err(declared)?;
    let inbox = shared.clone();
    let subscriber = if config.subscribe {
        let s = topics::CAMERA_DEPTH
            .subscribe(session, &keys, move |frame| park(&inbox, frame))
            .await
            .map_err(declared)?;
        Some(s)
    } else {
        None
    };
    let input_publisher = topics::PERCEPTION_INPUT
        .publisher(session, &keys)
        .await
        .map_err(declared)?;
    let input_publisher = Arc::new(input_publisher);
    let publisher = Arc::new(publisher);
    let fresh_publisher = publisher.clone();
    let worker_state = shared.clone();
    let worker = tokio::spawn(async move {
        loop {
            worker_state.wake.notified().await;
            let Some(frame) = lock(&worker_state.mailbox).take() else {
                continue;
            };
            let state = worker_state.clone();
            let input = PerceptionInput {
                frame,
                support: None,
                exclude: Vec::new(),
                region: None,
            };
            let processed =
                tokio::task::spawn_blocking(move || process(&state, &input, Tracking::Tracked))
                    .await;
            let scene = settle(&worker_state, "a streamed frame", processed);
            publish(&publisher, &scene).await;
        }
    });
    let query_state = shared.clone();
    let query_session = session.clone();
    let query_keys = keys.clone();
    let timeout = config.trigger_timeout;
    let query = topics::PERCEPTION_QUERY
        .serve(session, &keys, move |request: PerceptionQuery| {
            let state = query_state.clone();
            let session = query_session.clone();
            let keys = query_keys.clone();
            let publisher = fresh_publisher.clone();
            let input_publisher = input_publisher.clone();
            async move {
                let (fresh, with_points) = (request.fresh, request.with_points);
                let scene =
                    answer(&state, &session, &keys, &input_publisher, request, timeout).await;
                if fresh {
                    publish(&publisher, &scene).await;
                }
                Ok::<_, String>(if with_points {
                    scene
                } else {
                    without_points(&scene)
                })
            }
        })
        .await
        .map_err(|e| StartError::Declare {
            key: e.key,
            message: e.message,
        })?;
    Ok(PerceptionService {
        shared,
        worker,
        _subscriber: subscriber,
        _query: query,
    })
}

/// Publishes a scene without its points.
async fn publish(publisher: &TopicPublisher<SceneObjects>, scene: &SceneObjects) {
    if let Err(e) = publisher.put(&without_points(scene)).await {
        tracing::warn!(error = %e, "cannot publish the scene");
    }
}

/// Parks a frame in the mailbox, counting the one it replaces; undecodable payloads are parked
/// as a note.
fn park(shared: &Shared, frame: Result<DepthFrame, CodecError>) {
    let frame = match frame {
        Ok(frame) => frame,
        Err(e) => {
            tracing::warn!(error = %e, "undecodable depth frame");
            let scene = note_scene(
                format!("undecodable depth frame: {e}"),
                shared.dropped.load(Ordering::Relaxed),
            );
            *lock(&shared.latest) = Some(scene);
            return;
        }
    };
    if lock(&shared.mailbox).replace(frame).is_some() {
        shared.dropped.fetch_add(1, Ordering::Relaxed);
    }
    shared.wake.notify_one();
}

/// Perceives `input` (its frame with the query's settings), tracks its objects and stores the
/// scene (with points) as the latest.
fn process(shared: &Shared, input: &PerceptionInput, tracking: Tracking) -> SceneObjects {
    let dropped = shared.dropped.load(Ordering::Relaxed);
    let mut scene = lock(&shared.engine).perceive(input, tracking);
    scene.dropped_frames = dropped;
    *lock(&shared.latest) = Some(scene.clone());
    scene
}

/// The scene of a frame processed on a blocking thread; when its perception failed (panicked),
/// a note scene that says so, stored as the latest, with the failure counted and logged.
fn settle(
    shared: &Shared,
    what: &str,
    processed: Result<SceneObjects, tokio::task::JoinError>,
) -> SceneObjects {
    match processed {
        Ok(scene) => scene,
        Err(e) => {
            let failed = shared.failed.fetch_add(1, Ordering::Relaxed) + 1;
            tracing::error!(failed, error = %e, "perception of {what} failed");
            let scene = note_scene(
                format!("perception of {what} failed: {e}"),
                shared.dropped.load(Ordering::Relaxed),
            );
            *lock(&shared.latest) = Some(scene.clone());
            scene
        }
    }
}

/// Puts a triggered frame with its query's settings on `perception/input` when something
/// subscribes there; a failure only warns (the query is answered all the same).
async fn publish_input(publisher: &TopicPublisher<PerceptionInput>, input: &PerceptionInput) {
    if !publisher.is_watched().await {
        return;
    }
    if let Err(e) = publisher.put(input).await {
        tracing::warn!(error = %e, "cannot publish the perceived frame");
    }
}

fn without_points(scene: &SceneObjects) -> SceneObjects {
    let mut s = scene.clone();
    s.other_points = PointSet::default();
    for o in &mut s.objects {
        o.points = PointSet::default();
        o.pixels = Default::default();
    }
    s
}

/// Answers one query.
async fn answer(
    shared: &Arc<Shared>,
    session: &Session,
    keys: &Keys,
    input_publisher: &TopicPublisher<PerceptionInput>,
    request: PerceptionQuery,
    timeout: Duration,
) -> SceneObjects {
    let bad_box = |b: &BaseBox| {
        !(0..3)
            .all(|k| b.min_m[k].is_finite() && b.max_m[k].is_finite() && b.min_m[k] <= b.max_m[k])
    };
    if let Some(b) = request.region.as_ref().filter(|b| bad_box(b)) {
        return note_scene(
            format!(
                "bad query: region min_m {:?} .. max_m {:?} must be finite with each min at \
                 most its max",
                b.min_m, b.max_m
            ),
            shared.dropped.load(Ordering::Relaxed),
        );
    }
    if let Some((i, b)) = request.exclude.iter().enumerate().find(|(_, b)| bad_box(b)) {
        return note_scene(
            format!(
                "bad query: exclude[{i}] min_m {:?} .. max_m {:?} must be finite with each \
                 min at most its max",
                b.min_m, b.max_m
            ),
            shared.dropped.load(Ordering::Relaxed),
        );
    }
    if let Some(band) = request.support
        && !(band.min_height_m.is_finite()
            && band.max_height_m.is_finite()
            && band.min_height_m < band.max_height_m)
    {
        return note_scene(
            format!(
                "bad query: support band min_height_m {} .. max_height_m {} must be finite \
                 with min below max",
                band.min_height_m, band.max_height_m
            ),
            shared.dropped.load(Ordering::Relaxed),
        );
    }
    if request.fresh {
        let trigger = CameraTrigger { resolution: None };
        match topics::CAMERA_TRIGGER
            .call(session, keys, &trigger, timeout)
            .await
        {
            Ok(frame) => {
                let input = PerceptionInput {
                    frame,
                    support: request.support,
                    exclude: request.exclude,
                    region: request.region,
                };
                publish_input(input_publisher, &input).await;
                let state = shared.clone();
                let processed = tokio::task::spawn_blocking(move || {
                    process(&state, &input, Tracking::Measured)
                })
                .await;
                settle(shared, "the triggered frame", processed)
            }
            Err(e) => note_scene(
                format!("no fresh frame: {e}"),
                shared.dropped.load(Ordering::Relaxed),
            ),
        }
    } else {
        lock(&shared.latest).clone().unwrap_or_else(|| {
            note_scene(
                format!("no depth frame received yet on `{}`", keys.camera_depth()),
                shared.dropped.load(Ordering::Relaxed),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    /// Regression: a frame whose processing panicked in the worker was dropped silently.
    #[test]
    fn a_frame_whose_perception_panics_is_counted_logged_and_noted() {
        let shared = Shared {
            engine: Mutex::new(Perceiver::new(
                ServiceConfig::default_params(),
                TrackerParams::default(),
            )),
            mailbox: Mutex::new(None),
            wake: Notify::new(),
            dropped: AtomicU64::new(3),
            failed: AtomicU64::new(0),
            latest: Mutex::new(None),
        };
        let runtime = tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap();
        let processed = runtime.block_on(async {
            tokio::task::spawn_blocking(|| -> SceneObjects { panic!("a pipeline bug") }).await
        });
        let scene = settle(&shared, "a streamed frame", processed);
        let note = scene.note.clone().unwrap();
        assert!(
            note.starts_with("perception of a streamed frame failed") && note.contains("panicked"),
            "{note}"
        );
        assert_eq!(scene.dropped_frames, 3);
        assert_eq!(shared.failed.load(Ordering::Relaxed), 1);
        assert_eq!(lock(&shared.latest).as_ref(), Some(&scene));
    }
}
