//! One module per subcommand; shared command-line pieces live here.

pub mod check;
pub mod driver_check;
pub mod eval_seg;
pub mod exec;
pub mod exec_robot;
pub mod exec_server;
pub mod executor;
pub mod fmt;
mod groot2;
mod initial_blackboard;
pub mod monitor;
pub mod perceive;
pub mod perception;
pub mod perception_ros2;
pub mod planner;
mod progress;
mod remote_leaves;
pub mod replay;
mod root_cause;
pub mod ros2_bag;
mod rounding;
pub mod run;
mod run_report;
pub mod scenario_list;
pub mod sim;
mod sim_time;
mod stop_signal;
mod table_two;
mod telemetry;
mod trial_stats;
pub mod trials;

use std::path::PathBuf;

use interfaces::ZenohOptions;

/// Zenoh options every networked subcommand takes.
#[derive(Debug, Clone, clap::Args)]
pub struct ZenohArgs {
    /// Listen on this Zenoh endpoint (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Connect to this Zenoh endpoint (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A full Zenoh json5 configuration file (TLS, user/password, access control).
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// The robot's name: every key expression starts with `mantis/<robot>/` (default: the
    /// scenario's robot for `run` and `sim`, `cosero` otherwise).
    #[arg(long)]
    pub robot: Option<String>,
    /// Keep trying for this long, seconds, when the endpoints to connect to do not answer yet
    /// (the parts of a distributed run may start in any order); 0 tries once.
    #[arg(long, value_name = "SECS", default_value = "30", value_parser = connect_timeout)]
    pub connect_timeout: std::time::Duration,
}

/// The robot name when `--robot` is not given.
pub const DEFAULT_ROBOT: &str = "cosero";

/// Parses `--connect-timeout`: seconds from 0 to one day.
fn connect_timeout(text: &str) -> Result<std::time::Duration, String> {
    seconds_up_to_a_day("--connect-timeout", text)
}

/// Parses the seconds given to `flag`, from 0 to one day.
pub(crate) fn seconds_up_to_a_day(flag: &str, text: &str) -> Result<std::time::Duration, String> {
    let secs: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    interfaces::seconds::duration_from_secs_at_most(flag, secs, 86_400.0).map_err(|e| e.to_string())
}

impl ZenohArgs {
    /// The Zenoh options these arguments describe.
    pub fn options(&self) -> ZenohOptions {
        ZenohOptions {
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            config_file: self.zenoh_config.clone(),
            no_shared_memory: false,
            connect_retry: self.connect_timeout,
        }
    }

    /// Whether the session can reach other processes: it listens, connects or has a full
    /// configuration file.
    pub fn reaches_other_processes(&self) -> bool {
        !(self.listen.is_empty() && self.connect.is_empty() && self.zenoh_config.is_none())
    }

    /// The key expressions of the robot named by `--robot`, else [`DEFAULT_ROBOT`].
    pub fn keys(&self) -> anyhow::Result<interfaces::Keys> {
        self.keys_or(DEFAULT_ROBOT)
    }

    /// The key expressions of the robot named by `--robot`, else of `robot` (a scenario's).
    pub fn keys_or(&self, robot: &str) -> anyhow::Result<interfaces::Keys> {
        Ok(interfaces::Keys::new(
            self.robot.as_deref().unwrap_or(robot),
        )?)
    }
}

/// Every node `check`, `exec` and `run` know: the built-ins of BehaviorTree.CPP and the skills.
pub fn registry() -> executive::Registry {
    let mut registry = executive::Registry::with_builtins();
    if let Err(e) = skills::register(&mut registry) {
        // Skill IDs are fixed in the code: a clash is a programming error caught by the tests.
        tracing::error!(error = %e, "cannot register the skills");
    }
    registry
}

/// Loads a scenario file; a file that cannot be read or is invalid is reported on stderr
/// (file, line and field) and becomes exit code 2.
pub(crate) fn load_scenario(
    path: &std::path::Path,
) -> Result<::sim::Scenario, std::process::ExitCode> {
    ::sim::Scenario::load(path).map_err(|e| {
        eprintln!("error: {e}");
        std::process::ExitCode::from(2)
    })
}

/// The world of `--trial N` (from 1, in the order `mantis run` prints a `[trials]` table) and
/// the seed that trial runs with from `seed`; `None` without `--trial` on a scenario without
/// `[trials]`. A `--trial` the scenario does not have is reported on stderr and becomes exit
/// code 2, and so is a `[trials]` scenario without `--trial` when `required` (one world).
pub(crate) fn chosen_trial(
    path: &std::path::Path,
    scenario: &::sim::Scenario,
    trial: Option<usize>,
    seed: u64,
    required: bool,
) -> Result<Option<(::sim::Scenario, u64)>, std::process::ExitCode> {
    let bad = |message: String| {
        eprintln!("error: {}: {message}", path.display());
        std::process::ExitCode::from(2)
    };
    if trial.is_none() && !required {
        return Ok(None);
    }
    let trials = scenario.trials();
    let count = trials.len();
    match trial {
        None if count > 0 => Err(bad(format!(
            "the scenario has [trials], {count} worlds of one object each; give --trial N (1 to {count}) to pick one (`mantis run` numbers them)"
        ))),
        None => Ok(None),
        Some(_) if count == 0 => Err(bad(
            "--trial picks a trial of a [trials] scenario; this one has no [trials] table".into(),
        )),
        Some(n) => match n.checked_sub(1).and_then(|i| trials.into_iter().nth(i)) {
            Some(t) => {
                let trial_seed = seed.wrapping_add(t.seed_offset);
                eprintln!(
                    "trial {n}: {} at {:.1}°, seed {trial_seed} = {seed} (--seed) + {} (the trial's)",
                    t.object, t.yaw_deg, t.seed_offset
                );
                Ok(Some((t.scenario, trial_seed)))
            }
            None => Err(bad(format!(
                "--trial {n}: the scenario has trials 1 to {count}"
            ))),
        },
    }
}

/// A multi-threaded async runtime with `workers` threads, and the stop signals (SIGINT,
/// SIGTERM) installed inside it.
pub(crate) fn runtime_with_stop_signals(
    workers: usize,
) -> anyhow::Result<(tokio::runtime::Runtime, stop_signal::StopSignals)> {
    use anyhow::Context as _;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(workers)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    let signals = {
        let _inside = runtime.enter();
        stop_signal::StopSignals::install()?
    };
    Ok((runtime, signals))
}

/// Logs to stderr, filtered by `RUST_LOG` (warnings by default; Zenoh's own only from errors,
/// since it warns about settings mantis makes on purpose, such as gossip scouting off).
/// Prints what loaded but is probably a mistake, one `file:line:column: warning: …` a line.
pub(crate) fn print_load_warnings(tree: &executive::Tree) {
    for w in tree.load_warnings() {
        eprintln!("{}:{}:{}: warning: {}", w.file, w.line, w.column, w.message);
    }
}

pub fn init_tracing() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn,zenoh=error"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}
