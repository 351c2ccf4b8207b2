//! `mantis driver-check --connect ENDPOINT`: the conformance suite of the robot interface. It
//! talks to a robot driver over Zenoh as an executive does and prints one line per numbered
//! clause of docs/robot-interface.md (`PASS`, `FAIL` or `N/A`, the clause, what it measured);
//! `--json` prints one JSON object instead. Exit codes: 0 every clause passed (or does not
//! apply), 1 a clause failed, 2 bad arguments or no Zenoh session.
//!
//! It moves the robot: the head, the torso, the right arm (down towards the floor for the
//! guarded move), the right gripper and the base by 5 cm. Every wait is bounded.

mod clauses;
mod motion_checks;
mod preemption;
mod probe;

use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use serde::Serialize;

use clauses::{CLAUSES, Clause, Verdict};
use preemption::Timing;
use probe::Probe;

/// Arguments of `mantis driver-check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Zenoh session options: `--connect` the driver (or its router), `--robot` its name.
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
    /// The driver completes commands at once (a simulator's instant mode): the clauses on
    /// timing, preemption and the watchdog (D14–D18) are reported N/A instead of checked.
    #[arg(long)]
    pub instant: bool,
    /// The driver's watchdog timeout, milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 100)]
    pub watchdog_ms: u64,
    /// Added to every timing bound for the network and a loaded machine, milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 150)]
    pub slack_ms: u64,
    /// Longest wait for one command's reply, seconds.
    #[arg(long, value_name = "SECS", default_value_t = 30)]
    pub command_timeout: u64,
    /// Wait up to this long, seconds, for the driver's state query to announce itself.
    #[arg(long, value_name = "SECS", default_value_t = 10)]
    pub wait_for_driver: u64,
    /// Print the result as one JSON object: `{"robot", "passed", "failed", "not_applicable",
    /// "clauses": [{"id", "title", "verdict", "detail"}]}`.
    #[arg(long)]
    pub json: bool,
    /// Print the clauses (number and title) and exit without connecting.
    #[arg(long)]
    pub list: bool,
}

/// Runs `mantis driver-check`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.list {
        for c in &CLAUSES {
            println!("{} {}", c.id, c.title);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let keys = args.zenoh.keys()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    let verdicts = runtime.block_on(async {
        let session = args.zenoh.options().open().await?;
        let probe = Probe {
            session: session.clone(),
            keys: keys.clone(),
            command_timeout: Duration::from_secs(args.command_timeout),
        };
        let found = wait_for_driver(&probe, Duration::from_secs(args.wait_for_driver)).await;
        let verdicts = match found {
            Ok(()) => check_all(&probe, &args).await,
            Err(e) => CLAUSES
                .iter()
                .map(|c| (c, Verdict::Fail(e.clone())))
                .collect(),
        };
        let _ = tokio::time::timeout(Duration::from_secs(5), session.close()).await;
        anyhow::Ok(verdicts)
    })?;
    runtime.shutdown_timeout(Duration::from_secs(2));
    let failed = verdicts.iter().filter(|(_, v)| v.failed()).count();
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&output(keys.robot(), &verdicts))?
        );
    } else {
        for (c, v) in &verdicts {
            println!("{:<4} {:<3} {}: {}", v.label(), c.id, c.title, v.detail());
        }
        let passed = verdicts
            .iter()
            .filter(|(_, v)| matches!(v, Verdict::Pass(_)))
            .count();
        println!(
            "{passed} passed, {failed} failed, {} not applicable",
            verdicts.len() - passed - failed
        );
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Waits (bounded) until the driver's state query has a liveliness token.
async fn wait_for_driver(probe: &Probe, limit: Duration) -> Result<(), String> {
    let key = probe.keys.robot_state_query();
    let deadline = tokio::time::Instant::now() + limit;
    loop {
        if interfaces::service::is_alive(&probe.session, &key, Duration::from_millis(300)).await {
            return Ok(());
        }
        if tokio::time::Instant::now() >= deadline {
            return Err(format!(
                "no driver announced `{key}` within {} s (is it running, and is this the robot's name?)",
                limit.as_secs()
            ));
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Runs every clause in order.
async fn check_all(probe: &Probe, args: &Args) -> Vec<(&'static Clause, Verdict)> {
    let mut out: Vec<(&'static Clause, Verdict)> = Vec::new();
    let mut put = |id: &str, verdict: Verdict| {
        if let Some(c) = clauses::by_id(id) {
            out.push((c, verdict));
        }
    };
    let (rate, stamps) = motion_checks::published_state(probe).await;
    put("D1", rate.into());
    put("D2", stamps.into());
    put("D3", motion_checks::state_query(probe).await.into());
    put("D4", motion_checks::liveliness(probe).await.into());
    put("D5", motion_checks::head(probe).await.into());
    put("D6", motion_checks::torso(probe).await.into());
    put("D7", motion_checks::arm(probe).await.into());
    put("D8", motion_checks::gripper(probe).await.into());
    put("D9", motion_checks::compliance(probe).await.into());
    put("D10", motion_checks::base(probe).await.into());
    put("D11", motion_checks::refusals(probe).await.into());
    put("D12", motion_checks::malformed_requests(probe).await.into());
    put("D13", motion_checks::guarded_move(probe).await.into());
    if args.instant {
        for c in CLAUSES.iter().filter(|c| c.realtime) {
            put(
                c.id,
                Verdict::NotApplicable(
                    "--instant: the driver completes commands at once".to_owned(),
                ),
            );
        }
        return out;
    }
    let timing = Timing {
        watchdog: Duration::from_millis(args.watchdog_ms),
        slack: Duration::from_millis(args.slack_ms),
    };
    let home = probe.state().await.map(|s| s.right.ee_pose);
    let (stopped, moving_rate) = preemption::stop_preempts(probe, timing).await;
    put("D14", restored(probe, &home, stopped.into()).await);
    put("D16", moving_rate.into());
    let newer = preemption::newer_command_preempts(probe).await;
    put("D15", restored(probe, &home, newer.into()).await);
    let heartbeat = preemption::watchdog_heartbeat(probe, timing).await;
    put("D17", restored(probe, &home, heartbeat.into()).await);
    let token = preemption::watchdog_liveliness(probe, timing).await;
    put("D18", restored(probe, &home, token.into()).await);
    out.sort_by_key(|(c, _)| CLAUSES.iter().position(|k| k.id == c.id));
    out
}

/// Puts the right gripper back where it stood before the preemption clauses; a failure to do
/// so fails the clause that moved it (unless it failed already).
async fn restored(
    probe: &Probe,
    home: &Result<interfaces::Pose, String>,
    verdict: Verdict,
) -> Verdict {
    let Ok(pose) = home else {
        return verdict;
    };
    match preemption::restore_arm(probe, *pose).await {
        Err(e) if !verdict.failed() => Verdict::Fail(e),
        _ => verdict,
    }
}

/// `mantis driver-check --json` (fields in docs/json-outputs.md).
#[derive(Debug, Serialize)]
struct DriverCheckOutput<'a> {
    robot: &'a str,
    passed: usize,
    failed: usize,
    not_applicable: usize,
    clauses: Vec<ClauseOutput<'a>>,
}

/// One clause's verdict.
#[derive(Debug, Serialize)]
struct ClauseOutput<'a> {
    id: &'static str,
    title: &'static str,
    verdict: &'static str,
    detail: &'a str,
}

/// The `--json` output.
fn output<'a>(robot: &'a str, verdicts: &'a [(&'static Clause, Verdict)]) -> DriverCheckOutput<'a> {
    let count = |f: fn(&Verdict) -> bool| verdicts.iter().filter(|(_, v)| f(v)).count();
    DriverCheckOutput {
        robot,
        passed: count(|v| matches!(v, Verdict::Pass(_))),
        failed: count(Verdict::failed),
        not_applicable: count(|v| matches!(v, Verdict::NotApplicable(_))),
        clauses: verdicts
            .iter()
            .map(|(c, v)| ClauseOutput {
                id: c.id,
                title: c.title,
                verdict: v.label(),
                detail: v.detail(),
            })
            .collect(),
    }
}
