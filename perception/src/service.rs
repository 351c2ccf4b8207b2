//! The perception service on Zenoh.
//!
//! - Subscribes to the robot's depth frames (`Keys::camera_depth`). The subscriber only parks
//!   the newest frame in a one-slot mailbox; a frame still parked when a newer one arrives is
//!   dropped and counted (latest frame wins, nothing queues).
//! - A worker perceives each parked frame, updates the tracker and publishes the tracked scene,
//!   without points, on `Keys::perception_objects`.
//! - Serves `Keys::perception_query` ([`PerceptionQuery`]): the latest scene, or with `fresh`
//!   a frame triggered now on `Keys::camera_trigger` with an explicit timeout; each object's
//!   points and pixels when `with_points`.
//!
//! A frame that cannot be decoded or perceived yields a scene whose `note` says why; the
//! service keeps serving.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use interfaces::zenoh::Session;
use interfaces::{
    BaseBox, CameraTrigger, DepthFrame, Keys, PerceptionQuery, PointSet, SceneObjects,
    StageTimings, SupportBand, codec, service,
};
use tokio::sync::Notify;

use crate::message::{FrameStamp, object_message, scene_message_with};
use crate::pipeline::{Perception, PerceptionParams, SegmentationMethod};
use crate::plane::RegionOfInterest;
use crate::tracker::{Detection, Tracker, TrackerParams};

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
            // Euclidean clustering until the scenario runs pass with the organized
            // segmentation (with it, pick_three_objects, breakfast and Table II lose runs).
            params: PerceptionParams {
                segmentation: SegmentationMethod::Euclidean,
                ..PerceptionParams::default()
            },
            tracker: TrackerParams::default(),
            trigger_timeout: Duration::from_secs(2),
            subscribe: true,
        }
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

/// The pipeline and tracker, used by one frame at a time.
#[derive(Debug)]
struct Engine {
    perception: Perception,
    tracker: Tracker,
}

/// State shared by the subscriber, the worker and the queryable.
#[derive(Debug)]
struct Shared {
    engine: Mutex<Engine>,
    mailbox: Mutex<Option<DepthFrame>>,
    wake: Notify,
    dropped: AtomicU64,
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
}

/// Starts the service on `session` (inside a tokio runtime).
pub async fn start(
    session: &Session,
    config: ServiceConfig,
) -> Result<PerceptionService, StartError> {
    let keys = config.keys.clone();
    let shared = Arc::new(Shared {
        engine: Mutex::new(Engine {
            perception: Perception::new(config.params),
            tracker: Tracker::new(config.tracker),
        }),
        mailbox: Mutex::new(None),
        wake: Notify::new(),
        dropped: AtomicU64::new(0),
        latest: Mutex::new(None),
    });
    let declare_error = |key: String| {
        move |e: interfaces::zenoh::Error| StartError::Declare {
            key,
            message: e.to_string(),
        }
    };
    let publisher = session
        .declare_publisher(keys.perception_objects())
        .await
        .map_err(declare_error(keys.perception_objects()))?;
    let inbox = shared.clone();
    let subscriber = if config.subscribe {
        let s = session
            .declare_subscriber(keys.camera_depth())
            .callback(move |sample| park(&inbox, sample.payload()))
            .await
            .map_err(declare_error(keys.camera_depth()))?;
        Some(s)
    } else {
        None
    };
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
            let Ok(scene) = tokio::task::spawn_blocking(move || {
                process(&state, frame, Tracking::Tracked, None, Vec::new(), None)
            })
            .await
            else {
                continue;
            };
            publish(&publisher, &scene).await;
        }
    });
    let query_state = shared.clone();
    let query_session = session.clone();
    let query_keys = keys.clone();
    let timeout = config.trigger_timeout;
    let query = service::serve(
        session,
        &keys.perception_query(),
        move |request: PerceptionQuery| {
            let state = query_state.clone();
            let session = query_session.clone();
            let keys = query_keys.clone();
            let publisher = fresh_publisher.clone();
            async move {
                let (fresh, with_points) = (request.fresh, request.with_points);
                let scene = answer(&state, &session, &keys, request, timeout).await;
                if fresh {
                    publish(&publisher, &scene).await;
                }
                Ok::<_, String>(if with_points {
                    scene
                } else {
                    without_points(&scene)
                })
            }
        },
    )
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
async fn publish(publisher: &interfaces::zenoh::pubsub::Publisher<'static>, scene: &SceneObjects) {
    match codec::encode(&without_points(scene)) {
        Ok(bytes) => {
            if let Err(e) = publisher.put(bytes).await {
                tracing::warn!(error = %e, "cannot publish the scene");
            }
        }
        Err(e) => tracing::warn!(error = %e, "cannot encode the scene"),
    }
}

/// Which objects of a frame a scene reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tracking {
    /// Born tracks with their smoothed state (the stream).
    Tracked,
    /// Every object as this frame measured it, with its track's id (fresh queries: a skill
    /// acts on what it sees now, not on a history averaged over a move).
    Measured,
}

/// Parks a frame in the mailbox, counting the one it replaces; undecodable payloads are parked
/// as a note.
fn park(shared: &Shared, payload: &interfaces::zenoh::bytes::ZBytes) {
    let frame = match codec::decode_zbytes::<DepthFrame>(payload) {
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

/// Perceives a frame (looking for the support plane in `support` when given), tracks its
/// objects and stores the scene (with points) as the latest.
fn process(
    shared: &Shared,
    frame: DepthFrame,
    tracking: Tracking,
    support: Option<SupportBand>,
    exclude: Vec<BaseBox>,
    region: Option<BaseBox>,
) -> SceneObjects {
    let dropped = shared.dropped.load(Ordering::Relaxed);
    let scene = {
        let mut engine = lock(&shared.engine);
        let Engine {
            perception,
            tracker,
        } = &mut *engine;
        let configured = perception.params().roi_posed;
        if let Some(band) = support {
            perception.set_roi_posed(RegionOfInterest {
                min_height_m: band.min_height_m as f32,
                max_height_m: band.max_height_m as f32,
                ..configured
            });
        }
        perception.set_excluded(exclude);
        perception.set_region(region);
        let perceived = perception.perceive_frame(&frame);
        perception.set_roi_posed(configured);
        perception.set_excluded(Vec::new());
        perception.set_region(None);
        match perceived {
            Ok((scene, _cloud)) => {
                let detections: Vec<Detection> = scene
                    .objects
                    .iter()
                    .map(|o| Detection {
                        centroid_m: o.centroid_m,
                        box_center_m: o.box_center_m,
                        extents_m: o.extents_m,
                    })
                    .collect();
                let tracked = tracker.update(&detections, &frame.t_map_base);
                let objects = scene
                    .objects
                    .iter()
                    .zip(&tracked)
                    .filter(|(_, t)| t.born || tracking == Tracking::Measured)
                    .map(|(o, t)| {
                        let mut m = object_message(o, t.id, t.age_frames, true);
                        if tracking == Tracking::Tracked {
                            m.centroid_m = t.smoothed.centroid_m;
                            m.box_center_m = t.smoothed.box_center_m;
                            m.extents_m = t.smoothed.extents_m;
                        }
                        m
                    })
                    .collect();
                let stamp = FrameStamp {
                    sequence: frame.sequence,
                    stamp_s: frame.stamp_s,
                    t_map_base: frame.t_map_base,
                };
                let mut message = scene_message_with(&scene, stamp, objects, true);
                message.dropped_frames = dropped;
                message
            }
            Err(e) => {
                let mut message = note_scene(e.to_string(), dropped);
                message.frame_sequence = frame.sequence;
                message.stamp_s = frame.stamp_s;
                message
            }
        }
    };
    *lock(&shared.latest) = Some(scene.clone());
    scene
}

fn note_scene(note: String, dropped: u64) -> SceneObjects {
    SceneObjects {
        frame_sequence: 0,
        stamp_s: 0.0,
        t_map_base: Default::default(),
        plane: None,
        objects: Vec::new(),
        other_points: PointSet::default(),
        note: Some(note),
        timings: StageTimings::default(),
        dropped_frames: dropped,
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
        match service::call::<_, DepthFrame>(session, &keys.camera_trigger(), &trigger, timeout)
            .await
        {
            Ok(frame) => {
                let state = shared.clone();
                match tokio::task::spawn_blocking(move || {
                    process(
                        &state,
                        frame,
                        Tracking::Measured,
                        request.support,
                        request.exclude,
                        request.region,
                    )
                })
                .await
                {
                    Ok(scene) => scene,
                    Err(e) => {
                        note_scene(format!("perception of the triggered frame failed: {e}"), 0)
                    }
                }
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
