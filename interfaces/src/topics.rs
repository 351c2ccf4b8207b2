//! Typed topics: every key expression of a robot with the message type that travels on it,
//! in one table.
//!
//! A [`Topic`] is a published key (its suffix under `mantis/<robot>/`) and the message type
//! put on it; a [`Service`] is a queried key with its request and reply types. The tables
//! below are the only place a fixed key's suffix is written: [`Keys`] builds its key
//! expressions from them, publishers put through the topic ([`Topic::publisher`],
//! [`TopicPublisher::put`]), subscribers decode through it ([`Topic::subscribe`]), callers
//! call through the service ([`Service::call`], [`Service::serve`]), and a recorder or a
//! replay decodes a message of any published key with [`Published::decode`].
//!
//! ```
//! use interfaces::topics::{self, Published};
//! use interfaces::{Keys, RunOutcome, NodeStatus, codec};
//!
//! let keys = Keys::new("cosero").unwrap();
//! assert_eq!(topics::EXECUTIVE_OUTCOME.key(&keys), "mantis/cosero/executive/outcome");
//! assert_eq!(keys.executive_outcome(), topics::EXECUTIVE_OUTCOME.key(&keys));
//! let outcome = RunOutcome {
//!     run_id: 1,
//!     status: NodeStatus::Success,
//!     reason: None,
//!     stamp_s: 2.5,
//!     dropped_messages: 0,
//! };
//! let payload = topics::EXECUTIVE_OUTCOME.encode(&outcome).unwrap();
//! let key = keys.executive_outcome();
//! let suffix = topics::suffix(&key).unwrap();
//! let Some(Ok(Published::ExecutiveOutcome(back))) = Published::decode(suffix, &payload) else {
//!     panic!("not decoded as the outcome");
//! };
//! assert_eq!(*back, outcome);
//! ```

use std::future::Future;
use std::marker::PhantomData;
use std::time::Duration;

use serde::Serialize;
use serde::de::{DeserializeOwned, IgnoredAny};
use zenoh::Session;
use zenoh::bytes::ZBytes;
use zenoh::pubsub::{Publisher, Subscriber};

use crate::codec::{self, CodecError};
use crate::service::{CallError, ServeError};
use crate::{
    ArmCommand, BaseCommand, BlackboardChange, CameraTrigger, CommandResult, ComplianceCommand,
    DepthFrame, GraspPlan, GraspRequest, GripperCommand, HeadCommand, Heartbeat, Keys,
    NodeTransition, PerceptionInput, PerceptionQuery, PourCommand, RobotState, RunOutcome,
    RunSnapshot, SceneObjects, ScoreReport, ServiceCall, StopCommand, TorsoCommand, TreeStructure,
    WorldEvent,
};

/// A published key and the message type `T` put on it.
pub struct Topic<T> {
    suffix: &'static str,
    message: PhantomData<fn() -> T>,
}

impl<T> Topic<T> {
    /// The topic on `mantis/<robot>/{suffix}`.
    pub const fn new(suffix: &'static str) -> Self {
        Self {
            suffix,
            message: PhantomData,
        }
    }

    /// The key's part after `mantis/<robot>/`.
    pub const fn suffix(&self) -> &'static str {
        self.suffix
    }

    /// The key expression for `keys`' robot.
    pub fn key(&self, keys: &Keys) -> String {
        keys.key(self.suffix)
    }
}

impl<T: Serialize> Topic<T> {
    /// A message as the payload put on this topic.
    pub fn encode(&self, message: &T) -> Result<Vec<u8>, CodecError> {
        codec::encode(message)
    }

    /// A message as a Zenoh payload, its bulk byte strings spliced in without being copied
    /// ([`codec::encode_zbytes`]).
    pub fn encode_zbytes(&self, message: &T) -> Result<ZBytes, CodecError> {
        codec::encode_zbytes(message)
    }

    /// Declares a publisher of this topic for `keys`' robot on `session`.
    pub async fn publisher(
        &self,
        session: &Session,
        keys: &Keys,
    ) -> Result<TopicPublisher<T>, DeclareError> {
        let key = self.key(keys);
        let publisher = session
            .declare_publisher(key.clone())
            .await
            .map_err(|e| DeclareError {
                kind: "publisher",
                key,
                message: e.to_string(),
            })?;
        Ok(TopicPublisher {
            publisher,
            message: PhantomData,
        })
    }
}

impl<T: DeserializeOwned> Topic<T> {
    /// A payload of this topic as its message.
    pub fn decode(&self, payload: &[u8]) -> Result<T, CodecError> {
        codec::decode(payload)
    }

    /// A Zenoh payload of this topic as its message (one that arrived in fragments is
    /// gathered first, [`codec::decode_zbytes`]).
    pub fn decode_zbytes(&self, payload: &ZBytes) -> Result<T, CodecError> {
        codec::decode_zbytes(payload)
    }

    /// Subscribes to this topic of `keys`' robot on `session`: `on_message` gets every
    /// message put on it, decoded, or the error of one that did not decode. Dropping the
    /// subscriber ends the subscription.
    pub async fn subscribe<F>(
        &self,
        session: &Session,
        keys: &Keys,
        on_message: F,
    ) -> Result<Subscriber<()>, DeclareError>
    where
        T: 'static,
        F: Fn(Result<T, CodecError>) + Send + Sync + 'static,
    {
        let key = self.key(keys);
        session
            .declare_subscriber(key.clone())
            .callback(move |sample| on_message(codec::decode_zbytes(sample.payload())))
            .await
            .map_err(|e| DeclareError {
                kind: "subscriber",
                key,
                message: e.to_string(),
            })
    }
}

/// A publisher of one topic: it puts the topic's message type and nothing else.
pub struct TopicPublisher<T> {
    publisher: Publisher<'static>,
    message: PhantomData<fn(&T)>,
}

impl<T> TopicPublisher<T> {
    /// The key expression it publishes on.
    pub fn key(&self) -> &str {
        self.publisher.key_expr().as_str()
    }

    /// Whether a subscriber matches the key now (false when Zenoh cannot tell).
    pub async fn is_watched(&self) -> bool {
        self.publisher
            .matching_status()
            .await
            .map(|m| m.matching())
            .unwrap_or(false)
    }
}

impl<T: Serialize> TopicPublisher<T> {
    /// Encodes `message` ([`Topic::encode_zbytes`]: a frame's depth goes out without being
    /// copied) and puts it.
    pub async fn put(&self, message: &T) -> Result<(), PublishError> {
        let payload = codec::encode_zbytes(message)?;
        self.publisher
            .put(payload)
            .await
            .map_err(|e| PublishError::Put {
                key: self.key().to_owned(),
                message: e.to_string(),
            })
    }
}

impl<T> std::fmt::Debug for TopicPublisher<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "TopicPublisher({}: {})",
            self.key(),
            std::any::type_name::<T>()
        )
    }
}

/// A publisher or a subscriber that Zenoh could not declare.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot declare the {kind} of `{key}`: {message}")]
pub struct DeclareError {
    /// `publisher` or `subscriber`.
    pub kind: &'static str,
    /// The key expression.
    pub key: String,
    /// Zenoh's message.
    pub message: String,
}

/// A message that could not be published.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PublishError {
    /// The message did not encode.
    #[error(transparent)]
    Encode(#[from] CodecError),
    /// Zenoh did not take the payload.
    #[error("cannot publish on `{key}`: {message}")]
    Put {
        /// The key expression.
        key: String,
        /// Zenoh's message.
        message: String,
    },
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Topic<T> {}

impl<T> std::fmt::Debug for Topic<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Topic({}: {})", self.suffix, std::any::type_name::<T>())
    }
}

/// A queried key, its request type `Req` and its reply type `Rep`.
pub struct Service<Req, Rep> {
    suffix: &'static str,
    types: PhantomData<fn(Req) -> Rep>,
}

impl<Req, Rep> Service<Req, Rep> {
    /// The service on `mantis/<robot>/{suffix}`.
    pub const fn new(suffix: &'static str) -> Self {
        Self {
            suffix,
            types: PhantomData,
        }
    }

    /// The key's part after `mantis/<robot>/`.
    pub const fn suffix(&self) -> &'static str {
        self.suffix
    }

    /// The key expression for `keys`' robot.
    pub fn key(&self, keys: &Keys) -> String {
        keys.key(self.suffix)
    }
}

impl<Req: Serialize, Rep: DeserializeOwned> Service<Req, Rep> {
    /// Sends one request to `keys`' robot and waits at most `timeout` for the reply
    /// ([`call`](crate::call)).
    pub async fn call(
        &self,
        session: &Session,
        keys: &Keys,
        request: &Req,
        timeout: Duration,
    ) -> Result<Rep, CallError> {
        crate::call(session, &self.key(keys), request, timeout).await
    }
}

impl<Req, Rep> Service<Req, Rep>
where
    Req: DeserializeOwned + Send + 'static,
    Rep: Serialize + Send + 'static,
{
    /// Serves this key for `keys`' robot with `handler` ([`serve`](crate::serve)).
    pub async fn serve<E, H, Fut>(
        &self,
        session: &Session,
        keys: &Keys,
        handler: H,
    ) -> Result<crate::Service, ServeError>
    where
        E: std::fmt::Display + Send + 'static,
        H: Fn(Req) -> Fut + Send + Sync + 'static,
        Fut: Future<Output = Result<Rep, E>> + Send + 'static,
    {
        crate::serve(session, &self.key(keys), handler).await
    }
}

impl<Rep> Service<(), Rep>
where
    Rep: Serialize + Send + 'static,
{
    /// Serves this argument-less query for `keys`' robot with `handler`, answering any request
    /// payload (an empty get, CBOR `null`, anything else) as the query without arguments.
    pub async fn serve_any_request<E, H, Fut>(
        &self,
        session: &Session,
        keys: &Keys,
        handler: H,
    ) -> Result<crate::Service, ServeError>
    where
        E: std::fmt::Display + Send + 'static,
        H: Fn() -> Fut + Send + Sync + 'static,
        Fut: Future<Output = Result<Rep, E>> + Send + 'static,
    {
        crate::serve(session, &self.key(keys), move |_: IgnoredAny| handler()).await
    }
}

impl<Req, Rep> Clone for Service<Req, Rep> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<Req, Rep> Copy for Service<Req, Rep> {}

impl<Req, Rep> std::fmt::Debug for Service<Req, Rep> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Service({}: {} -> {})",
            self.suffix,
            std::any::type_name::<Req>(),
            std::any::type_name::<Rep>()
        )
    }
}

/// The key expression of a suffix of the tables ([`PUBLISHED`], [`SERVICES`], [`COMMANDS`])
/// for `keys`' robot.
pub fn key(keys: &Keys, suffix: &str) -> String {
    keys.key(suffix)
}

/// The part of a key expression after `mantis/<robot>/`, or `None` for a key outside mantis.
pub fn suffix(key: &str) -> Option<&str> {
    let rest = key.strip_prefix("mantis/")?;
    rest.split_once('/').map(|(_, s)| s)
}

/// The published table: `Keys` method => constant, `Published` variant: message = suffix.
macro_rules! published {
    ($( $(#[doc = $doc:literal])* $method:ident => $name:ident, $variant:ident: $message:ty = $suffix:literal; )*) => {
        $( $(#[doc = $doc])* pub const $name: Topic<$message> = Topic::new($suffix); )*

        impl Keys {
            $( $(#[doc = $doc])* pub fn $method(&self) -> String { $name.key(self) } )*
        }

        /// A message of any published topic, decoded by its key ([`Published::decode`]).
        #[derive(Debug, Clone, PartialEq)]
        #[non_exhaustive]
        pub enum Published {
            $( $(#[doc = $doc])* $variant(Box<$message>), )*
        }

        impl Published {
            /// The message on the key whose part after `mantis/<robot>/` is `suffix`
            /// ([`suffix`]); `None` for a key that is not a published topic.
            pub fn decode(suffix: &str, payload: &[u8]) -> Option<Result<Self, CodecError>> {
                $( if suffix == $suffix {
                    return Some($name.decode(payload).map(|m| Self::$variant(Box::new(m))));
                } )*
                None
            }

            /// The suffix of the message's topic.
            pub fn suffix(&self) -> &'static str {
                match self { $( Self::$variant(_) => $suffix, )* }
            }
        }

        /// Every published topic: `(suffix, message type)`.
        pub const PUBLISHED: &[(&str, &str)] = &[ $( ($suffix, stringify!($message)), )* ];

    };
}

/// The service table: `Keys` method => constant: request -> reply = suffix.
macro_rules! services {
    ($( $(#[doc = $doc:literal])* $method:ident => $name:ident: $request:ty => $reply:ty = $suffix:literal; )*) => {
        $( $(#[doc = $doc])* pub const $name: Service<$request, $reply> = Service::new($suffix); )*

        impl Keys {
            $( $(#[doc = $doc])* pub fn $method(&self) -> String { $name.key(self) } )*
        }

        /// The services of the table: `(suffix, request type, reply type)`.
        pub const SERVICES: &[(&str, &str, &str)] =
            &[ $( ($suffix, stringify!($request), stringify!($reply)), )* ];
    };
}

/// The robot's commands: constant: command = name under `robot/cmd/`; each replies with a
/// [`CommandResult`].
macro_rules! commands {
    ($( $(#[doc = $doc:literal])* $name:ident: $command:ty = $cmd:literal; )*) => {
        $( $(#[doc = $doc])*
        pub const $name: Service<$command, CommandResult> = Service::new(concat!("robot/cmd/", $cmd)); )*

        /// The robot's commands: `(suffix, command type)`.
        pub const COMMANDS: &[(&str, &str)] = &[ $( (concat!("robot/cmd/", $cmd), stringify!($command)), )* ];
    };
}

published! {
    /// Published depth frames.
    camera_depth => CAMERA_DEPTH, CameraDepth: DepthFrame = "robot/camera/depth";
    /// Published robot state.
    robot_state => ROBOT_STATE, RobotState: RobotState = "robot/state";
    /// Published scenes (tracked objects at frame rate).
    perception_objects => PERCEPTION_OBJECTS, PerceptionObjects: SceneObjects = "perception/objects";
    /// Published frames a fresh query triggered, with the query's settings, so that a
    /// recording can perceive them again; only put while something subscribes (a recorder).
    perception_input => PERCEPTION_INPUT, PerceptionInput: PerceptionInput = "perception/input";
    /// Published grasp plans: every plan the planner service answered with.
    planner_plans => PLANNER_PLANS, PlannerPlans: GraspPlan = "planner/plans";
    /// Published node transitions.
    executive_status => EXECUTIVE_STATUS, ExecutiveStatus: NodeTransition = "executive/status";
    /// The tree structure: published once when a run starts, and served ([`STRUCTURE_QUERY`]).
    executive_structure => EXECUTIVE_STRUCTURE, ExecutiveStructure: TreeStructure = "executive/structure";
    /// Published blackboard changes.
    executive_blackboard => EXECUTIVE_BLACKBOARD, ExecutiveBlackboard: BlackboardChange = "executive/blackboard";
    /// Published run outcome.
    executive_outcome => EXECUTIVE_OUTCOME, ExecutiveOutcome: RunOutcome = "executive/outcome";
    /// Published heartbeats of an executive that commands the robot, every
    /// [`HEARTBEAT_PERIOD`](crate::HEARTBEAT_PERIOD) while its run is live: the robot driver's
    /// watchdog stops every motion when they stop (module docs of [`Heartbeat`]).
    executive_heartbeat => EXECUTIVE_HEARTBEAT, ExecutiveHeartbeat: Heartbeat = "executive/heartbeat";
    /// Published service calls of the skills, with their latency.
    executive_calls => EXECUTIVE_CALLS, ExecutiveCalls: ServiceCall = "executive/calls";
    /// Events of the simulated world.
    world_events => WORLD_EVENTS, WorldEvents: WorldEvent = "sim/events";
}

services! {
    /// Query: capture one depth frame now.
    camera_trigger => CAMERA_TRIGGER: CameraTrigger => DepthFrame = "robot/camera/trigger";
    /// Query: the current robot state.
    robot_state_query => ROBOT_STATE_QUERY: () => RobotState = "robot/state/query";
    /// Query: the latest scene, or (`fresh`) the scene of a frame captured now.
    perception_query => PERCEPTION_QUERY: PerceptionQuery => SceneObjects = "perception/query";
    /// Query: plan a grasp.
    planner_grasp => PLANNER_GRASP: GraspRequest => GraspPlan = "planner/grasp";
    /// Query: where the running tree stands.
    executive_state => EXECUTIVE_STATE: () => RunSnapshot = "executive/state";
    /// Query: the simulated run's score sheet as it stands.
    sim_score => SIM_SCORE: () => ScoreReport = "sim/score";
}

/// Query: the tree structure (also published once, [`EXECUTIVE_STRUCTURE`]).
pub const STRUCTURE_QUERY: Service<(), TreeStructure> = Service::new(EXECUTIVE_STRUCTURE.suffix());

commands! {
    /// Command: drive the base; the reply comes when the base stops.
    BASE_COMMAND: BaseCommand = "base";
    /// Command: move the torso lift and yaw.
    TORSO_COMMAND: TorsoCommand = "torso";
    /// Command: point the head.
    HEAD_COMMAND: HeadCommand = "head";
    /// Command: a linear end-effector move, possibly guarded by IR sensors.
    ARM_COMMAND: ArmCommand = "arm";
    /// Command: open or close a gripper.
    GRIPPER_COMMAND: GripperCommand = "gripper";
    /// Command: set an arm's compliance.
    COMPLIANCE_COMMAND: ComplianceCommand = "compliance";
    /// Command: tilt a held container to pour and turn it back.
    POUR_COMMAND: PourCommand = "pour";
    /// Command: stop every motion.
    STOP_COMMAND: StopCommand = "stop";
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn a_payload_decodes_as_the_type_of_its_key_and_no_other() {
        let change = BlackboardChange {
            run_id: 3,
            sequence: 1,
            stamp_s: 0.5,
            scope: "/".to_owned(),
            key: "n".to_owned(),
            value_json: "1".to_owned(),
        };
        let payload = EXECUTIVE_BLACKBOARD.encode(&change).unwrap();
        let decoded = Published::decode("executive/blackboard", &payload)
            .unwrap()
            .unwrap();
        assert_eq!(decoded, Published::ExecutiveBlackboard(Box::new(change)));
        assert_eq!(decoded.suffix(), EXECUTIVE_BLACKBOARD.suffix());
        assert!(
            Published::decode("executive/outcome", &payload)
                .unwrap()
                .is_err()
        );
        assert!(Published::decode("executive/nothing", &payload).is_none());
    }

    #[test]
    fn keys_and_suffixes_come_from_the_tables() {
        let keys = Keys::new("r2").unwrap();
        assert_eq!(keys.planner_grasp(), "mantis/r2/planner/grasp");
        assert_eq!(PLANNER_GRASP.key(&keys), keys.planner_grasp());
        assert_eq!(STRUCTURE_QUERY.key(&keys), keys.executive_structure());
        assert_eq!(ARM_COMMAND.key(&keys), keys.robot_cmd("arm"));
        assert_eq!(suffix(&keys.camera_depth()), Some(CAMERA_DEPTH.suffix()));
        assert_eq!(suffix("other/r2/robot/state"), None);
    }
}
