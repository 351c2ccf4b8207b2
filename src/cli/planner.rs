//! `mantis planner`: the grasp planner as a Zenoh service on `mantis/<robot>/planner/grasp`,
//! until Ctrl-C.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use interfaces::RobotGeometry;
use planner::PlannerOptions;
use planner::service::{PlannerConfig, serve_planner};

/// Arguments of `mantis planner`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Zenoh session options.
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
    /// Robot geometry as JSON (the fields of `interfaces::RobotGeometry`) for requests that
    /// carry none; the Cosero-like default when absent.
    #[arg(long, value_name = "FILE")]
    pub geometry: Option<PathBuf>,
    /// Side-grasp candidates on the ellipse around the object (1..=720).
    #[arg(long, default_value_t = 16, value_name = "N")]
    pub side_candidates: usize,
    /// Top-grasp positions along each principal axis (1..=200).
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub top_candidates: usize,
}

fn load_geometry(path: &Path) -> anyhow::Result<RobotGeometry> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let geometry: RobotGeometry = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}:{}:{}: {e}; expected a RobotGeometry JSON object",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    geometry
        .validate()
        .with_context(|| format!("{}", path.display()))?;
    Ok(geometry)
}

/// The service configuration the arguments describe, validated.
fn config(args: &Args) -> anyhow::Result<PlannerConfig> {
    let geometry = match &args.geometry {
        Some(path) => load_geometry(path)?,
        None => RobotGeometry::cosero(),
    };
    let options = PlannerOptions {
        side_candidates: args.side_candidates,
        top_candidates_per_axis: args.top_candidates,
        ..PlannerOptions::default()
    };
    options
        .validate()
        .context("--side-candidates / --top-candidates")?;
    Ok(PlannerConfig { geometry, options })
}

async fn serve(args: Args, config: PlannerConfig) -> anyhow::Result<ExitCode> {
    let keys = args.zenoh.keys()?;
    let session = args.zenoh.options().open().await?;
    let service = serve_planner(&session, &keys, config).await?;
    eprintln!("mantis planner: serving {} (Ctrl-C to stop)", service.key());
    tokio::signal::ctrl_c()
        .await
        .context("cannot wait for Ctrl-C")?;
    drop(service);
    session
        .close()
        .await
        .map_err(|e| anyhow::anyhow!("cannot close the Zenoh session: {e}"))?;
    Ok(ExitCode::SUCCESS)
}

/// Runs `mantis planner`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let config = config(&args)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the tokio runtime")?;
    runtime.block_on(serve(args, config))
}
