//! `mantis`: the command-line front end. One subcommand per part (src/cli/).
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
    /// Run a scenario once per seed, in parallel: success rate with its Wilson 95 % interval,
    /// grasp success at the first attempt and after retries, failures by root cause, times.
    Trials(cli::trials::Args),
    /// Validate behavior-tree files against the registered node models.
    Check(cli::check::Args),
    /// Write behavior-tree files back as canonical XML, comments kept.
    Fmt(cli::fmt::Args),
    /// Serve grasp planning over Zenoh until Ctrl-C.
    Planner(cli::planner::Args),
    /// Serve the simulated robot of a scenario over Zenoh, or write a camera snapshot.
    Sim(cli::sim::Args),
    /// Run a behavior tree standalone (exit 0 SUCCESS, 1 FAILURE, 2 load error).
    Exec(cli::exec::Args),
    /// Send a command to an execution server (`mantis exec --serve`) and print its reply.
    Executor(cli::executor::Args),
    /// One-shot table-top perception of a PCD file, a 16-bit PNG depth image, a sim snapshot or
    /// a ROS 2 bag (.mcap, with --topic).
    Perceive(cli::perceive::Args),
    /// Score perception's segmentation on labelled PCD files (per scene and in total).
    ///
    /// What is scored, the `--json` format (every field and unit) and how to label your own
    /// scenes: docs/eval-seg.md in the repository.
    EvalSeg(cli::eval_seg::Args),
    /// The perception service: depth frames in, tracked objects out, queries answered.
    Perception(cli::perception::Args),
    /// Watch a running executive over Zenoh (terminal UI, or one line per event with --plain).
    Monitor(cli::monitor::Args),
    /// Print the timeline of a recorded run (MCAP), optionally re-running perception; a ROS 2
    /// bag's topics, or the objects of each frame of its depth topic.
    Replay(cli::replay::Args),
    /// Check a robot driver against docs/robot-interface.md, one line per clause (exit 1 on a failure).
    DriverCheck(cli::driver_check::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            if e.kind() == clap::error::ErrorKind::MissingRequiredArgument
                && std::env::args().nth(1).as_deref() == Some("run")
            {
                eprintln!("{}", cli::scenario_list::missing_scenario_message());
                return ExitCode::from(2);
            }
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    cli::init_tracing();
    let outcome = match cli.command {
        Command::Run(args) => cli::run::run(args),
        Command::Trials(args) => cli::trials::run(args),
        Command::Check(args) => cli::check::run(args),
        Command::Fmt(args) => cli::fmt::run(args),
        Command::Planner(args) => cli::planner::run(args),
        Command::Sim(args) => cli::sim::run(args),
        Command::Exec(args) => cli::exec::run(args),
        Command::Executor(args) => cli::executor::run(args),
        Command::Perceive(args) => cli::perceive::run(args),
        Command::Perception(args) => cli::perception::run(args),
        Command::EvalSeg(args) => cli::eval_seg::run(args),
        Command::Monitor(args) => cli::monitor::run(args),
        Command::Replay(args) => cli::replay::run(args),
        Command::DriverCheck(args) => cli::driver_check::run(args),
    };
    match outcome {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes joined by `: `, each said once: a cause whose text its
/// predecessor already contains (a typed error that prints its source, as `{path}: {source}`
/// does) is left out.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    let mut previous = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if !previous.is_empty() && previous.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
        previous = part;
    }
    text
}

#[cfg(test)]
mod tests {
    use super::error_text;

    /// An error shaped like the readers' `{path}: {source}` variants.
    #[derive(Debug)]
    struct Read {
        path: String,
        source: std::io::Error,
    }

    impl std::fmt::Display for Read {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "{}: {}", self.path, self.source)
        }
    }

    impl std::error::Error for Read {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.source)
        }
    }

    /// `mantis perceive missing.pcd` printed the operating system's message twice: once in
    /// the reader's own text, once as its source.
    #[test]
    fn a_cause_already_in_the_message_is_said_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file");
        let e = anyhow::Error::new(Read {
            path: "missing.pcd".to_owned(),
            source: io,
        });
        assert_eq!(error_text(&e), "missing.pcd: No such file");
        let e = e.context("--render");
        assert_eq!(error_text(&e), "--render: missing.pcd: No such file");
    }

    #[test]
    fn distinct_causes_are_all_said() {
        let e = anyhow::anyhow!("inner").context("middle").context("outer");
        assert_eq!(error_text(&e), "outer: middle: inner");
    }
}
