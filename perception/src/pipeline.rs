//! The whole pipeline of one frame, stage by stage, with timings.
//!
//! normals (organized cloud, integral-image normals) → plane (base frame, vertical points in
//! the region of interest, RANSAC, hull, points above inside the hull) → objects (organized
//! segments or Euclidean clusters, sizes filtered and the dropped ones listed, properties). A frame that cannot be segmented (no valid depth, no
//! "up", no plane) gives an empty [`Scene`] whose `note` says why; only a malformed frame
//! (wrong buffer size, unusable intrinsics or pose) is an error.

use std::time::Instant;

use interfaces::{BaseBox, DepthFrame, StageTimings};

use crate::base_frame::{BaseFrame, Orientation, UpEstimator};
use crate::cloud::{CloudError, DepthRange, OrganizedCloud, RowMajor};
use crate::clustering::EuclideanClusterer;
use crate::depth_noise::DepthNoise;
use crate::grouping::group_by_label;
use crate::normals::{IntegralNormals, NormalParams, Normals};
use crate::object::{SegmentedObject, describe};
use crate::plane::{PlaneFinder, PlaneFit, PlaneParams, RegionOfInterest};
use crate::surface_segmentation::{SurfaceParams, SurfaceSegmenter};
use crate::tabletop::{PointsAbove, TabletopParams, absorb_low_points, points_above, support_hull};
use interfaces::ConvexHull;

/// How the points above the support are split into objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum SegmentationMethod {
    /// Connected components on the image that stop at depth discontinuities and concave
    /// creases (the `surface_segmentation` module): objects that touch, stand on or hide each
    /// other come apart.
    #[default]
    Organized,
    /// The seed paper's Euclidean clustering at `cluster_tolerance_m`: objects closer than the
    /// tolerance join.
    Euclidean,
}

impl SegmentationMethod {
    /// The method's name on the command line and in configuration files.
    pub fn name(self) -> &'static str {
        match self {
            SegmentationMethod::Organized => "organized",
            SegmentationMethod::Euclidean => "euclidean",
        }
    }
}

impl std::fmt::Display for SegmentationMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A segmentation method name that is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown segmentation method `{0}`; give `organized` or `euclidean`")]
pub struct UnknownSegmentation(pub String);

impl std::str::FromStr for SegmentationMethod {
    type Err = UnknownSegmentation;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "organized" => Ok(SegmentationMethod::Organized),
            "euclidean" => Ok(SegmentationMethod::Euclidean),
            other => Err(UnknownSegmentation(other.to_owned())),
        }
    }
}

/// Why a segment above the support is not reported as an object (its points go to
/// [`Scene::other_points`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DropReason {
    /// Fewer points than `min_cluster_fraction` of the image.
    TooSmall,
    /// More points than `max_cluster_fraction` of the image.
    TooLarge,
    /// It touches the edge of the sensor's view, so its extent is unknown.
    CutByView,
}

impl DropReason {
    /// A short name for machine-readable output.
    pub fn name(self) -> &'static str {
        match self {
            DropReason::TooSmall => "too_small",
            DropReason::TooLarge => "too_large",
            DropReason::CutByView => "cut_by_view",
        }
    }
}

/// A segment that was not reported as an object, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct DroppedSegment {
    /// Why.
    pub reason: DropReason,
    /// Its points.
    pub points: usize,
    /// Mean of its points, base frame, metres.
    pub centroid_m: [f64; 3],
}

/// Every parameter of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionParams {
    /// Depths kept from depth images.
    pub depth_range: DepthRange,
    /// Normal estimation; `None` picks [`NormalParams::for_width`] of each image.
    pub normals: Option<NormalParams>,
    /// Region of interest when the camera pose is known (robot base frame).
    pub roi_posed: RegionOfInterest,
    /// Region of interest in the estimated frame of a file without pose.
    pub roi_estimated: RegionOfInterest,
    /// Plane search.
    pub plane: PlaneParams,
    /// Height band above the plane.
    pub tabletop: TabletopParams,
    /// How the points above the support become objects.
    pub segmentation: SegmentationMethod,
    /// Thresholds of the organized segmentation.
    pub surfaces: SurfaceParams,
    /// The depth noise; `None` measures it on each frame's support plane (Kinect-class when
    /// there is no plane to measure on).
    pub noise: Option<DepthNoise>,
    /// Gap that separates two objects in Euclidean clustering, metres. The default, 5 cm, keeps the walls of a bowl or
    /// pot that occlusion separates by 3.5 cm together (mOSD learn36) but joins a laptop and a
    /// box 2.8 cm apart (the grabber frame needs 2.5 cm); see the clustering module.
    pub cluster_tolerance_m: f32,
    /// Fewest points of an object, as a fraction of the image's pixels (0.0015: 460 at 640x480,
    /// 28 at 160x120: a 2 cm cube at 1 m).
    pub min_cluster_fraction: f32,
    /// Most points of an object, as a fraction of the image's pixels.
    pub max_cluster_fraction: f32,
    /// Report segments cut by the edge of the sensor's view (a pixel within
    /// `edge_margin_fraction × width` of the image's top or bottom row or of the first or last
    /// column that holds data) as obstacle points instead of objects: their extent is unknown.
    pub drop_cut_objects: bool,
    /// Margin of the cut test, as a fraction of the image width (at least 2 pixels).
    pub edge_margin_fraction: f32,
}

impl Default for PerceptionParams {
    fn default() -> Self {
        PerceptionParams {
            depth_range: DepthRange::default(),
            normals: None,
            roi_posed: RegionOfInterest::robot(),
            roi_estimated: RegionOfInterest::below_camera(),
            plane: PlaneParams::default(),
            tabletop: TabletopParams::default(),
            segmentation: SegmentationMethod::default(),
            surfaces: SurfaceParams::default(),
            noise: None,
            cluster_tolerance_m: 0.05,
            min_cluster_fraction: 0.0015,
            max_cluster_fraction: 0.25,
            drop_cut_objects: true,
            edge_margin_fraction: 0.01,
        }
    }
}

/// The support plane of a scene and its hull.
#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    /// The fitted plane and its inliers.
    pub fit: PlaneFit,
    /// Convex hull of the inliers in the base frame's x-y plane.
    pub hull: ConvexHull,
}

/// The segmentation of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    /// The base frame everything is expressed in; `None` when it could not be found.
    pub base: Option<BaseFrame>,
    /// The support plane, if found.
    pub support: Option<Support>,
    /// Objects in the order of their first pixel.
    pub objects: Vec<SegmentedObject>,
    /// Points above the plane in segments not reported as objects (see `dropped`).
    pub other_points: Vec<[f32; 3]>,
    /// The segments not reported as objects, with the reason.
    pub dropped: Vec<DroppedSegment>,
    /// The depth noise the thresholds used (measured on the plane, or the configured one).
    pub noise: DepthNoise,
    /// Why the scene is empty, when it is.
    pub note: Option<String>,
    /// Time per stage.
    pub timings: StageTimings,
}

impl Scene {
    fn empty(width: usize, height: usize, note: String) -> Self {
        Scene {
            width,
            height,
            base: None,
            support: None,
            objects: Vec::new(),
            other_points: Vec::new(),
            dropped: Vec::new(),
            noise: DepthNoise::default(),
            note: Some(note),
            timings: StageTimings::default(),
        }
    }
}

/// A frame that cannot be perceived at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PerceiveError {
    /// The frame is malformed.
    #[error("depth frame {sequence}: {source}")]
    Frame {
        /// The frame's sequence number.
        sequence: u64,
        /// What is wrong with it.
        source: CloudError,
    },
}

/// The pipeline with its parameters and reusable buffers: allocate once, perceive every frame.
#[derive(Debug, Default)]
pub struct Perception {
    params: PerceptionParams,
    estimator: IntegralNormals,
    normals: Normals,
    up: UpEstimator,
    planes: PlaneFinder,
    above: PointsAbove,
    clusterer: EuclideanClusterer,
    surfaces: SurfaceSegmenter,
    members: Vec<u32>,
    starts: Vec<u32>,
    cursor: Vec<u32>,
    all: Vec<u32>,
    view: ViewExtent,
    object: PointsAbove,
    excluded: Vec<BaseBox>,
    region: Option<BaseBox>,
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl Perception {
    /// A pipeline with these parameters.
    pub fn new(params: PerceptionParams) -> Self {
        Perception {
            params,
            ..Self::default()
        }
    }

    /// The parameters.
    pub fn params(&self) -> &PerceptionParams {
        &self.params
    }

    /// Replaces the region of interest of posed frames (the band where support planes are
    /// looked for).
    pub fn set_roi_posed(&mut self, roi: RegionOfInterest) {
        self.params.roi_posed = roi;
    }

    /// Boxes of the base frame whose points are ignored from now on (the robot's hands and
    /// what they hold: a self-filter); empty to ignore none.
    pub fn set_excluded(&mut self, boxes: Vec<BaseBox>) {
        self.excluded = boxes;
    }

    /// Free-space mode from now on for posed frames: no support plane is looked for; the
    /// objects are the clusters of the points inside `region` (base frame), with heights
    /// measured from its bottom — an object a person holds out, say. `None`: table-top mode.
    pub fn set_region(&mut self, region: Option<BaseBox>) {
        self.region = region;
    }

    /// The normals of the last perceived image.
    pub fn normals(&self) -> &Normals {
        &self.normals
    }

    /// Perceives a robot depth frame, placed by its camera pose; the cloud's construction counts
    /// into the normals stage.
    pub fn perceive_frame(
        &mut self,
        frame: &DepthFrame,
    ) -> Result<(Scene, OrganizedCloud), PerceiveError> {
        let started = Instant::now();
        let cloud =
            OrganizedCloud::from_frame(frame, self.params.depth_range).map_err(|source| {
                PerceiveError::Frame {
                    sequence: frame.sequence,
                    source,
                }
            })?;
        let build_ms = ms_since(started);
        let mut scene = self.perceive(&cloud, Orientation::Pose(frame.t_base_camera));
        scene.timings.normals_ms += build_ms;
        scene.timings.total_ms += build_ms;
        Ok((scene, cloud))
    }

    /// Perceives an organized cloud in the camera frame.
    pub fn perceive(&mut self, cloud: &OrganizedCloud, orientation: Orientation) -> Scene {
        let (width, height) = (cloud.width(), cloud.height());
        let started = Instant::now();
        if cloud.z().iter().all(|z| z.is_nan()) {
            return Scene::empty(
                width,
                height,
                "all depth invalid: no pixel holds a reading".into(),
            );
        }
        let normal_params = self.params.normals.unwrap_or_else(|| NormalParams {
            noise: DepthNoise::from_image(cloud),
            ..NormalParams::for_width(width)
        });
        self.estimator
            .estimate(cloud, &normal_params, &mut self.normals);
        let normals_ms = ms_since(started);

        let plane_started = Instant::now();
        let base = match BaseFrame::resolve_with(orientation, &self.normals, &mut self.up) {
            Ok(base) => base,
            Err(e) => {
                let mut scene = Scene::empty(width, height, e.to_string());
                scene.timings = timings(normals_ms, ms_since(plane_started), 0.0);
                return scene;
            }
        };
        let roi = match orientation {
            Orientation::Pose(_) => self.params.roi_posed,
            _ => self.params.roi_estimated,
        };
        let region = match orientation {
            Orientation::Pose(_) => self.region,
            _ => None,
        };
        let (fit, hull) = if let Some(region) = region {
            // Free space: the region's bottom plays the support's part.
            let fit = PlaneFit {
                normal: [0.0, 0.0, 1.0],
                offset_m: region.min_m[2],
                inlier_pixels: Vec::new(),
                candidates: 0,
            };
            let [x0, y0, _] = region.min_m;
            let [x1, y1, _] = region.max_m;
            let hull = ConvexHull::of_points(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
            (fit, hull)
        } else {
            let fit = match self
                .planes
                .find(cloud, &self.normals, &base, &roi, &self.params.plane)
            {
                Ok(fit) => fit,
                Err(e) => {
                    let mut scene = Scene::empty(width, height, e.to_string());
                    scene.base = Some(base);
                    scene.timings = timings(normals_ms, ms_since(plane_started), 0.0);
                    return scene;
                }
            };
            let hull = support_hull(cloud, &base, &fit);
            (fit, hull)
        };
        points_above(
            cloud,
            &base,
            &fit,
            &hull,
            &self.params.tabletop,
            roi.max_distance_m,
            &mut self.above,
        );
        self.above.remove_inside(&self.excluded);
        if let Some(region) = region {
            self.above.retain_inside(&region);
        }
        let plane_ms = ms_since(plane_started);

        let objects_started = Instant::now();
        let mut scene = Scene {
            width,
            height,
            base: Some(base),
            support: None,
            objects: Vec::new(),
            other_points: Vec::new(),
            dropped: Vec::new(),
            noise: self
                .params
                .noise
                .unwrap_or_else(|| DepthNoise::from_plane(cloud, &base, &fit).unwrap_or_default()),
            note: None,
            timings: StageTimings::default(),
        };
        let reach = Reach {
            radius_px: normal_params.radius_px,
            max_distance_m: if region.is_some() {
                f32::INFINITY
            } else {
                roi.max_distance_m
            },
        };
        if let Err(note) = self.objects(cloud, &base, &fit, reach, &mut scene) {
            scene.note = Some(note);
        }
        if scene.objects.is_empty() && scene.note.is_none() {
            scene.note = Some(no_objects_note(self.above.len(), &scene.dropped));
        }
        scene.support = Some(Support { fit, hull });
        scene.timings = timings(normals_ms, plane_ms, ms_since(objects_started));
        scene
    }

    /// Clusters the points above the plane and describes each cluster of acceptable size.
    fn objects(
        &mut self,
        cloud: &OrganizedCloud,
        base: &BaseFrame,
        fit: &PlaneFit,
        reach: Reach,
        scene: &mut Scene,
    ) -> Result<(), String> {
        let above = &self.above;
        let pixels = (cloud.width() * cloud.height()) as f32;
        let min = ((self.params.min_cluster_fraction * pixels) as usize).max(3);
        let max = ((self.params.max_cluster_fraction * pixels) as usize).max(min);
        let (labels, components) = match self.params.segmentation {
            SegmentationMethod::Euclidean => {
                self.clusterer
                    .cluster(
                        &above.x,
                        &above.y,
                        &above.z,
                        self.params.cluster_tolerance_m,
                    )
                    .map_err(|e| e.to_string())?;
                (self.clusterer.labels(), self.clusterer.component_count())
            }
            SegmentationMethod::Organized => {
                self.surfaces.segment(
                    cloud,
                    &self.normals,
                    above,
                    scene.noise,
                    &self.params.surfaces,
                    reach.radius_px,
                    min,
                );
                (self.surfaces.labels(), self.surfaces.component_count())
            }
        };
        group_by_label(
            labels,
            components,
            &mut self.starts,
            &mut self.members,
            &mut self.cursor,
        );
        if self.params.drop_cut_objects {
            self.view.measure(cloud);
        }
        let margin = ((self.params.edge_margin_fraction * cloud.width() as f32) as u32).max(2);
        for c in 0..components {
            let members = &self.members[self.starts[c] as usize..self.starts[c + 1] as usize];
            let mut split = RowMajor::new(cloud.width());
            // The cut test only for clusters of an object's size (the others are obstacle
            // points either way).
            let sized = (min..=max).contains(&members.len());
            // Cut by the edge of the view, or by the region's range (points beyond it were
            // never looked at).
            let range_m = (reach.max_distance_m - RANGE_MARGIN_M).max(0.0);
            let cut = sized
                && self.params.drop_cut_objects
                && members.iter().any(|&k| {
                    let k = k as usize;
                    let (r, c) = split.row_col(above.pixel[k]);
                    self.view.near_edge(r, c, margin)
                        || above.x[k] * above.x[k] + above.y[k] * above.y[k] > range_m * range_m
                });
            if sized && !cut {
                let object = &mut self.object;
                object.clear();
                // A gather per channel (exact-size extends: no capacity check per point).
                let gather = |from: &[f32], to: &mut Vec<f32>| {
                    to.extend(members.iter().map(|&k| from[k as usize]));
                };
                gather(&above.x, &mut object.x);
                gather(&above.y, &mut object.y);
                gather(&above.z, &mut object.z);
                gather(&above.height, &mut object.height);
                object
                    .pixel
                    .extend(members.iter().map(|&k| above.pixel[k as usize]));
                absorb_low_points(cloud, base, fit, &self.params.tabletop, object);
                self.all.clear();
                self.all.extend(0..object.len() as u32);
                scene
                    .objects
                    .push(describe(object, &self.all, fit, cloud.rgb()));
            } else {
                let start = scene.other_points.len();
                scene.other_points.extend(members.iter().map(|&k| {
                    [
                        above.x[k as usize],
                        above.y[k as usize],
                        above.z[k as usize],
                    ]
                }));
                let reason = if members.len() < min {
                    DropReason::TooSmall
                } else if members.len() > max {
                    DropReason::TooLarge
                } else {
                    DropReason::CutByView
                };
                scene
                    .dropped
                    .push(dropped(reason, &scene.other_points[start..]));
            }
        }
        Ok(())
    }
}

/// How far the objects stage looks: the normals' window radius (the organized segmentation's
/// crease stride) and the region of interest's horizontal range.
#[derive(Debug, Clone, Copy)]
struct Reach {
    radius_px: usize,
    max_distance_m: f32,
}

/// A segment with a point within this distance of the region's range is cut by it, metres.
const RANGE_MARGIN_M: f32 = 0.02;

/// A dropped segment of `points`.
fn dropped(reason: DropReason, points: &[[f32; 3]]) -> DroppedSegment {
    let mut sum = [0.0f64; 3];
    for p in points {
        for a in 0..3 {
            sum[a] += f64::from(p[a]);
        }
    }
    let n = points.len().max(1) as f64;
    DroppedSegment {
        reason,
        points: points.len(),
        centroid_m: sum.map(|s| s / n),
    }
}

/// The note of a scene without objects: the points above the plane and what was dropped.
fn no_objects_note(above: usize, dropped: &[DroppedSegment]) -> String {
    let mut note = format!("no objects on the plane: {above} points above it");
    for reason in [
        DropReason::TooLarge,
        DropReason::CutByView,
        DropReason::TooSmall,
    ] {
        let (n, points) = dropped
            .iter()
            .filter(|d| d.reason == reason)
            .fold((0, 0), |(n, p), d| (n + 1, p + d.points));
        if n > 0 {
            note.push_str(&format!(
                "; {n} segments {} ({points} points)",
                reason.name().replace('_', " ")
            ));
        }
    }
    note
}

/// The sensor's field of view in the image: the image's rows, and the columns between the first
/// and the last that hold data in at least [`VIEW_COLUMN_FRACTION`] of their pixels. A
/// horizontal-baseline sensor (structured light, stereo) has no depth in a band of columns at
/// one side, where the second view does not overlap; rows without data are the scene (a far
/// background out of range above the table), not the view's edge, so an object standing into
/// them is whole.
#[derive(Debug, Default)]
struct ViewExtent {
    valid_per_column: Vec<u32>,
    first_column: u32,
    last_column: u32,
    rows: u32,
}

/// Fraction of a column's pixels that must hold data for the column to be inside the view.
const VIEW_COLUMN_FRACTION: f32 = 0.1;

impl ViewExtent {
    fn measure(&mut self, cloud: &OrganizedCloud) {
        measure_view(self, cloud);
        let needed = (VIEW_COLUMN_FRACTION * cloud.height() as f32) as u32;
        let inside = |n: &u32| *n > needed.max(1) - 1;
        self.first_column = self.valid_per_column.iter().position(inside).unwrap_or(0) as u32;
        self.last_column = self
            .valid_per_column
            .iter()
            .rposition(inside)
            .unwrap_or(cloud.width().saturating_sub(1)) as u32;
        self.rows = cloud.height() as u32;
    }

    /// True when pixel `(r, c)` lies within `margin` pixels of the edge of the view.
    fn near_edge(&self, r: usize, c: usize, margin: u32) -> bool {
        let (r32, c32) = (r as u32, c as u32);
        c32 < self.first_column.saturating_add(margin)
            || c32.saturating_add(margin) > self.last_column
            || r32 < margin
            || r32.saturating_add(margin) >= self.rows
    }
}

/// Counts the valid pixels of each column (a branch-free pass over the rows that vectorises),
/// compiled for AVX2 too.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn measure_view(view: &mut ViewExtent, cloud: &OrganizedCloud) {
    let w = cloud.width();
    view.valid_per_column.clear();
    view.valid_per_column.resize(w, 0);
    for row in cloud.z().chunks_exact(w.max(1)) {
        for (n, v) in view.valid_per_column.iter_mut().zip(row) {
            *n += u32::from(!v.is_nan());
        }
    }
}

fn timings(normals_ms: f64, plane_ms: f64, objects_ms: f64) -> StageTimings {
    StageTimings {
        normals_ms,
        plane_ms,
        objects_ms,
        total_ms: normals_ms + plane_ms + objects_ms,
    }
}
