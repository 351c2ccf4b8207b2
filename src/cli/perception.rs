//! `mantis perception`: the perception service as its own process; with `--ros2` also a ROS 2
//! node on rmw_zenoh ([`super::perception_ros2`]).

use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use perception::service::{ServiceConfig, start};

use super::ZenohArgs;
use super::perception_ros2::{self, Ros2Options};

/// Arguments of `mantis perception`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub zenoh: ZenohArgs,
    /// How long a fresh query waits for the camera trigger, milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 2000)]
    pub trigger_timeout_ms: u64,
    /// Do not subscribe to the camera stream: perceive only the frames fresh queries trigger
    /// (as `mantis run` does; the camera then renders nothing nobody asked for).
    #[arg(long)]
    pub no_stream: bool,
    /// Segmentation: `organized` (default: cuts at depth jumps and concave creases) or
    /// `euclidean` (the seed paper's clustering).
    #[arg(long, value_name = "organized|euclidean", value_parser = super::perceive::parse_segmentation)]
    pub segmentation: Option<perception::SegmentationMethod>,
    /// Also be a ROS 2 node on rmw_zenoh (`mantis_perception`): depth images in, the camera
    /// pose from /tf and /tf_static, the objects out as a visualization_msgs/MarkerArray and a
    /// vision_msgs/Detection3DArray.
    #[arg(long, requires_all = ["depth", "camera_info"], conflicts_with = "no_stream")]
    pub ros2: bool,
    /// With --ros2: the sensor_msgs/msg/Image depth topic (16UC1 or 32FC1).
    #[arg(long, value_name = "TOPIC", requires = "ros2")]
    pub depth: Option<String>,
    /// With --ros2: the depth image's sensor_msgs/msg/CameraInfo topic.
    #[arg(long, value_name = "TOPIC", requires = "ros2")]
    pub camera_info: Option<String>,
    /// With --ros2: the frame the camera pose is looked up in and objects are reported in.
    #[arg(
        long,
        value_name = "FRAME",
        default_value = "base_link",
        requires = "ros2"
    )]
    pub base_frame: String,
    /// With --ros2: the ROS domain id.
    #[arg(long, value_name = "N", default_value_t = 0, requires = "ros2")]
    pub domain_id: u32,
    /// With --ros2: the node's namespace.
    #[arg(long, value_name = "NS", default_value = "/", requires = "ros2")]
    pub namespace: String,
    /// With --ros2: the MarkerArray topic (relative names are in the namespace).
    #[arg(
        long,
        value_name = "TOPIC",
        default_value = "mantis/objects",
        requires = "ros2"
    )]
    pub objects_topic: String,
    /// With --ros2: the vision_msgs/msg/Detection3DArray topic.
    #[arg(
        long,
        value_name = "TOPIC",
        default_value = "mantis/detections",
        requires = "ros2"
    )]
    pub detections_topic: String,
}

/// Runs the service until Ctrl-C.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(async move {
        let ros2 = match (&args.depth, &args.camera_info) {
            (Some(depth), Some(camera_info)) if args.ros2 => {
                let options = Ros2Options {
                    domain_id: args.domain_id,
                    namespace: args.namespace.clone(),
                    depth: depth.clone(),
                    camera_info: camera_info.clone(),
                    base_frame: args.base_frame.clone(),
                    objects_topic: args.objects_topic.clone(),
                    detections_topic: args.detections_topic.clone(),
                };
                perception_ros2::validate(&options)?;
                Some(options)
            }
            _ => None,
        };
        let keys = args.zenoh.keys()?;
        let session = args.zenoh.options().open().await?;
        let mut config = ServiceConfig::new(keys.clone());
        config.trigger_timeout = Duration::from_millis(args.trigger_timeout_ms);
        config.subscribe = !args.no_stream;
        if let Some(method) = args.segmentation {
            config.params.segmentation = method;
        }
        let service = start(&session, config).await?;
        eprintln!(
            "perception: frames from {}, scenes on {}, queries on {}; Ctrl-C stops",
            keys.camera_depth(),
            keys.perception_objects(),
            keys.perception_query()
        );
        match ros2 {
            Some(options) => tokio::select! {
                stop = tokio::signal::ctrl_c() => stop.context("cannot wait for Ctrl-C")?,
                ended = perception_ros2::run(&session, &keys, options) => ended?,
            },
            None => tokio::signal::ctrl_c()
                .await
                .context("cannot wait for Ctrl-C")?,
        }
        eprintln!(
            "perception: {} stale frames dropped",
            service.dropped_frames()
        );
        drop(service);
        session
            .close()
            .await
            .map_err(|e| anyhow::anyhow!("cannot close the Zenoh session: {e}"))?;
        Ok(ExitCode::SUCCESS)
    })
}
