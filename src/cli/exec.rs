//! `mantis exec TREE [--mock RULES.json] [--blackboard-in FILE.json] [--set KEY=VALUE]…
//! [--blackboard-out FILE.json] [--record FILE.mcap] [--foxglove] [--groot2 [PORT]]
//! [--remote-models FILE.json] [--remote-wait SECS] [--remote-timeout SECS]`: run a tree standalone, published for monitors over Zenoh; a tree of skills
//! runs against the robot and the services reached over Zenoh (`--connect`, see
//! [`super::exec_robot`]), on the robot's clock. `mantis exec --serve [TREE]` is the execution
//! server ([`super::exec_server`]).
//!
//! Exit codes: 0 the tree ended in SUCCESS (or SKIPPED), 1 in FAILURE (or was stopped with
//! Ctrl-C or SIGTERM), 2 the tree or the rules could not be loaded, the Zenoh session did not
//! open, or `--clock robot` found no robot answering.
//!
//! The outcome is printed and the exit code fixed as soon as the tree ends; what follows
//! (publishing the outcome for monitors, finishing the recording, writing the requested
//! files, closing the Zenoh session) can only add warnings.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use executive::{
    NodeStatus, Registry, RunOptions, SubstitutionRules, TransitionLog, Tree, TreeOptions,
};
use interfaces::Keys;
use interfaces::zenoh::Session;
use serde::Serialize;

use super::exec_robot::{ClockChoice, ExecGraspOutput, RobotConnection};
use super::initial_blackboard::InitialBlackboard;
use super::stop_signal::StopSignals;

/// Longest wait for each step of the teardown that talks to Zenoh (publishing the outcome,
/// closing the session): a frozen router never answers.
const TEARDOWN_TIMEOUT: Duration = Duration::from_secs(5);

/// Arguments of `mantis exec`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The tree file (BehaviorTree.CPP v4 XML); with --serve, a tree to load at the start.
    #[arg(required_unless_present = "serve")]
    pub tree: Option<PathBuf>,
    /// Keep running as an execution server: take load, start, halt, status and swap as
    /// Zenoh queries on `mantis/<robot>/executor/<command>` (docs/execution-server.md;
    /// `mantis executor` is a client) until Ctrl-C or SIGTERM.
    #[arg(long, conflicts_with_all = ["json", "summary", "blackboard_out", "log_transitions", "wait_for_monitor"])]
    pub serve: bool,
    /// Substitution rules (BehaviorTree.CPP's JSON: TestNodeConfigs, SubstitutionRules).
    #[arg(long, value_name = "RULES.json")]
    pub mock: Option<PathBuf>,
    /// Start with these root blackboard entries: a JSON object of key to value (`3` an
    /// integer, `0.5` a double, `"cup"` a string, …). With --serve, for the TREE loaded at
    /// the start (a load request brings its own).
    #[arg(long, value_name = "FILE.json", requires = "tree")]
    pub blackboard_in: Option<PathBuf>,
    /// Set a root blackboard entry before the first tick, after `--blackboard-in`; the value
    /// is typed as JSON (`count=3`, `speed=0.5`, `go=true`, `id="007"`), else kept as text
    /// (`object=cup`, `target=0.4;0;0.8`). Repeatable. With --serve, for the TREE loaded at
    /// the start.
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "tree")]
    pub set: Vec<String>,
    /// Write the root blackboard at the end as a JSON object of key to value.
    #[arg(long, value_name = "FILE.json")]
    pub blackboard_out: Option<PathBuf>,
    /// Tick at a fixed period instead of when a leaf or a timer wakes the tree.
    #[arg(long, value_name = "MS")]
    pub tick_period_ms: Option<u64>,
    /// Print the per-node run summary (ticks, successes, failures, time running).
    #[arg(long)]
    pub summary: bool,
    /// Print the outcome and the grasps as one JSON object on stdout instead of text
    /// (fields in docs/json-outputs.md).
    #[arg(long, conflicts_with = "summary")]
    pub json: bool,
    /// Zenoh session options; the run is published under `mantis/<robot>/executive/`.
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
    /// Record every Zenoh message of the run under `mantis/<robot>/**` to this MCAP file
    /// (it must not exist yet).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Groot2 live monitoring.
    #[command(flatten)]
    pub groot2: super::groot2::Groot2Args,
    /// Serve the recorded channels live on a Foxglove WebSocket server on 127.0.0.1.
    #[arg(long)]
    pub foxglove: bool,
    /// Port of the Foxglove WebSocket server (0: any free port).
    #[arg(long, default_value_t = 8765, value_name = "PORT")]
    pub foxglove_port: u16,
    /// Wait up to this long for a remote subscriber of executive/status (a monitor)
    /// before the first tick.
    #[arg(long, value_name = "SECONDS")]
    pub wait_for_monitor: Option<f64>,
    /// Write every node transition as one JSON object per line (the run's own record).
    #[arg(long, value_name = "FILE.jsonl")]
    pub log_transitions: Option<PathBuf>,
    /// Remote leaves: models announced over Zenoh or from a file.
    #[command(flatten)]
    pub remote: super::remote_leaves::RemoteLeafArgs,
    /// The tree's clock.
    #[arg(long, value_enum, default_value_t = ClockChoice::Auto)]
    pub clock: ClockChoice,
    /// When the session listens or connects: wait up to this long, seconds, for the robot and
    /// the services the tree's skills call (perception, the grasp planner) to announce
    /// themselves before the first tick, saying what it waits for; 0 does not wait.
    #[arg(long, value_name = "SECS", default_value = "10", value_parser = wait_for_services)]
    pub wait_for_services: Duration,
}

/// Parses `--wait-for-services`: seconds from 0 to one day.
fn wait_for_services(text: &str) -> Result<Duration, String> {
    super::seconds_up_to_a_day("--wait-for-services", text)
}

/// The tree with its initial blackboard written, its options, and that blackboard (written
/// again into the tree that [`super::exec_robot::connect`] may build anew); the message to
/// print when it cannot be loaded.
fn load(
    args: &Args,
    registry: &Registry,
) -> Result<(Tree, TreeOptions, InitialBlackboard), NotLoaded> {
    let initial = InitialBlackboard::from_args(&args.set, args.blackboard_in.as_deref())
        .map_err(|e| NotLoaded::Other(e.to_string()))?;
    let (mut tree, options) = load_tree(args, registry)?;
    initial
        .apply(&mut tree)
        .map_err(|e| NotLoaded::Other(e.to_string()))?;
    Ok((tree, options, initial))
}

fn load_tree(args: &Args, registry: &Registry) -> Result<(Tree, TreeOptions), NotLoaded> {
    let mut options = TreeOptions::default();
    if let Some(path) = &args.mock {
        let rules =
            SubstitutionRules::from_file(path).map_err(|e| NotLoaded::Other(e.to_string()))?;
        options = options.with_substitutions(rules);
    }
    registry
        .load_file(args.tree_path(), &options)
        .map(|tree| {
            super::print_load_warnings(&tree);
            (tree, options.clone())
        })
        .map_err(|error| NotLoaded::Tree {
            path: args.tree_path().to_path_buf(),
            error,
        })
}

/// Why `mantis exec` does not run its tree.
enum NotLoaded {
    /// The tree file's problems.
    Tree {
        path: PathBuf,
        error: executive::LoadError,
    },
    /// The options around it (the initial blackboard, the substitution rules).
    Other(String),
}

impl std::fmt::Display for NotLoaded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotLoaded::Tree { path, error } => write!(
                f,
                "{error}\n{}: {} problem(s); not run",
                path.display(),
                error.diagnostics.len()
            ),
            NotLoaded::Other(message) => write!(f, "error: {message}"),
        }
    }
}

impl super::remote_leaves::AwaitsNodes for NotLoaded {
    fn load_errors(&self) -> &[executive::LoadError] {
        match self {
            NotLoaded::Tree { error, .. } => std::slice::from_ref(error),
            NotLoaded::Other(_) => &[],
        }
    }
}

impl Args {
    /// The tree file (given unless `--serve`).
    fn tree_path(&self) -> &Path {
        self.tree.as_deref().unwrap_or(Path::new(""))
    }
}

/// Runs `mantis exec`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.serve {
        return super::exec_server::run(args);
    }
    let keys = args.zenoh.keys()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    let status = runtime.block_on(async {
        let loaded = super::remote_leaves::load_with_remote_leaves(
            &args.remote,
            &args.zenoh,
            &keys,
            "mantis exec",
            false,
            |registry| load(&args, registry),
        )
        .await?;
        match loaded.loaded {
            Ok(tree) => run_published(&args, &keys, loaded.registry, loaded.session, tree)
                .await
                .map(Some),
            Err(message) => {
                eprintln!("{message}");
                Ok(None)
            }
        }
    });
    // Tasks a frozen peer keeps waiting do not hold the exit up.
    runtime.shutdown_timeout(TEARDOWN_TIMEOUT);
    Ok(match status? {
        None => ExitCode::from(2),
        Some(NodeStatus::Failure) => ExitCode::from(1),
        Some(_) => ExitCode::SUCCESS,
    })
}

/// `mantis exec TREE --json`: the run (fields in docs/json-outputs.md).
#[derive(Debug, Serialize)]
struct ExecOutput<'a> {
    tree: String,
    status: &'static str,
    reason: Option<&'a str>,
    ticks: u64,
    elapsed_s: f64,
    grasps: Vec<ExecGraspOutput>,
}

/// A line of `--log-transitions`: one node transition.
#[derive(Debug, Serialize)]
struct TransitionLine<'a> {
    sequence: usize,
    stamp_s: f64,
    uid: u32,
    path: &'a str,
    previous: NodeStatus,
    status: NodeStatus,
    reason: Option<&'a str>,
}

/// Prints the outcome, the grasps and the summary on stdout (or the JSON object), and writes `--blackboard-out`
/// (a failure to write it is a warning: the outcome stands).
fn report(
    args: &Args,
    outcome: &executive::RunOutcome,
    tree: &Tree,
    robot: Option<&RobotConnection>,
) {
    if args.json {
        let output = ExecOutput {
            tree: args.tree_path().display().to_string(),
            status: outcome.status.as_str(),
            reason: outcome.reason.as_deref(),
            ticks: outcome.ticks,
            elapsed_s: outcome.elapsed.as_secs_f64(),
            grasps: robot.map_or_else(Vec::new, RobotConnection::grasps_output),
        };
        match serde_json::to_string(&output) {
            Ok(json) => println!("{json}"),
            Err(e) => eprintln!("mantis exec: cannot write the JSON output: {e}"),
        }
    } else {
        report_text(args, outcome, tree, robot);
    }
    let _ = std::io::stdout().flush();
    if let Some(path) = &args.blackboard_out {
        let written = serde_json::to_string_pretty(&tree.blackboard_json())
            .map_err(std::io::Error::other)
            .and_then(|json| std::fs::write(path, json + "\n"));
        if let Err(e) = written {
            eprintln!("warning: cannot write {}: {e}", path.display());
        }
    }
}

/// The outcome, the grasps and the summary as text.
fn report_text(
    args: &Args,
    outcome: &executive::RunOutcome,
    tree: &Tree,
    robot: Option<&RobotConnection>,
) {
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
    }
    if args.summary {
        print!("{}", tree.summary());
    }
}

/// Opens the session (unless loading the remote leaves opened it), connects a tree of skills to the robot, publishes (and records) the
/// run, runs it, reports the outcome, and stops everything; the tree's final status.
async fn run_published(
    args: &Args,
    keys: &Keys,
    registry: Registry,
    session: Option<Session>,
    (tree, options, initial): (Tree, TreeOptions, InitialBlackboard),
) -> anyhow::Result<NodeStatus> {
    let mut signals = StopSignals::install()?;
    let session = match session {
        Some(session) => session,
        None => args.zenoh.options().open().await?,
    };
    // A session that neither listens nor connects (the embedded default) can reach only
    // what runs in this process: nothing to wait for.
    let discovery = if args.zenoh.reaches_other_processes() {
        args.wait_for_services
    } else {
        std::time::Duration::ZERO
    };
    let (mut tree, robot) = super::exec_robot::connect(
        args.clock,
        &session,
        keys,
        tree,
        super::exec_robot::TreeSource {
            registry: &registry,
            path: args.tree_path(),
        },
        &options,
        discovery,
    )
    .await?;
    // The same keys were accepted by the tree as first loaded.
    initial.apply(&mut tree).map_err(anyhow::Error::msg)?;
    let telemetry = super::telemetry::attach(
        "mantis exec",
        &session,
        keys,
        &registry,
        &mut tree,
        args.record.as_deref(),
        args.foxglove.then_some(args.foxglove_port),
        &args.groot2,
    )
    .await?;
    let log = args.log_transitions.as_ref().map(|_| TransitionLog::new());
    if let Some(log) = &log {
        tree.attach_observer(Box::new(log.clone()));
    }
    if let Some(seconds) = args.wait_for_monitor {
        let limit = interfaces::seconds::duration_from_secs("--wait-for-monitor", seconds)?;
        wait_for_monitor(&session, keys, limit).await?;
    }
    let run_options = RunOptions {
        tick_period: args.tick_period_ms.map(Duration::from_millis),
    };
    let outcome = tree
        .run_until(run_options, async {
            let signal = signals.next().await;
            eprintln!("mantis exec: {signal}: halting the tree");
        })
        .await;
    report(args, &outcome, &tree, robot.as_ref());
    // The tree's outcome stands whatever happens to its monitoring and recording.
    super::telemetry::finish("mantis exec", telemetry, &outcome, tree.clock().now()).await;
    if let (Some(path), Some(log)) = (&args.log_transitions, &log)
        && let Err(e) = write_transitions(path, log)
    {
        eprintln!("warning: {e:#}");
    }
    match tokio::time::timeout(TEARDOWN_TIMEOUT, session.close()).await {
        Ok(Ok(())) => {}
        Ok(Err(e)) => eprintln!("warning: cannot close the Zenoh session: {e}"),
        Err(_) => eprintln!(
            "warning: the Zenoh session did not close within {TEARDOWN_TIMEOUT:?}; leaving it"
        ),
    }
    Ok(outcome.status)
}

/// Waits until a subscriber outside this process matches `executive/status`, at most `limit`.
async fn wait_for_monitor(session: &Session, keys: &Keys, limit: Duration) -> anyhow::Result<()> {
    let key = keys.executive_status();
    let probe = session
        .declare_publisher(key.clone())
        .allowed_destination(interfaces::zenoh::sample::Locality::Remote)
        .await
        .map_err(|e| anyhow::anyhow!("cannot declare a publisher on `{key}`: {e}"))?;
    let deadline = Instant::now() + limit;
    loop {
        let matching = probe
            .matching_status()
            .await
            .map_err(|e| anyhow::anyhow!("cannot ask who subscribes to `{key}`: {e}"))?
            .matching();
        if matching {
            return Ok(());
        }
        if Instant::now() >= deadline {
            eprintln!("mantis exec: no monitor subscribed within {limit:?}; running anyway");
            return Ok(());
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Writes the transitions as JSON lines: sequence, stamp_s, uid, path, previous, status, reason.
fn write_transitions(path: &Path, log: &TransitionLog) -> anyhow::Result<()> {
    let mut out = std::io::BufWriter::new(
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?,
    );
    for (sequence, t) in log.transitions().iter().enumerate() {
        let line = TransitionLine {
            sequence,
            stamp_s: t.stamp.as_secs_f64(),
            uid: t.uid,
            path: &t.path,
            previous: t.previous,
            status: t.status,
            reason: t.reason.as_deref(),
        };
        serde_json::to_writer(&mut out, &line)
            .map_err(std::io::Error::from)
            .and_then(|()| writeln!(out))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    out.flush()
        .with_context(|| format!("cannot write {}", path.display()))
}
