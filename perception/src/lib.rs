//! Real-time table-top perception (Sec. IV-A of the seed paper).
mod base_frame;
mod cloud;
mod clustering;
mod depth_png;
mod hull;
mod lzf;
mod message;
mod normals;
mod object;
mod pcd;
mod pipeline;
mod plane;
mod render;
pub mod service;
mod tabletop;
mod tracker;

pub use base_frame::{BaseFrame, Orientation, UpError, UpSource, estimate_up};
pub use cloud::{CloudError, DepthRange, OrganizedCloud};
pub use clustering::{ClusterError, EuclideanClusterer};
pub use depth_png::{
    DepthPngError, IntrinsicsFile, find_intrinsics, read_depth_png, read_intrinsics,
};
pub use hull::ConvexHull;
pub use lzf::LzfError;
pub use message::{FrameStamp, object_message, scene_message, scene_message_with};
pub use normals::{IntegralNormals, NormalParams, Normals};
pub use object::{SegmentedObject, describe as describe_object};
pub use pcd::{PcdError, parse_pcd, read_pcd};
pub use pipeline::{PerceiveError, Perception, PerceptionParams, Scene, Support};
pub use plane::{NoPlane, PlaneFinder, PlaneFit, PlaneParams, RegionOfInterest};
pub use render::{Picture, RenderError, render, write_png};
pub use tabletop::{PointsAbove, TabletopParams, points_above, support_hull};
pub use tracker::{Detection, Track, TrackedDetection, Tracker, TrackerCounts, TrackerParams};
