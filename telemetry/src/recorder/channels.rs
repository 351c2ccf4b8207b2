//! The recorder's channels: one CBOR channel per Zenoh key expression, plus the Foxglove
//! channels derived from the messages Foxglove can show.

use std::collections::HashMap;
use std::sync::Arc;

use foxglove::messages::{FrameTransforms, Log, RawImage, SceneUpdate};
use foxglove::{Channel, Context, PartialMetadata, RawChannel};
use interfaces::topics::{Published, suffix as key_suffix};
use interfaces::{Keys, codec};

use super::foxglove_messages as fm;

/// Topics of the Foxglove channels (the CBOR channels are named by their key expressions).
pub mod topics {
    /// The depth image, `foxglove.RawImage` (`16UC1`, millimetres).
    pub const DEPTH_IMAGE: &str = "/camera/depth";
    /// The support plane and the perceived objects, `foxglove.SceneUpdate`.
    pub const PERCEPTION_SCENE: &str = "/perception/scene";
    /// The chosen and the other grasp candidates, `foxglove.SceneUpdate`.
    pub const GRASPS: &str = "/planner/grasps";
    /// `map → base → camera`, `base → gripper_*`, `foxglove.FrameTransforms`.
    pub const TRANSFORMS: &str = "/tf";
    /// Tree transitions and the outcome, `foxglove.Log`.
    pub const EXECUTIVE_LOG: &str = "/executive/log";
}

/// How many messages went where.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChannelCounts {
    /// Zenoh messages recorded on their CBOR channel.
    pub cbor: u64,
    /// Messages written on the Foxglove channels.
    pub foxglove: u64,
    /// Messages on known keys that did not decode (recorded as CBOR only).
    pub undecodable: u64,
}

/// The channels of one recording context.
pub(crate) struct Channels {
    context: Arc<Context>,
    raw: HashMap<String, Arc<RawChannel>>,
    image: Channel<RawImage>,
    scene: Channel<SceneUpdate>,
    grasps: Channel<SceneUpdate>,
    tf: Channel<FrameTransforms>,
    log: Channel<Log>,
    keys: Keys,
    pub counts: ChannelCounts,
}

impl Channels {
    pub fn new(context: &Arc<Context>, keys: &Keys) -> Self {
        let robot = keys.robot();
        let build = |topic: &str| context.channel_builder(topic).add_metadata("robot", robot);
        Self {
            context: Arc::clone(context),
            raw: HashMap::new(),
            image: build(topics::DEPTH_IMAGE).build(),
            scene: build(topics::PERCEPTION_SCENE).build(),
            grasps: build(topics::GRASPS).build(),
            tf: build(topics::TRANSFORMS).build(),
            log: build(topics::EXECUTIVE_LOG).build(),
            keys: keys.clone(),
            counts: ChannelCounts::default(),
        }
    }

    /// Records one Zenoh message: on its key's CBOR channel, and on the Foxglove channels
    /// when its key is one they show.
    pub fn record(&mut self, key: &str, payload: &[u8], log_time_ns: u64) {
        let meta = PartialMetadata::with_log_time(log_time_ns);
        match self.raw_channel(key) {
            Some(raw) => {
                raw.log_with_meta(payload, meta);
                self.counts.cbor += 1;
            }
            None => return,
        }
        match self.derive(key, payload, log_time_ns) {
            Ok(n) => self.counts.foxglove += n,
            Err(e) => {
                self.counts.undecodable += 1;
                tracing::debug!(key, error = %e, "recorded as CBOR only");
            }
        }
    }

    fn raw_channel(&mut self, key: &str) -> Option<Arc<RawChannel>> {
        if let Some(c) = self.raw.get(key) {
            return Some(Arc::clone(c));
        }
        let built = self
            .context
            .channel_builder(key)
            .message_encoding("cbor")
            .add_metadata("robot", self.keys.robot())
            .build_raw();
        match built {
            Ok(c) => {
                self.raw.insert(key.to_owned(), Arc::clone(&c));
                Some(c)
            }
            Err(e) => {
                tracing::warn!(key, error = %e, "cannot record this key");
                None
            }
        }
    }

    /// Logs the Foxglove messages derived from a message on `key` (decoded as the topic
    /// table of `interfaces::topics` says); returns how many.
    fn derive(&self, key: &str, payload: &[u8], ns: u64) -> Result<u64, codec::CodecError> {
        // Only the topics that have Foxglove channels are decoded: the others (depth frames for
        // perception, heartbeats, blackboard writes) are recorded as they came.
        let derives = [
            interfaces::topics::CAMERA_DEPTH.suffix(),
            interfaces::topics::ROBOT_STATE.suffix(),
            interfaces::topics::PERCEPTION_OBJECTS.suffix(),
            interfaces::topics::PLANNER_PLANS.suffix(),
            interfaces::topics::EXECUTIVE_STATUS.suffix(),
            interfaces::topics::EXECUTIVE_OUTCOME.suffix(),
        ];
        let Some(decoded) = key_suffix(key)
            .filter(|s| derives.contains(s))
            .and_then(|s| Published::decode(s, payload))
        else {
            return Ok(0);
        };
        match decoded? {
            Published::CameraDepth(frame) => {
                self.tf
                    .log_with_time(&fm::camera_transforms(&frame, ns), ns);
                match fm::depth_image(&frame, ns) {
                    Some(image) => {
                        self.image.log_with_time(&image, ns);
                        Ok(2)
                    }
                    None => Ok(1),
                }
            }
            Published::RobotState(state) => {
                self.tf.log_with_time(&fm::robot_transforms(&state, ns), ns);
                Ok(1)
            }
            Published::PerceptionObjects(scene) => {
                self.scene.log_with_time(&fm::scene_update(&scene, ns), ns);
                Ok(1)
            }
            Published::PlannerPlans(plan) => {
                self.grasps.log_with_time(&fm::grasp_update(&plan, ns), ns);
                Ok(1)
            }
            Published::ExecutiveStatus(t) => {
                self.log.log_with_time(&fm::transition_log(&t, ns), ns);
                Ok(1)
            }
            Published::ExecutiveOutcome(o) => {
                self.log.log_with_time(&fm::outcome_log(&o, ns), ns);
                Ok(1)
            }
            _ => Ok(0),
        }
    }
}
