//! `mantis`: the command-line front end. One subcommand per part (DESIGN.md, "The command line").
//!
//! Exit codes: 0 success, 1 the task or check failed, 2 bad input or usage.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// mantis: a behavior-tree task executive for mobile manipulation robots.
#[derive(Debug, Parser)]
#[command(name = "mantis", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario: world, robot, perception, planner and executive in one process.
    Run(cli::run::Args),
    /// Validate behavior-tree files against the registered node models.
    Check(cli::check::Args),
    /// Serve grasp planning over Zenoh until Ctrl-C.
    Planner(cli::planner::Args),
    /// Serve the simulated robot of a scenario over Zenoh, or write a camera snapshot.
    Sim(cli::sim::Args),
    /// Run a behavior tree standalone (exit 0 SUCCESS, 1 FAILURE, 2 load error).
    Exec(cli::exec::Args),
    /// One-shot table-top perception of a PCD file or a 16-bit PNG depth image.
    Perceive(cli::perceive::Args),
    /// Score perception's segmentation on labelled PCD files (per scene and in total).
    EvalSeg(cli::eval_seg::Args),
    /// The perception service: depth frames in, tracked objects out, queries answered.
    Perception(cli::perception::Args),
    /// Watch a running executive over Zenoh (terminal UI, or one line per event with --plain).
    Monitor(cli::monitor::Args),
    /// Print the timeline of a recorded run (MCAP), optionally re-running perception.
    Replay(cli::replay::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    cli::init_tracing();
    let outcome = match cli.command {
        Command::Run(args) => cli::run::run(args),
        Command::Check(args) => cli::check::run(args),
        Command::Planner(args) => cli::planner::run(args),
        Command::Sim(args) => cli::sim::run(args),
        Command::Exec(args) => cli::exec::run(args),
        Command::Perceive(args) => cli::perceive::run(args),
        Command::Perception(args) => cli::perception::run(args),
        Command::EvalSeg(args) => cli::eval_seg::run(args),
        Command::Monitor(args) => cli::monitor::run(args),
        Command::Replay(args) => cli::replay::run(args),
    };
    match outcome {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
