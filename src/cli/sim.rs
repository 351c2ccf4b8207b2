//! `mantis sim SCENARIO`: serve the simulated robot of a scenario over Zenoh until Ctrl-C or
//! SIGTERM, then print the score sheet; or write one snapshot of its depth camera with
//! `--snapshot DIR`. While it serves, `mantis/<robot>/sim/score` answers with the score sheet
//! as it stands.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;

use super::ZenohArgs;

/// Arguments of `mantis sim`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Seed for random placements, localisation error and depth noise (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write the current depth frame, intrinsics, camera pose and ground truth into DIR, then exit.
    #[arg(long, value_name = "DIR")]
    pub snapshot: Option<PathBuf>,
    /// The world of trial N of a `[trials]` scenario (from 1, in the order `mantis run` prints
    /// its table; required with one), seeded as that trial.
    #[arg(long, value_name = "N")]
    pub trial: Option<usize>,
    /// Snapshot resolution, WIDTHxHEIGHT (default: the scenario's camera).
    #[arg(long, value_name = "WxH", value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// Simulated seconds per wall second between commands (default: the scenario's
    /// `sim.speed`); with `--realtime` the real-time factor of every motion too.
    #[arg(long)]
    pub speed: Option<f64>,
    /// Execute each command over its duration ÷ the speed in wall time, publishing the state at
    /// 100 Hz while it moves; `cmd/stop` and a newer command stop it part-way (reply `stopped`
    /// with the pose reached), and the watchdog stops it when the commanding executive is gone
    /// (docs/robot-motion.md). Without it every command ends at once.
    #[arg(long)]
    pub realtime: bool,
    /// Watchdog timeout with `--realtime`, milliseconds (30 to 10000): this long without the
    /// executive's heartbeat, or its liveliness token gone, and every motion stops.
    #[arg(long, value_name = "MS", default_value_t = 100, value_parser = parse_watchdog_ms)]
    pub watchdog_ms: u64,
    /// Zenoh options.
    #[command(flatten)]
    pub zenoh: ZenohArgs,
}

fn parse_watchdog_ms(s: &str) -> Result<u64, String> {
    let (min, max) = sim::WATCHDOG_RANGE_MS;
    match s.parse::<u64>() {
        Ok(ms) if (min..=max).contains(&ms) => Ok(ms),
        _ => Err(format!(
            "`{s}` is not a watchdog timeout; expected whole milliseconds from {min} to {max}"
        )),
    }
}

fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}` is not a resolution; expected WIDTHxHEIGHT, e.g. 640x480");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h) = (
        w.parse::<u32>().map_err(|_| bad())?,
        h.parse::<u32>().map_err(|_| bad())?,
    );
    match sim::resolution_error(w, h) {
        None => Ok((w, h)),
        Some(e) => Err(e),
    }
}

/// Runs `mantis sim`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenario = match super::load_scenario(&args.scenario) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    let seed = args.seed.unwrap_or(scenario.file.scenario.seed);
    let (scenario, seed) =
        match super::chosen_trial(&args.scenario, &scenario, args.trial, seed, true) {
            Ok(Some(trial)) => trial,
            Ok(None) => (scenario, seed),
            Err(code) => return Ok(code),
        };
    let mut simulation = match sim::Simulation::new(&scenario, seed) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {}: {e}", args.scenario.display());
            return Ok(ExitCode::from(2));
        }
    };
    if let Some(speed) = args.speed {
        anyhow::ensure!(
            speed.is_finite() && speed >= 0.0,
            "--speed {speed} must be a finite number >= 0"
        );
        simulation = simulation.with_speed(speed);
    }
    if args.realtime {
        let speed = simulation.clock().speed();
        anyhow::ensure!(
            speed >= sim::MIN_REALTIME_SPEED,
            "--realtime runs at the speed {speed} (--speed or the scenario's sim.speed); valid: {} to {}",
            sim::MIN_REALTIME_SPEED,
            sim::MAX_SPEED
        );
        simulation = simulation.with_realtime(true);
    }
    if let Some(dir) = &args.snapshot {
        let [w, h] = simulation.settings().camera;
        let (w, h) = args.resolution.unwrap_or((w, h));
        let written = sim::snapshot::write(&mut simulation, dir, w, h)?;
        for p in written {
            println!("{}", p.display());
        }
        return Ok(ExitCode::SUCCESS);
    }
    let keys = args.zenoh.keys_or(&scenario.file.scenario.robot)?;
    if keys.robot() != scenario.file.scenario.robot {
        tracing::warn!(scenario = %scenario.file.scenario.robot, serving = %keys.robot(), "serving under --robot, not the scenario's robot name");
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(async move {
        let session = args.zenoh.options().open().await?;
        let options = sim::ServeOptions {
            watchdog_timeout: std::time::Duration::from_millis(args.watchdog_ms),
        };
        let mode = if args.realtime {
            format!("real time, watchdog {} ms", args.watchdog_ms)
        } else {
            "instant commands".to_owned()
        };
        let service = sim::serve_with(&session, &keys, simulation, options).await?;
        eprintln!(
            "mantis sim: serving `{}` (seed {seed}, {mode}) on mantis/{}/robot/…; Ctrl-C to stop",
            scenario.file.scenario.name,
            keys.robot()
        );
        stop_signal().await?;
        let (report, time_s) = service.with_simulation(|s| (s.score(), s.clock().now_s()));
        print_score(&report, time_s);
        drop(service);
        session.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(ExitCode::SUCCESS)
    })
}

/// Waits for Ctrl-C (SIGINT) or, on Unix, SIGTERM: either ends the serving with the score.
async fn stop_signal() -> anyhow::Result<()> {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        let mut term = signal(SignalKind::terminate()).context("cannot wait for SIGTERM")?;
        tokio::select! {
            interrupted = tokio::signal::ctrl_c() => interrupted.context("cannot wait for Ctrl-C"),
            _ = term.recv() => Ok(()),
        }
    }
    #[cfg(not(unix))]
    {
        tokio::signal::ctrl_c()
            .await
            .context("cannot wait for Ctrl-C")
    }
}

/// The score sheet as the run ended.
fn print_score(report: &sim::ScoreReport, time_s: f64) {
    println!(
        "simulated time {time_s:.1} s; score {} of {}",
        report.points, report.max
    );
    for item in &report.items {
        println!("  {:>4} / {:<4} {}", item.points, item.max, item.task);
    }
    for p in report.penalties.iter().filter(|p| p.count > 0) {
        println!("  -{:>3}        {} × {}", p.points, p.count, p.kind);
    }
}
