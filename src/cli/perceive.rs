//! `mantis perceive FILE`: one-shot table-top perception of an organized PCD file, a 16-bit
//! PNG depth image (with an intrinsics file) or the depth frames of a ROS 2 bag's topic
//! ([`super::ros2_bag`]), printed as text or as JSON (its keys are listed in
//! docs/json-outputs.md).
//!
//! The command is built to be extended: [`perceive_file`] returns the perceived scene with its
//! organized image and median timings, [`scene_output`] turns it into the JSON output
//! ([`PerceiveOutput`]), to which other steps add fields. `--grasps` plans a grasp for every object ([`grasps`]; the robot
//! stands as [`robot_placement`] says) and, with `--render`, draws the plans next to the
//! segmentation ([`grasp_picture`]).

mod grasp_picture;
mod grasps;
mod robot_placement;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use interfaces::StageTimings;
use perception::{
    DepthRange, OrganizedCloud, Orientation, Perception, PerceptionParams, Scene,
    SegmentationMethod, find_intrinsics, read_depth_png, read_pcd,
};
use serde::Serialize;

use super::rounding::{round, round_all};

use self::robot_placement::RobotPlacement;
use super::ros2_bag::{BagFrame, FrameSelection, Ros2Bag};

/// Arguments of `mantis perceive`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Organized point cloud (.pcd: ascii, binary or binary_compressed), 16-bit depth image
    /// (.png, with an intrinsics file), a directory `mantis sim --snapshot` wrote, or a ROS 2
    /// bag (.mcap, with --topic).
    pub file: PathBuf,
    /// With a ROS 2 bag: the depth topic, sensor_msgs/msg/Image (16UC1 millimetres, 32FC1
    /// metres) or sensor_msgs/msg/PointCloud2 (organized or not).
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// With a bag's image topic: its sensor_msgs/msg/CameraInfo topic (default: camera_info
    /// beside the image topic, else the bag's only camera info topic).
    #[arg(long, value_name = "TOPIC", requires = "topic")]
    pub camera_info: Option<String>,
    /// With a bag: perceive the frame recorded nearest to SECONDS after the bag's first
    /// message (default: the topic's first frame).
    #[arg(long, value_name = "SECONDS", requires = "topic", conflicts_with = "all", value_parser = parse_seconds, allow_hyphen_values = true)]
    pub at: Option<f64>,
    /// With a bag: perceive every frame of the topic, one result each (with --json one JSON
    /// object per line).
    #[arg(long, requires = "topic", conflicts_with = "render")]
    pub all: bool,
    /// "Up" in the camera's optical frame (x right, y down, z forward), e.g. 0,-1,0; when
    /// absent, a snapshot directory's camera pose (its `camera.toml`), else estimated from the
    /// dominant planar normals.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_up, allow_hyphen_values = true)]
    pub up: Option<[f64; 3]>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write a picture of the segmentation (objects over the depth image, hull, box axes).
    #[arg(long, value_name = "OUT.png")]
    pub render: Option<PathBuf>,
    /// Run the pipeline N times and report the median time of each stage.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Intrinsics of a PNG depth image (TOML or JSON: fx, fy, cx, cy, depth_scale); default
    /// `<FILE stem>.toml` or `intrinsics.toml` beside the image.
    #[arg(long, value_name = "FILE")]
    pub intrinsics: Option<PathBuf>,
    /// Segmentation method: `organized` (default: cuts at depth jumps and concave creases) or
    /// `euclidean` (the seed paper's clustering at --cluster-tolerance).
    #[arg(long, value_name = "organized|euclidean", value_parser = parse_segmentation)]
    pub segmentation: Option<SegmentationMethod>,
    /// Gap that separates objects in Euclidean clustering, metres (default 0.05).
    #[arg(long, value_name = "M")]
    pub cluster_tolerance: Option<f32>,
    /// Keep every N-th pixel of every N-th row before perceiving (4: 640x480 becomes 160x120).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub subsample: u32,
    /// Plan a grasp for every object (seed paper, Sec. V) and print the choice and the
    /// rejections by reason; with --json the `grasps` array, with --render a top-down panel
    /// per object next to the segmentation.
    #[arg(long)]
    pub grasps: bool,
    /// With --grasps, list every candidate with its score or rejection reason.
    #[arg(long, requires = "grasps")]
    pub candidates: bool,
    /// With --grasps, the robot's base origin this far ahead of the camera along the
    /// horizontal viewing direction, metres (0: straight below the camera).
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub robot_ahead: f64,
    /// With --grasps, the shoulders' height above the support plane, metres.
    #[arg(long, value_name = "M", default_value_t = 0.30)]
    pub shoulder_above_plane: f64,
}

/// Parses a segmentation method name (`organized`, `euclidean`).
pub fn parse_segmentation(text: &str) -> Result<SegmentationMethod, String> {
    text.parse()
        .map_err(|e: perception::UnknownSegmentation| e.to_string())
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s >= 0.0 => Ok(s),
        _ => Err(format!(
            "`{text}` is not a time in the bag; give seconds after its first message, 0 or more"
        )),
    }
}

fn parse_up(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!(
            "`{text}` is not X,Y,Z; give three numbers, e.g. 0,-1,0"
        ));
    };
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("`{s}` in `{text}` is not a number"))
    };
    let up = [number(x)?, number(y)?, number(z)?];
    if up.iter().any(|v| !v.is_finite()) || up.iter().all(|v| *v == 0.0) {
        return Err(format!(
            "`{text}` is not a direction; give finite numbers, not all zero"
        ));
    }
    Ok(up)
}

/// The result of perceiving a file: its organized image, the scene of the last run and the
/// median timings over all runs.
#[derive(Debug)]
pub struct Perceived {
    /// The organized cloud the scene was segmented from.
    pub cloud: OrganizedCloud,
    /// The scene (base frame: the estimated one, or the one `--up` defines).
    pub scene: Scene,
    /// Median time of each stage over the runs.
    pub timings: StageTimings,
    /// The segmentation method used.
    pub segmentation: SegmentationMethod,
}

/// Reads `file` as PCD or PNG depth, or a `mantis sim --snapshot` directory as its
/// `depth.png` (with the `intrinsics.toml` beside it).
pub fn read_cloud(file: &Path, intrinsics: Option<&Path>) -> anyhow::Result<OrganizedCloud> {
    if file.is_dir() {
        let depth = file.join("depth.png");
        anyhow::ensure!(
            depth.is_file(),
            "{}: a directory without depth.png; give a .pcd file, a 16-bit .png depth image or \
             a directory `mantis sim --snapshot` wrote",
            file.display()
        );
        return read_cloud(&depth, intrinsics);
    }
    let extension = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("pcd") => Ok(read_pcd(file)?),
        Some("png") => {
            let intrinsics = find_intrinsics(file, intrinsics)?;
            Ok(read_depth_png(file, &intrinsics, DepthRange::default())?)
        }
        _ => anyhow::bail!(
            "{}: unknown file type; give an organized .pcd or a 16-bit .png depth image",
            file.display()
        ),
    }
}

/// Perceives the file `args.file` `args.repeat` times.
pub fn perceive_file(args: &Args) -> anyhow::Result<Perceived> {
    perceive_cloud(read_cloud(&args.file, args.intrinsics.as_deref())?, args)
}

/// Perceives `cloud` `args.repeat` times with the settings of `args`.
pub fn perceive_cloud(mut cloud: OrganizedCloud, args: &Args) -> anyhow::Result<Perceived> {
    if args.subsample > 1 {
        cloud = cloud.subsample(args.subsample as usize)?;
    }
    let mut params = PerceptionParams::default();
    if let Some(method) = args.segmentation {
        params.segmentation = method;
    }
    if let Some(t) = args.cluster_tolerance {
        anyhow::ensure!(
            t.is_finite() && t > 0.0,
            "--cluster-tolerance {t} must be a positive distance in metres"
        );
        params.cluster_tolerance_m = t;
    }
    let orientation = match (args.up, args.file.is_dir()) {
        (Some(up), _) => Orientation::Up(up),
        (None, true) => sim::snapshot::read_camera_pose(&args.file)?
            .map_or(Orientation::Estimate, Orientation::Pose),
        (None, false) => Orientation::Estimate,
    };
    let mut perception = Perception::new(params);
    let mut runs = Vec::with_capacity(args.repeat as usize);
    let mut scene = perception.perceive(&cloud, orientation);
    runs.push(scene.timings);
    for _ in 1..args.repeat {
        scene = perception.perceive(&cloud, orientation);
        runs.push(scene.timings);
    }
    Ok(Perceived {
        segmentation: perception.params().segmentation,
        cloud,
        timings: median_timings(&runs),
        scene,
    })
}

fn median_timings(runs: &[StageTimings]) -> StageTimings {
    let median = |f: fn(&StageTimings) -> f64| {
        let mut v: Vec<f64> = runs.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    StageTimings {
        normals_ms: median(|t| t.normals_ms),
        plane_ms: median(|t| t.plane_ms),
        objects_ms: median(|t| t.objects_ms),
        total_ms: median(|t| t.total_ms),
    }
}

/// `mantis perceive FILE --json`: the segmented scene (fields in docs/json-outputs.md).
#[derive(Debug, Serialize)]
pub struct PerceiveOutput {
    /// The organized image's size.
    pub frame: FrameSize,
    /// The support plane, if one was found.
    pub plane: Option<PlaneOutput>,
    /// One per object on the plane, in the text output's order.
    pub objects: Vec<ObjectOutput>,
    /// Median stage times over `--repeat N`.
    pub timings_ms: TimingsOutput,
    /// `organized` or `euclidean`.
    pub segmentation: &'static str,
    /// The depth noise model used: σ per m² of depth.
    pub noise_sigma_per_m2: f64,
    /// Segments that are not objects.
    pub dropped: DroppedOutput,
    /// Why the scene is empty or partial.
    pub note: Option<String>,
    /// The base frame's up direction in the camera frame.
    pub up_camera: Option<[f64; 3]>,
    /// From a ROS 2 bag: where the frame came from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bag: Option<BagOutput>,
    /// With `--grasps`: where the plans place the robot and a plan per object.
    #[serde(flatten)]
    pub grasps: Option<grasps::GraspsOutput>,
}

/// An image size, pixels.
#[derive(Debug, Serialize)]
pub struct FrameSize {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// The support plane in the base frame.
#[derive(Debug, Serialize)]
pub struct PlaneOutput {
    /// Unit normal.
    pub normal: [f64; 3],
    /// Its height, metres.
    pub height_m: f64,
    /// Its inlier pixels.
    pub inliers: usize,
    /// The convex hull's vertices `[x, y]`, metres.
    pub hull: Vec<[f64; 2]>,
}

/// One segmented object, base frame.
#[derive(Debug, Serialize)]
pub struct ObjectOutput {
    /// Its number (as in `object 0` and the rendering).
    pub id: usize,
    /// Mean of its points.
    pub centroid_m: [f64; 3],
    /// Centre of its oriented bounding box.
    pub box_center_m: [f64; 3],
    /// The box's size along its major and minor axes and its height.
    pub extents_m: [f64; 3],
    /// The box's major and minor horizontal axes, unit vectors.
    pub axes: [[f64; 2]; 2],
    /// Top of the object above the plane, metres.
    pub height_m: f64,
    /// Its number of points.
    pub points: usize,
    /// Mean colour, when the cloud has colour.
    pub mean_rgb: Option<[u8; 3]>,
    /// Its pixel indices (row × width + column).
    pub pixels: Vec<u32>,
}

/// Median stage times, milliseconds.
#[derive(Debug, Serialize)]
pub struct TimingsOutput {
    /// Normal estimation.
    pub normals: f64,
    /// Plane fit.
    pub plane: f64,
    /// Segmentation into objects.
    pub objects: f64,
    /// The whole pipeline.
    pub total: f64,
    /// With `--grasps`: planning every object.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planning: Option<f64>,
}

/// The segments that are not objects.
#[derive(Debug, Serialize)]
pub struct DroppedOutput {
    /// Each segment too large or cut by the view.
    pub segments: Vec<DroppedSegment>,
    /// The too-small segments (noise, fragments), summed up.
    pub too_small: TooSmall,
}

/// A segment too large or cut by the view.
#[derive(Debug, Serialize)]
pub struct DroppedSegment {
    /// `too_large` or `cut_by_view`.
    pub reason: &'static str,
    /// Its number of points.
    pub points: usize,
    /// Mean of its points, base frame.
    pub centroid_m: [f64; 3],
}

/// The too-small segments summed up.
#[derive(Debug, Serialize)]
pub struct TooSmall {
    /// Their number.
    pub segments: usize,
    /// Their points summed.
    pub points: usize,
}

/// Where in a ROS 2 bag a frame came from.
#[derive(Debug, Serialize)]
pub struct BagOutput {
    /// The topic.
    pub topic: String,
    /// Its place among the topic's messages, from 0.
    pub index: usize,
    /// Recorded this long after the bag's first message, seconds.
    pub log_time_s: f64,
    /// The message header's stamp, seconds.
    pub stamp_s: f64,
}

/// The scene's JSON output (without `grasps` and `bag`), numbers rounded as
/// docs/json-outputs.md says.
pub fn scene_output(p: &Perceived) -> PerceiveOutput {
    let scene = &p.scene;
    let plane = scene.support.as_ref().map(|s| PlaneOutput {
        normal: round_all(s.fit.normal, 4),
        height_m: round(s.fit.offset_m, 4),
        inliers: s.fit.inlier_pixels.len(),
        hull: s.hull.vertices().iter().map(|v| round_all(*v, 4)).collect(),
    });
    let objects = scene
        .objects
        .iter()
        .enumerate()
        .map(|(id, o)| ObjectOutput {
            id,
            centroid_m: round_all(o.centroid_m, 4),
            box_center_m: round_all(o.box_center_m, 4),
            extents_m: round_all(o.extents_m, 4),
            axes: o.axes.map(|a| round_all(a, 4)),
            height_m: round(o.height_m, 4),
            points: o.points_base.len(),
            mean_rgb: o.mean_rgb,
            pixels: o.pixels.clone(),
        })
        .collect();
    let t = &p.timings;
    PerceiveOutput {
        frame: FrameSize {
            width: scene.width,
            height: scene.height,
        },
        plane,
        objects,
        timings_ms: TimingsOutput {
            normals: round(t.normals_ms, 3),
            plane: round(t.plane_ms, 3),
            objects: round(t.objects_ms, 3),
            total: round(t.total_ms, 3),
            planning: None,
        },
        segmentation: p.segmentation.name(),
        noise_sigma_per_m2: round(f64::from(scene.noise.sigma_per_m2), 6),
        dropped: dropped_output(scene),
        note: scene.note.clone(),
        up_camera: scene
            .base
            .map(|b| b.up_in_camera().map(|v| round(f64::from(v), 4))),
        grasps: None,
        bag: None,
    }
}

/// The dropped segments: each one too large or cut by the view with its size, centroid and
/// reason, the too-small ones (noise, fragments) summed up.
fn dropped_output(scene: &Scene) -> DroppedOutput {
    let mut too_small = TooSmall {
        segments: 0,
        points: 0,
    };
    let mut segments = Vec::new();
    for d in &scene.dropped {
        if d.reason == perception::DropReason::TooSmall {
            too_small.segments += 1;
            too_small.points += d.points;
        } else {
            segments.push(DroppedSegment {
                reason: d.reason.name(),
                points: d.points,
                centroid_m: round_all(d.centroid_m, 4),
            });
        }
    }
    DroppedOutput {
        segments,
        too_small,
    }
}

fn print_text(p: &Perceived) {
    let scene = &p.scene;
    println!("frame {}x{}", scene.width, scene.height);
    match &scene.support {
        Some(s) => println!(
            "plane: height {:.3} m, normal [{:.3}, {:.3}, {:.3}], {} inliers, hull of {} vertices",
            s.fit.offset_m,
            s.fit.normal[0],
            s.fit.normal[1],
            s.fit.normal[2],
            s.fit.inlier_pixels.len(),
            s.hull.vertices().len()
        ),
        None => println!("plane: none"),
    }
    for (id, o) in scene.objects.iter().enumerate() {
        println!(
            "object {id}: centre [{:.3}, {:.3}, {:.3}] m, extents {:.3} x {:.3} x {:.3} m, height {:.3} m, {} points",
            o.box_center_m[0],
            o.box_center_m[1],
            o.box_center_m[2],
            o.extents_m[0],
            o.extents_m[1],
            o.extents_m[2],
            o.height_m,
            o.points_base.len()
        );
    }
    for d in &scene.dropped {
        if d.reason != perception::DropReason::TooSmall {
            println!(
                "dropped: {} points at [{:.3}, {:.3}, {:.3}] m: {}",
                d.points,
                d.centroid_m[0],
                d.centroid_m[1],
                d.centroid_m[2],
                d.reason.name().replace('_', " ")
            );
        }
    }
    if let Some(note) = &scene.note {
        println!("note: {note}");
    }
    let t = &p.timings;
    println!(
        "timings (median of runs): normals {:.2} ms, plane {:.2} ms, objects {:.2} ms, total {:.2} ms",
        t.normals_ms, t.plane_ms, t.objects_ms, t.total_ms
    );
}

/// Runs `mantis perceive`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let placement = RobotPlacement {
        base_ahead_m: args.robot_ahead,
        shoulder_above_support_m: args.shoulder_above_plane,
    };
    placement.validate()?;
    if Ros2Bag::is_mcap(&args.file) {
        return run_bag(&args, &placement);
    }
    anyhow::ensure!(
        args.topic.is_none(),
        "{}: --topic reads a ROS 2 bag (.mcap); this is not one",
        args.file.display()
    );
    let perceived = perceive_file(&args)?;
    report(&args, &placement, &perceived, None)?;
    Ok(ExitCode::SUCCESS)
}

/// Perceives the frames of a ROS 2 bag's depth topic that `--at`/`--all` select.
fn run_bag(args: &Args, placement: &RobotPlacement) -> anyhow::Result<ExitCode> {
    let bag = Ros2Bag::open(&args.file)?;
    let Some(topic) = &args.topic else {
        let topics: Vec<String> = bag
            .topics()
            .map(|t| format!("{} ({})", t.name, t.type_name))
            .collect();
        anyhow::bail!(
            "{} is a bag: give the depth topic with --topic; its topics: {}",
            args.file.display(),
            topics.join(", ")
        );
    };
    let selection = match (args.at, args.all) {
        (_, true) => FrameSelection::All,
        (Some(seconds), false) => FrameSelection::At(seconds),
        (None, false) => FrameSelection::First,
    };
    bag.for_each_frame(topic, args.camera_info.as_deref(), selection, |frame| {
        let BagFrame {
            index,
            log_time_s,
            stamp_s,
            cloud,
        } = frame;
        let perceived = perceive_cloud(cloud, args)?;
        let source = FrameSource {
            topic,
            index,
            log_time_s,
            stamp_s,
        };
        report(args, placement, &perceived, Some(&source))
    })?;
    Ok(ExitCode::SUCCESS)
}

/// Where in a bag a perceived frame came from.
#[derive(Debug)]
struct FrameSource<'a> {
    topic: &'a str,
    index: usize,
    log_time_s: f64,
    stamp_s: f64,
}

/// Renders, plans grasps for and prints one perceived frame.
fn report(
    args: &Args,
    placement: &RobotPlacement,
    perceived: &Perceived,
    source: Option<&FrameSource<'_>>,
) -> anyhow::Result<()> {
    let with_candidates = args.candidates || args.render.is_some();
    let grasps = args
        .grasps
        .then(|| grasps::plan_scene(&perceived.scene, placement, with_candidates, args.repeat));
    if let Some(out) = &args.render {
        let mut picture = perception::render(&perceived.cloud, &perceived.scene);
        if let Some(grasps) = &grasps {
            picture = grasp_picture::compose(&picture, &perceived.scene, grasps);
        }
        perception::write_png(&picture, out).with_context(|| "--render")?;
    }
    if args.json {
        let mut out = scene_output(perceived);
        if let Some(grasps) = &grasps {
            out.timings_ms.planning = Some(round(grasps.planning_ms, 4));
            out.grasps = Some(grasps::output(grasps, args.candidates));
        }
        out.bag = source.map(|s| BagOutput {
            topic: s.topic.to_owned(),
            index: s.index,
            log_time_s: round(s.log_time_s, 6),
            stamp_s: round(s.stamp_s, 6),
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        if let Some(s) = source {
            println!(
                "bag: {} message {} at {:.3} s (stamp {:.3} s)",
                s.topic, s.index, s.log_time_s, s.stamp_s
            );
        }
        print_text(perceived);
        if let Some(grasps) = &grasps {
            grasps::print_text(grasps, args.candidates, args.repeat);
        }
    }
    Ok(())
}
