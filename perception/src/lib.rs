//! Real-time table-top perception (Sec. IV-A of the seed paper): depth image → normals →
//! horizontal support plane → objects on it → tracks.
//!
//! Data enters as an [`OrganizedCloud`] (built from a robot [`interfaces::DepthFrame`], a PCD
//! file with [`read_pcd`] or a 16-bit PNG with [`read_depth_png`]) and leaves as a [`Scene`]
//! (plane, hull, objects with their points and pixels, stage timings), which
//! [`scene_message`] turns into the [`interfaces::SceneObjects`] the [`service`] publishes.
//!
//! Stages, one module each: `cloud` (holes stay holes), `normals` (integral images, O(1) per
//! pixel whatever the window), `base_frame` (camera pose, or "up" estimated from the dominant
//! normals), `plane` (vertical normals in a region of interest, seeded RANSAC, least squares),
//! `tabletop` (the support's convex hull, [`ConvexHull`] from `interfaces`, and the points
//! above the plane inside it), `depth_noise` (the
//! sensor's σ(z) measured on the plane), `surface_segmentation` (the default: organized
//! connected components cut at depth jumps and concave folds) or `clustering` (the seed
//! paper's Euclidean clustering, single linkage on a voxel hash), `object` (centroid, height,
//! principal axes, box, colour), `tracker`; `pipeline` runs them in order, `perceiver` the
//! pipeline and the tracker into scene messages, as the `service` does.
//! `segmentation_score` scores segments against per-pixel ground-truth labels.
//!
//! ```
//! use interfaces::{DepthFrame, Intrinsics, Pose};
//! use perception::{Perception, PerceptionParams};
//!
//! // A camera 1 m above a floor, looking straight down (optical z = −z of the base).
//! let t_base_camera = Pose::from_xyz_rpy([0.0, 0.0, 1.0], std::f64::consts::PI, 0.0, 0.0);
//! let (w, h) = (80, 60);
//! // A 20 cm high block in the middle of the floor.
//! let depth: Vec<u16> = (0..w * h)
//!     .map(|i| if (30..50).contains(&(i % w)) && (20..40).contains(&(i / w)) { 800 } else { 1000 })
//!     .collect();
//! let frame = DepthFrame::from_depth_mm(w as u32, h as u32, &depth, Intrinsics::kinect(80, 60), t_base_camera);
//! let mut params = PerceptionParams::default();
//! params.roi_posed.min_height_m = -0.1; // the support is the floor here
//! let (scene, _cloud) = Perception::new(params).perceive_frame(&frame).unwrap();
//! let plane = scene.support.as_ref().unwrap();
//! assert!(plane.fit.offset_m.abs() < 0.01);
//! assert_eq!(scene.objects.len(), 1);
//! assert!((scene.objects[0].height_m - 0.2).abs() < 0.01);
//! ```
mod base_frame;
mod bitmap_font;
mod cloud;
mod clustering;
mod depth_noise;
mod depth_png;
mod grouping;
mod lzf;
mod message;
mod normals;
mod object;
mod pcd;
mod perceiver;
mod pipeline;
mod plane;
mod render;
mod reprojection;
mod segmentation_score;
pub mod service;
mod surface_segmentation;
mod tabletop;
mod tracker;

/// The unit tests (the PCD and PNG readers' hostile headers among them) run under a memory cap.
#[cfg(test)]
#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

pub use base_frame::{BaseFrame, Orientation, UpError, UpEstimator, UpSource};
pub use cloud::{CloudError, DepthRange, OrganizedCloud};
pub use depth_noise::DepthNoise;
pub use depth_png::{
    DepthPngError, IntrinsicsFile, find_intrinsics, read_depth_png, read_depth_png_with_limits,
    read_intrinsics,
};
pub use interfaces::ConvexHull;
pub use lzf::LzfError;
pub use message::{FrameStamp, object_message, scene_message, scene_message_with};
pub use normals::{NormalParams, Normals};
pub use object::SegmentedObject;
pub use pcd::{PcdError, parse_pcd, parse_pcd_with_limits, read_pcd};
pub use perceiver::{Perceiver, Tracking};
pub use pipeline::{
    DropReason, DroppedSegment, PerceiveError, Perception, PerceptionParams, Scene,
    SegmentationMethod, Support, UnknownSegmentation,
};
pub use plane::{NoPlane, PlaneFit, PlaneParams, RegionOfInterest};
pub use render::{
    Picture, RenderError, Swatch, legend_size, object_colour, render, text_scale, write_png,
};
pub use reprojection::{MAX_SIDE_PX, SENSOR_FOCAL_PX, UnorganizedPoints, reproject};
pub use segmentation_score::{SegmentationScore, score_segmentation};
pub use surface_segmentation::SurfaceParams;
pub use tabletop::TabletopParams;
pub use tracker::{Detection, Track, TrackedDetection, Tracker, TrackerCounts, TrackerParams};

/// The pipeline's stages one by one, for the benchmark that times each (`benches/pipeline.rs`).
/// Not part of the crate's interface: [`Perception`] runs them in order.
#[doc(hidden)]
pub mod stages {
    pub use crate::base_frame::estimate_up;
    pub use crate::clustering::{ClusterError, EuclideanClusterer};
    pub use crate::normals::IntegralNormals;
    pub use crate::object::describe;
    pub use crate::plane::PlaneFinder;
    pub use crate::surface_segmentation::SurfaceSegmenter;
    pub use crate::tabletop::{PointsAbove, points_above, support_hull};
}
