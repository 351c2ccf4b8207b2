//! `mantis exec TREE [--mock RULES.json] [--blackboard-out FILE.json]`: run a tree standalone;
//! a tree of skills runs against the robot and the services reached over Zenoh
//! (`--connect`, see [`super::exec_robot`]), on the robot's clock.
//!
//! Exit codes: 0 the tree ended in SUCCESS (or SKIPPED), 1 in FAILURE (or was stopped with
//! Ctrl-C), 2 the tree or the rules could not be loaded.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use executive::{NodeStatus, RunOptions, SubstitutionRules, TreeOptions};

/// Arguments of `mantis exec`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The tree file (BehaviorTree.CPP v4 XML).
    pub tree: PathBuf,
    /// Substitution rules (BehaviorTree.CPP's JSON: TestNodeConfigs, SubstitutionRules).
    #[arg(long, value_name = "RULES.json")]
    pub mock: Option<PathBuf>,
    /// Write the root blackboard at the end as a JSON object of key to value.
    #[arg(long, value_name = "FILE.json")]
    pub blackboard_out: Option<PathBuf>,
    /// Tick at a fixed period instead of when a leaf or a timer wakes the tree.
    #[arg(long, value_name = "MS")]
    pub tick_period_ms: Option<u64>,
    /// Print the per-node run summary (ticks, successes, failures, time running).
    #[arg(long)]
    pub summary: bool,
    /// How a tree of skills reaches the robot and the services, and which clock it runs on.
    #[command(flatten)]
    pub robot: super::exec_robot::RobotArgs,
}

/// Runs `mantis exec`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut options = TreeOptions::default();
    if let Some(path) = &args.mock {
        match SubstitutionRules::from_file(path) {
            Ok(rules) => options = options.with_substitutions(rules),
            Err(e) => {
                eprintln!("error: {e}");
                return Ok(ExitCode::from(2));
            }
        }
    }
    let tree = match super::registry().load_file(&args.tree, &options) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            eprintln!(
                "{}: {} problem(s); not run",
                args.tree.display(),
                e.diagnostics.len()
            );
            return Ok(ExitCode::from(2));
        }
    };
    let run_options = RunOptions {
        tick_period: args.tick_period_ms.map(Duration::from_millis),
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    let (mut tree, robot) = runtime.block_on(super::exec_robot::connect(
        &args.robot,
        tree,
        &args.tree,
        &options,
    ))?;
    let outcome = runtime.block_on(tree.run_until(run_options, async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    }));
    match &outcome.reason {
        Some(reason) => println!("{}: {reason}", outcome.status),
        None => println!("{}", outcome.status),
    }
    println!(
        "{} ticks, {:.3} s",
        outcome.ticks,
        outcome.elapsed.as_secs_f64()
    );
    if let Some(robot) = robot {
        print!("{}", robot.grasp_lines());
        runtime.block_on(robot.close());
    }
    if args.summary {
        print!("{}", tree.summary());
    }
    if let Some(path) = &args.blackboard_out {
        let json = serde_json::to_string_pretty(&tree.blackboard_json())?;
        std::fs::write(path, json + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(match outcome.status {
        NodeStatus::Failure => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    })
}
