//! `mantis run SCENARIO`: the main job. The simulated world and robot, perception, the grasp
//! planner and the executive in one process on one in-process Zenoh session; the scenario's
//! tree runs against them until it ends or the scenario's time limit passes on the simulated
//! clock; then the score sheet, the simulated and the wall time.
//!
//! SIGINT (Ctrl-C) or SIGTERM halts the tree (stopping the robot), finishes the recording and
//! prints the score sheet as it stands (a `[trials]` scenario: the trials done so far).
//!
//! Exit codes: 0 the task succeeded, 1 it failed (with the reason) or was interrupted, 2 bad
//! input.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use executive::{NodeStatus, Resources, RunOptions, TreeOptions};
use interfaces::Keys;
use interfaces::zenoh::Session;
use skills::{GraspLog, Heartbeats, RobotLink, Timeouts};

use super::ZenohArgs;
use super::progress::Progress;
use super::root_cause::LeafFailures;
use super::run_report::{GraspReport, RunReport, StartPositions};
use super::sim_time::SimTime;
use super::stop_signal::StopSignals;
use super::table_two;

/// Arguments of `mantis run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Seed for placements, localisation error and sensor noise (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated seconds per wall second while the robot waits (default: the scenario's); with
    /// `--realtime` the real-time factor of every motion too.
    #[arg(long)]
    pub speed: Option<f64>,
    /// Execute each robot command over its duration ÷ the speed in wall time, publishing the
    /// robot's state at 100 Hz while it moves, instead of at once (the clock then never jumps;
    /// a halt stops the robot part-way; heartbeats feed the simulator's watchdog).
    #[arg(long)]
    pub realtime: bool,
    /// Print the score sheet as JSON on stdout: scenario, seed, success, reason, score (items,
    /// penalties), sim_time_s, wall_time_s, grasps and events.
    #[arg(long)]
    pub json: bool,
    /// Record every Zenoh message of the run under `mantis/<robot>/**`, plus Foxglove
    /// channels, to this MCAP file (it must not exist yet; not with a `[trials]` scenario).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Groot2 live monitoring (not with a `[trials]` scenario).
    #[command(flatten)]
    pub groot2: super::groot2::Groot2Args,
    /// Perception's segmentation: `organized` (default: cuts at depth jumps and concave
    /// creases) or `euclidean` (the seed paper's clustering).
    #[arg(long, value_name = "organized|euclidean", value_parser = super::perceive::parse_segmentation)]
    pub segmentation: Option<perception::SegmentationMethod>,
    /// Run only trial N of a `[trials]` scenario (from 1, in the order of its table), as a
    /// run of its own: the score sheet, grasps and events of that one world, with the seed the
    /// full table gives it.
    #[arg(long, value_name = "N")]
    pub trial: Option<usize>,
    /// Zenoh options (`--robot` overrides the scenario's robot name).
    #[command(flatten)]
    pub zenoh: ZenohArgs,
    /// Remote leaves: models announced over Zenoh (`--connect` to their processes) or from a
    /// file, as for `mantis exec`.
    #[command(flatten)]
    pub remote: super::remote_leaves::RemoteLeafArgs,
}

/// Longest wait for a run's Zenoh session to close.
const CLOSE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

/// One run of a scenario's tree: the report, and the stop signal that cut it short if one did.
pub(super) struct Finished {
    pub(super) report: RunReport,
    pub(super) interrupted: Option<&'static str>,
}

/// The services of one run, kept alive while the tree runs.
struct Services {
    sim: sim::SimService,
    _perception: perception::service::PerceptionService,
    _planner: interfaces::Service,
}

async fn start_services(
    session: &Session,
    keys: &Keys,
    simulation: sim::Simulation,
    segmentation: Option<perception::SegmentationMethod>,
) -> anyhow::Result<Services> {
    let sim = sim::serve(session, keys, simulation)
        .await
        .context("cannot start the simulated robot")?;
    // Perception works on the frames the skills ask for; it does not subscribe to the camera
    // stream, so the simulator renders nothing nobody reads and the run depends on its seed.
    let mut config = perception::service::ServiceConfig::new(keys.clone());
    config.subscribe = false;
    if let Some(method) = segmentation {
        config.params.segmentation = method;
    }
    let perception = perception::service::start(session, config)
        .await
        .context("cannot start perception")?;
    let planner =
        planner::service::serve_planner(session, keys, planner::service::PlannerConfig::default())
            .await
            .context("cannot start the grasp planner")?;
    Ok(Services {
        sim,
        _perception: perception,
        _planner: planner,
    })
}

/// Builds the world of `scenario` with `seed` at the speed `--speed` asks for; a world that
/// cannot be built is reported and becomes exit code 2.
fn build_world(
    args: &Args,
    scenario: &sim::Scenario,
    seed: u64,
    what: &str,
) -> Result<sim::Simulation, ExitCode> {
    let simulation = sim::Simulation::new(scenario, seed).map_err(|e| {
        eprintln!("error: {}{what}: {e}", args.scenario.display());
        ExitCode::from(2)
    })?;
    Ok(configure(args, simulation))
}

/// `--speed` and `--realtime` applied to a simulation.
fn configure(args: &Args, simulation: sim::Simulation) -> sim::Simulation {
    let simulation = match args.speed {
        Some(speed) => simulation.with_speed(speed),
        None => simulation,
    };
    simulation.with_realtime(args.realtime)
}

/// Runs `mantis run`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenario = match super::load_scenario(&args.scenario) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    let seed = args.seed.unwrap_or(scenario.file.scenario.seed);
    let (scenario, seed) =
        match super::chosen_trial(&args.scenario, &scenario, args.trial, seed, false) {
            Ok(Some(trial)) => trial,
            Ok(None) => (scenario, seed),
            Err(code) => return Ok(code),
        };
    if let Some(speed) = args.speed
        && !(speed.is_finite() && (0.0..=sim::MAX_SPEED).contains(&speed))
    {
        eprintln!(
            "error: --speed {speed}: valid: a number from 0 to {} (simulated seconds per wall second)",
            sim::MAX_SPEED
        );
        return Ok(ExitCode::from(2));
    }
    if args.realtime
        && let Some(speed) = args.speed
        && speed < sim::MIN_REALTIME_SPEED
    {
        eprintln!(
            "error: --speed {speed} with --realtime: valid: a number from {} to {} (the real-time factor)",
            sim::MIN_REALTIME_SPEED,
            sim::MAX_SPEED
        );
        return Ok(ExitCode::from(2));
    }
    if let Some(robot) = &args.zenoh.robot
        && let Err(e) = Keys::new(robot)
    {
        eprintln!("error: --robot {robot}: {e}");
        return Ok(ExitCode::from(2));
    }
    if let Some(path) = &args.record {
        if scenario.file.trials.is_some() {
            eprintln!(
                "error: --record records one run; {} has [trials] (one run per trial): pick one with --trial N",
                args.scenario.display()
            );
            return Ok(ExitCode::from(2));
        }
        if path.exists() {
            eprintln!(
                "error: --record {}: the file exists; give a new file name",
                path.display()
            );
            return Ok(ExitCode::from(2));
        }
    }
    if args.groot2.groot2.is_some() && scenario.file.trials.is_some() {
        eprintln!(
            "error: --groot2 serves one run; {} has [trials] (one run per trial): pick one with --trial N",
            args.scenario.display()
        );
        return Ok(ExitCode::from(2));
    }
    let (runtime, mut signals) = super::runtime_with_stop_signals(2)?;
    if let Some(spec) = scenario.file.trials.clone() {
        return run_trials(&args, &scenario, &spec, seed, &runtime, &mut signals);
    }
    let simulation = match build_world(&args, &scenario, seed, "") {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    let finished = runtime.block_on(run_scenario(
        &args,
        &scenario,
        simulation,
        seed,
        true,
        &mut signals,
    ))?;
    let Some(Finished {
        report,
        interrupted,
    }) = finished
    else {
        return Ok(ExitCode::from(2));
    };
    if let Some(signal) = interrupted {
        eprintln!("mantis run: {signal}: the tree was halted; the score sheet as it stands:");
    }
    if args.json {
        println!("{}", serde_json::to_string(&report.output())?);
    } else {
        print!("{}", report.to_text());
    }
    Ok(if report.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The trials of a `[trials]` scenario, one run of the tree each; prints the paper's table.
fn run_trials(
    args: &Args,
    scenario: &sim::Scenario,
    spec: &sim::TrialsSpec,
    seed: u64,
    runtime: &tokio::runtime::Runtime,
    signals: &mut StopSignals,
) -> anyhow::Result<ExitCode> {
    let mut done = Vec::new();
    let mut interrupted = None;
    for sim::Trial {
        object,
        index: k,
        yaw_deg,
        seed_offset,
        scenario: trial,
    } in scenario.trials()
    {
        let trial_seed = seed.wrapping_add(seed_offset);
        let simulation = match sim::Simulation::new(&trial, trial_seed) {
            Ok(s) => s,
            Err(e) => {
                eprintln!(
                    "error: {}: trial {object} #{k}: {e}",
                    args.scenario.display()
                );
                return Ok(ExitCode::from(2));
            }
        };
        let simulation = configure(args, simulation);
        let Some(finished) = runtime.block_on(run_scenario(
            args, &trial, simulation, trial_seed, false, signals,
        ))?
        else {
            return Ok(ExitCode::from(2));
        };
        let report = finished.report;
        let result = table_two::TrialResult {
            object: object.clone(),
            yaw_deg,
            kind: report.grasps.last().map(|g| g.kind),
            first_attempt: report
                .grasps
                .iter()
                .find(|g| !g.halted)
                .map(|g| (g.kind, g.success, g.reason.clone())),
            success: report.score.items.iter().all(|i| i.points == i.max),
            reason: report.reason.clone(),
        };
        let verdict = if result.success { "held" } else { "FAILED" };
        eprintln!(
            "#{:<3} {object:<14} {:>5.1}°  {:<5} {verdict}  ({:.1} s simulated, {:.2} s wall)",
            done.len() + 1,
            result.yaw_deg,
            result.kind.map_or("-", |k| k.as_str()),
            report.sim_time_s,
            report.wall_time_s
        );
        done.push(result);
        if let Some(signal) = finished.interrupted {
            interrupted = Some(signal);
            eprintln!(
                "mantis run: {signal}: stopped after {} of {} trials; the table so far:",
                done.len(),
                spec.objects.len() * spec.per_object as usize
            );
            break;
        }
    }
    let name = &scenario.file.scenario.name;
    if args.json {
        let output = table_two::output(name, seed, &done, spec.min_successes);
        println!("{}", serde_json::to_string(&output)?);
    } else {
        print!("{}", table_two::to_text(&done, &spec.objects));
    }
    let ok = done.iter().filter(|t| t.success).count();
    Ok(
        if interrupted.is_none() && ok >= spec.min_successes as usize {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        },
    )
}

/// One run of the scenario's tree; `None` when the tree does not load (reported already).
/// `progress` prints the finished sub-tasks as they happen; a stop signal halts the tree.
pub(super) async fn run_scenario(
    args: &Args,
    scenario: &sim::Scenario,
    simulation: sim::Simulation,
    seed: u64,
    progress: bool,
    signals: &mut StopSignals,
) -> anyhow::Result<Option<Finished>> {
    let wall = Instant::now();
    let keys = args.zenoh.keys_or(&scenario.file.scenario.robot)?;
    let mut options = args.zenoh.options();
    // Shared memory serves other processes only; a run without peers leaves it off, so runs
    // back to back in one process do not pile up its segments (tests/soak_two_hundred_runs.rs
    // counted them among the open files).
    options.no_shared_memory |= args.zenoh.listen.is_empty()
        && args.zenoh.connect.is_empty()
        && args.zenoh.zenoh_config.is_none();
    let session = options
        .open()
        .await
        .context("cannot open the Zenoh session")?;
    let services = start_services(&session, &keys, simulation, args.segmentation).await?;
    let clock = SimTime(services.sim.clock());
    let grasps = GraspLog::new();
    let link = RobotLink::new(session.clone(), keys.clone(), Timeouts::default());
    let options = TreeOptions::default()
        .with_clock(clock.clone())
        .with_resources(Resources::new().with(link).with(grasps.clone()));
    let tree_path = scenario.tree_path();
    let from_file = super::remote_leaves::models_file(&args.remote)?;
    let (registry, loaded) = super::remote_leaves::load_known_first(
        &args.remote,
        &from_file,
        &session,
        &keys,
        "mantis run",
        args.zenoh.reaches_other_processes(),
        |registry| registry.load_file(&tree_path, &options),
    )
    .await;
    let mut tree = match loaded {
        Ok(tree) => {
            super::print_load_warnings(&tree);
            tree
        }
        Err(e) => {
            eprintln!("{e}");
            eprintln!(
                "{}: {} problem(s); not run",
                tree_path.display(),
                e.diagnostics.len()
            );
            return Ok(None);
        }
    };
    if progress {
        tree.attach_observer(Box::new(Progress::new(&tree.nodes(), clock.clone())));
    }
    let (leaf_failures, unrecovered) = LeafFailures::new(&tree.nodes());
    tree.attach_observer(Box::new(leaf_failures));
    // Recorded (`--record`), published for monitors (`mantis monitor` over
    // `--listen`/`--connect`) and served to Groot2 as `mantis exec` does.
    let telemetry = super::telemetry::attach(
        "mantis run",
        &session,
        &keys,
        &registry,
        &mut tree,
        args.record.as_deref(),
        None,
        &args.groot2,
    )
    .await?;
    // In real time the simulator's watchdog follows the run's heartbeats, as a driver in
    // another process does (instant commands never run long enough to need it).
    let heartbeats = if args.realtime {
        Some(Heartbeats::start(&session, &keys).await?)
    } else {
        None
    };
    let limit_s = scenario.file.scenario.time_limit_s;
    let limit = interfaces::seconds::duration_from_secs_at_most(
        "scenario.time_limit_s",
        limit_s,
        sim::MAX_TIME_LIMIT_S,
    )?;
    let deadline = executive::Clock::sleep_until(&clock, limit);
    let start = services
        .sim
        .with_simulation(|s| StartPositions::of(&s.world));
    let mut interrupted = None;
    let stop = async {
        tokio::select! {
            () = deadline => {}
            signal = signals.next() => interrupted = Some(signal),
        }
    };
    let outcome = tree.run_until(RunOptions::default(), stop).await;
    let sim_time_s = services.sim.clock().now_s();
    drop(heartbeats);
    // The run's result stands whatever happens to its monitoring and recording.
    super::telemetry::finish(
        "mantis run",
        telemetry,
        &outcome,
        executive::Clock::now(&clock),
    )
    .await;
    let (score, attempts, events) = services.sim.with_simulation(|s| {
        let attempts = GraspReport::from_attempts(&grasps.attempts(), &start, &s.world);
        (s.score(), attempts, s.world.events.clone())
    });
    drop(tree);
    drop(services);
    match tokio::time::timeout(CLOSE_TIMEOUT, session.close()).await {
        Ok(Ok(())) => {}
        Ok(Err(e)) => eprintln!("warning: cannot close the Zenoh session: {e}"),
        Err(_) => eprintln!("warning: the Zenoh session did not close within {CLOSE_TIMEOUT:?}"),
    }
    let timed_out = outcome.status != NodeStatus::Success && sim_time_s >= limit_s;
    let reason = if let Some(signal) = interrupted {
        Some(format!(
            "interrupted by {signal} after {sim_time_s:.1} s simulated; the tree was halted"
        ))
    } else if timed_out {
        Some(format!(
            "the time limit of {limit_s} s passed before the task was done"
        ))
    } else {
        unrecovered.root_cause(outcome.reason.clone())
    };
    // A run succeeds when the tree does and the score sheet gives every item its points.
    let missing: Vec<&str> = score
        .items
        .iter()
        .filter(|i| i.points < i.max)
        .map(|i| i.task.as_str())
        .collect();
    let tree_success = outcome.status == NodeStatus::Success;
    let success = tree_success && missing.is_empty();
    let reason = match reason {
        None if tree_success && !missing.is_empty() => Some(format!(
            "the tree succeeded but the score sheet does not give {}",
            missing.join(", ")
        )),
        other => other,
    };
    let report = RunReport {
        scenario: scenario.file.scenario.name.clone(),
        seed,
        success,
        reason,
        score,
        sim_time_s,
        wall_time_s: wall.elapsed().as_secs_f64(),
        grasps: attempts,
        events,
    };
    Ok(Some(Finished {
        report,
        interrupted,
    }))
}
