//! `mantis perception`: the perception service as its own process.

use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use perception::service::{ServiceConfig, start};

use super::ZenohArgs;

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
}

/// Runs the service until Ctrl-C.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(async move {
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
        tokio::signal::ctrl_c()
            .await
            .context("cannot wait for Ctrl-C")?;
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
