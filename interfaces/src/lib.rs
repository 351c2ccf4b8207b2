//! The shared vocabulary of mantis: message types, key expressions, the typed topics and
//! services that pair each key with its message types ([`topics`]), the CBOR codec, the typed
//! service layer and the Zenoh configuration.
//!
//! Every part of mantis (perception, planner, simulator or robot driver, executive, skills)
//! talks to the others only through the types here, encoded as CBOR on Zenoh key expressions
//! under `mantis/<robot>/`. Bulk arrays (depth, points, pixel indices) are CBOR byte strings,
//! so a Python client with `eclipse-zenoh` and `cbor2` reads every message.
//!
//! ```
//! use interfaces::{Keys, codec, DepthFrame, Intrinsics, Pose};
//!
//! let keys = Keys::new("cosero").unwrap();
//! assert_eq!(keys.camera_depth(), "mantis/cosero/robot/camera/depth");
//! let frame = DepthFrame::from_depth_mm(2, 1, &[1000, 0], Intrinsics::kinect(2, 1), Pose::IDENTITY);
//! let bytes = codec::encode(&frame).unwrap();
//! let back: DepthFrame = codec::decode(&bytes).unwrap();
//! assert_eq!(back.depth_mm(), vec![1000, 0]);
//! ```

mod bulk;
mod byte_string;
mod camera;
pub mod codec;
mod convex_hull;
pub mod executor;
pub mod fuzz;
mod geometry;
mod grasp;
pub mod image_size;
mod keys;
mod monitoring;
mod perception;
mod robot;
mod robot_model;
pub mod seconds;
pub mod service;
pub mod topics;
mod watchdog;
mod zenoh_config;

pub use bulk::{BulkError, PackedU32, PointSet};
pub use camera::{DepthFrame, FrameError, Intrinsics, IntrinsicsFile};
pub use convex_hull::{ConvexHull, XY_HULL_TOLERANCE_M};
pub use geometry::{Pose, Pose2, wrap_angle};
pub use grasp::{
    Grasp, GraspCandidate, GraspKind, GraspPlan, GraspRequest, ObjectProperties, RejectReason,
};
pub use keys::{Keys, RobotNameError};
pub use monitoring::{
    BlackboardChange, ItemScore, NodeStatus, NodeTransition, OperatorMessage, PenaltyScore,
    RunOutcome, RunSnapshot, ScoreReport, ServiceCall, TreeNodeInfo, TreeStructure, WorldEvent,
};
pub use perception::{
    BaseBox, PerceivedObject, PerceptionInput, PerceptionQuery, SceneObjects, StageTimings,
    SupportBand, SupportPlane,
};
pub use robot::{
    ArmCommand, ArmState, BaseCommand, BaseTarget, CameraTrigger, CommandOutcome, CommandResult,
    ComplianceCommand, GripperAction, GripperCommand, Guard, HeadCommand, IrReadings, IrSensor,
    OrientationChange, PourCommand, RobotState, StopCause, StopCommand, TIP_DOWN_IR_INSET_M,
    TorsoCommand,
};
pub use robot_model::{
    Arm, ArmGeometry, GeometryError, GripperGeometry, RankingWeights, RobotGeometry,
};
pub use service::{CallError, ServeError, Service, call, call_reported, serve};
pub use watchdog::{
    DEFAULT_WATCHDOG_TIMEOUT, HEARTBEAT_PERIOD, Heartbeat, MIN_MOVING_STATE_RATE_HZ,
};
pub use zenoh_config::{ZenohConfigError, ZenohOptions};

/// Shared, cheaply cloned bytes: the type of bulk fields that travel without being copied.
pub use bytes::Bytes;

/// Re-export of the Zenoh crate, so every part links the same version.
pub use zenoh;
