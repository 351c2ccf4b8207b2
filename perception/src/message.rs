//! The scene as the message perception publishes ([`interfaces::SceneObjects`]).

use interfaces::{PackedU32, PerceivedObject, PointSet, Pose2, SceneObjects, SupportPlane};

use crate::object::SegmentedObject;
use crate::pipeline::Scene;

/// Where a scene's frame came from: its sequence number, capture time and base pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameStamp {
    /// Sequence number of the depth frame.
    pub sequence: u64,
    /// Capture time on the robot's clock, seconds.
    pub stamp_s: f64,
    /// The base in the map at capture time.
    pub t_map_base: Pose2,
}

/// One object as a message; `id` and `age_frames` come from the caller (cluster index and 1
/// for one-shot perception, the track for tracked scenes).
pub fn object_message(
    object: &SegmentedObject,
    id: u32,
    age_frames: u32,
    with_points: bool,
) -> PerceivedObject {
    PerceivedObject {
        id,
        centroid_m: object.centroid_m,
        box_center_m: object.box_center_m,
        extents_m: object.extents_m,
        axes: object.axes,
        height_m: object.height_m,
        point_count: u32::try_from(object.points_base.len()).unwrap_or(u32::MAX),
        mean_rgb: object.mean_rgb,
        age_frames,
        points: if with_points {
            PointSet::from_points(&object.points_base)
        } else {
            PointSet::default()
        },
        pixels: if with_points {
            PackedU32::from_values(&object.pixels)
        } else {
            PackedU32::default()
        },
    }
}

/// The untracked scene as a message: objects numbered by cluster index.
pub fn scene_message(scene: &Scene, stamp: FrameStamp, with_points: bool) -> SceneObjects {
    let objects = scene
        .objects
        .iter()
        .enumerate()
        .map(|(k, o)| object_message(o, k as u32, 1, with_points))
        .collect();
    scene_message_with(scene, stamp, objects, with_points)
}

/// The scene as a message with the given objects (tracked ones, say).
pub fn scene_message_with(
    scene: &Scene,
    stamp: FrameStamp,
    objects: Vec<PerceivedObject>,
    with_points: bool,
) -> SceneObjects {
    SceneObjects {
        frame_sequence: stamp.sequence,
        stamp_s: stamp.stamp_s,
        t_map_base: stamp.t_map_base,
        plane: scene.support.as_ref().map(|s| SupportPlane {
            normal: s.fit.normal,
            height_m: s.fit.offset_m,
            inliers: u32::try_from(s.fit.inlier_pixels.len()).unwrap_or(u32::MAX),
            hull: s.hull.vertices().to_vec(),
        }),
        objects,
        other_points: if with_points {
            PointSet::from_points(&scene.other_points)
        } else {
            PointSet::default()
        },
        note: scene.note.clone(),
        timings: scene.timings,
        dropped_frames: 0,
    }
}
