//! What perception publishes: the support plane and the objects on it.

use serde::{Deserialize, Serialize};

use crate::bulk::{PackedU32, PointSet};
use crate::camera::DepthFrame;
use crate::geometry::Pose2;

/// The horizontal support plane (table top, shelf board, floor) in the base frame (z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupportPlane {
    /// Unit normal, pointing up.
    pub normal: [f64; 3],
    /// Height of the plane above the base frame's origin along z, metres.
    pub height_m: f64,
    /// Number of inlier points.
    pub inliers: u32,
    /// Convex hull of the inliers projected onto the horizontal plane, counter-clockwise, metres.
    pub hull: Vec<[f64; 2]>,
}

/// One object segmented above the support plane, in the base frame (z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceivedObject {
    /// Track id: stable across frames while the tracker keeps the object (one-shot: cluster index).
    pub id: u32,
    /// Mean of the object's points, metres.
    pub centroid_m: [f64; 3],
    /// Centre of the bounding box along the principal axes (z: half the height above the plane).
    pub box_center_m: [f64; 3],
    /// Bounding-box extents `[length along axes[0], width along axes[1], height]`, metres.
    pub extents_m: [f64; 3],
    /// Principal axes of the horizontal projection, unit vectors; `axes[0]` is the major one.
    pub axes: [[f64; 2]; 2],
    /// Height of the object's top above the support plane, metres.
    pub height_m: f64,
    /// Number of points.
    pub point_count: u32,
    /// Mean colour of the object's pixels when the frame carried colour.
    pub mean_rgb: Option<[u8; 3]>,
    /// Frames since the track was born (one-shot: 1).
    pub age_frames: u32,
    /// The object's points (empty when the query did not ask for them).
    pub points: PointSet,
    /// Row-major pixel indices (`row * width + col`) of the points, in the same order.
    pub pixels: PackedU32,
}

/// Time spent per stage of one frame, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StageTimings {
    /// Organized cloud and integral-image normals.
    pub normals_ms: f64,
    /// Vertical points, RANSAC plane, hull and the points above it.
    pub plane_ms: f64,
    /// Euclidean clustering and object properties.
    pub objects_ms: f64,
    /// Normals through objects.
    pub total_ms: f64,
}

/// The scene of one frame as perception sees it; published on `perception/objects` and the
/// answer to a `perception/query`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneObjects {
    /// Sequence number of the depth frame this came from.
    pub frame_sequence: u64,
    /// Capture time of that frame on the robot's clock, seconds.
    pub stamp_s: f64,
    /// Where the base was in the map when the frame was taken.
    pub t_map_base: Pose2,
    /// The support plane, if one was found.
    pub plane: Option<SupportPlane>,
    /// Objects on the plane, by id.
    pub objects: Vec<PerceivedObject>,
    /// Points above the plane that belong to no object (too small or too large clusters):
    /// obstacles for the planner.
    pub other_points: PointSet,
    /// Why the scene is empty, when it is ("no plane in view", "all depth invalid").
    pub note: Option<String>,
    /// Stage timings of this frame.
    pub timings: StageTimings,
    /// Frames dropped so far because a newer one arrived before they were processed.
    pub dropped_frames: u64,
}

/// A request for the latest scene.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PerceptionQuery {
    /// Include each object's points and pixels.
    pub with_points: bool,
    /// Perceive a new frame, triggered now, instead of returning the latest one.
    pub fresh: bool,
    /// With `fresh`: look for the support plane in this height band instead of the service's
    /// (tables and shelves); for example the floor, `-0.05..0.1`. Absent: the service's band.
    /// Robot frames carry their camera pose; the band and `exclude` apply to them only.
    #[serde(default)]
    pub support: Option<SupportBand>,
    /// With `fresh`: boxes of the base frame whose points are ignored, as a robot self-filter
    /// ignores the robot's own hands and what they hold.
    #[serde(default)]
    pub exclude: Vec<BaseBox>,
    /// With `fresh`: free space instead of a table top — no support plane is looked for, the
    /// objects are the clusters of points inside this box (an object a person holds out), and
    /// the reported plane is the box's bottom.
    #[serde(default)]
    pub region: Option<BaseBox>,
}

/// A depth frame perception was asked to perceive by a fresh query, with the query's
/// settings: what a recording needs to perceive it again (`perception/input`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionInput {
    /// The triggered frame.
    pub frame: DepthFrame,
    /// The query's support band ([`PerceptionQuery::support`]).
    #[serde(default)]
    pub support: Option<SupportBand>,
    /// The query's excluded boxes ([`PerceptionQuery::exclude`]).
    #[serde(default)]
    pub exclude: Vec<BaseBox>,
    /// The query's free-space region ([`PerceptionQuery::region`]).
    #[serde(default)]
    pub region: Option<BaseBox>,
}

/// An axis-aligned box of the base frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseBox {
    /// Smallest corner.
    pub min_m: [f64; 3],
    /// Largest corner.
    pub max_m: [f64; 3],
}

impl BaseBox {
    /// True when the point lies inside (or on) the box.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        (0..3).all(|k| p[k] >= self.min_m[k] && p[k] <= self.max_m[k])
    }
}

/// Heights of the base frame (z up, metres) between which a support plane is looked for.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SupportBand {
    /// Lowest plane height, metres.
    pub min_height_m: f64,
    /// Highest plane height, metres.
    pub max_height_m: f64,
}
