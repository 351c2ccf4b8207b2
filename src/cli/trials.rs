//! `mantis trials SCENARIO --seeds A..B [--jobs N] [--json]`: runs a scenario once per seed,
//! as `mantis run` does (world, robot, perception, planner and executive on one embedded
//! Zenoh session per run), `N` runs at a time on worker threads, and reports the success
//! rate with its Wilson 95 % interval, grasp success at the first attempt and after retries,
//! the failed runs by root cause, and the simulated and wall time per run.
//!
//! A run succeeds when its tree ends in SUCCESS and the score sheet gives every item its full
//! points. Exit codes: 0 every run done (whatever their outcome), 1 interrupted, 2 bad input.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context as _;
use serde::Serialize;

use super::ZenohArgs;
use super::rounding::{round, round_all};
use super::run;
use super::run_report::RunReport;
use super::trial_stats::{GraspCounts, median_p90_max, root_cause, wilson_95};

/// Most seeds one call runs.
pub const MAX_SEEDS: u64 = 100_000;
/// Most parallel runs.
pub const MAX_JOBS: usize = 64;

/// Arguments of `mantis trials`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML); not a `[trials]` scenario (`mantis run` runs those).
    pub scenario: PathBuf,
    /// The seeds, `A..B` with both ends included (`1000..1099` is 100 runs).
    #[arg(long, value_name = "A..B", value_parser = parse_seeds)]
    pub seeds: SeedRange,
    /// Runs at a time, each on its own thread with its own Zenoh session (default: the
    /// number of cores).
    #[arg(long, value_name = "N", value_parser = parse_jobs)]
    pub jobs: Option<usize>,
    /// Print the statistics as one JSON object on stdout (docs/json-outputs.md).
    #[arg(long)]
    pub json: bool,
}

/// Seeds `first..=last`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SeedRange {
    /// First seed.
    pub first: u64,
    /// Last seed, included.
    pub last: u64,
}

impl SeedRange {
    /// Number of seeds.
    pub fn len(&self) -> u64 {
        self.last - self.first + 1
    }
}

/// Parses `--seeds A..B`.
fn parse_seeds(text: &str) -> Result<SeedRange, String> {
    let valid =
        format!("valid: A..B, two seeds with A ≤ B and at most {MAX_SEEDS} seeds, e.g. 1000..1099");
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| format!("`{text}` is not a range; {valid}"))?;
    let num = |s: &str| {
        s.trim().parse::<u64>().map_err(|_| {
            format!(
                "`{s}` in `{text}` is not a seed (0 to {}); {valid}",
                u64::MAX
            )
        })
    };
    let (first, last) = (num(a)?, num(b)?);
    if first > last || last - first >= MAX_SEEDS {
        return Err(format!("`{text}`: {valid}"));
    }
    Ok(SeedRange { first, last })
}

/// Parses `--jobs N`.
fn parse_jobs(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_JOBS).contains(&n) => Ok(n),
        _ => Err(format!(
            "`{text}`: valid: a number of runs at a time from 1 to {MAX_JOBS}"
        )),
    }
}

/// What one seed's run reports.
#[derive(Debug, Clone)]
struct SeedRun {
    report: RunReport,
    interrupted: bool,
}

/// Runs `mantis trials`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenario = match super::load_scenario(&args.scenario) {
        Ok(s) => s,
        Err(code) => return Ok(code),
    };
    if scenario.file.trials.is_some() {
        eprintln!(
            "error: {} has a [trials] table (one run per object and orientation): run it with `mantis run {}`",
            args.scenario.display(),
            args.scenario.display()
        );
        return Ok(ExitCode::from(2));
    }
    let seeds = args.seeds;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(seeds.len() as usize);
    // Every world is built first: a seed whose world cannot be built is bad input.
    for seed in seeds.first..=seeds.last {
        if let Err(e) = sim::Simulation::new(&scenario, seed) {
            eprintln!("error: {} with seed {seed}: {e}", args.scenario.display());
            return Ok(ExitCode::from(2));
        }
    }
    let run_args = run::Args {
        scenario: args.scenario.clone(),
        seed: None,
        speed: None,
        realtime: false,
        json: false,
        record: None,
        groot2: super::groot2::Groot2Args {
            groot2: None,
            groot2_address: std::net::Ipv4Addr::LOCALHOST.into(),
        },
        segmentation: None,
        trial: None,
        zenoh: ZenohArgs {
            listen: Vec::new(),
            connect: Vec::new(),
            zenoh_config: None,
            robot: None,
            connect_timeout: std::time::Duration::ZERO,
        },
        // The runs' sessions reach no other process: no remote leaves.
        remote: super::remote_leaves::RemoteLeafArgs {
            remote_models: None,
            remote_wait: std::time::Duration::ZERO,
            remote_timeout: None,
        },
    };
    let wall = Instant::now();
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let results: Mutex<Vec<SeedRun>> = Mutex::new(Vec::new());
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                if let Err(e) = worker(&run_args, &scenario, seeds, &next, &stop, &results) {
                    stop.store(true, Ordering::SeqCst);
                    if let Ok(mut f) = failure.lock() {
                        f.get_or_insert(e);
                    }
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    let mut runs = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a run panicked"))?;
    runs.sort_by_key(|r| r.report.seed);
    let stats = Stats::of(&runs, wall.elapsed().as_secs_f64());
    let name = &scenario.file.scenario.name;
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&stats.output(name, seeds, jobs, &runs))?
        );
    } else {
        print!("{}", stats.to_text(name, seeds, jobs));
    }
    let interrupted = runs.iter().any(|r| r.interrupted) || runs.len() < seeds.len() as usize;
    Ok(if interrupted {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// One worker: takes the next seed until none is left or a stop signal came, runs it on its
/// own runtime and session.
fn worker(
    run_args: &run::Args,
    scenario: &sim::Scenario,
    seeds: SeedRange,
    next: &AtomicUsize,
    stop: &AtomicBool,
    results: &Mutex<Vec<SeedRun>>,
) -> anyhow::Result<()> {
    let (runtime, mut signals) = super::runtime_with_stop_signals(1)?;
    loop {
        let k = next.fetch_add(1, Ordering::SeqCst) as u64;
        if k >= seeds.len() || stop.load(Ordering::SeqCst) {
            return Ok(());
        }
        let seed = seeds.first + k;
        let simulation = sim::Simulation::new(scenario, seed)
            .with_context(|| format!("seed {seed}: the world cannot be built"))?;
        let finished = runtime
            .block_on(run::run_scenario(
                run_args,
                scenario,
                simulation,
                seed,
                false,
                &mut signals,
            ))?
            .ok_or_else(|| anyhow::anyhow!("the scenario's tree does not load"))?;
        let interrupted = finished.interrupted.is_some();
        if interrupted {
            stop.store(true, Ordering::SeqCst);
        }
        let run = SeedRun {
            report: finished.report,
            interrupted,
        };
        if !run.report.success {
            eprintln!(
                "seed {seed}: failed: {}",
                run.report.reason.as_deref().unwrap_or("no reason")
            );
        }
        results
            .lock()
            .map_err(|_| anyhow::anyhow!("a run panicked"))?
            .push(run);
    }
}

/// The statistics of a set of runs.
#[derive(Debug, Clone, PartialEq)]
struct Stats {
    runs: usize,
    successes: usize,
    wilson: [f64; 2],
    grasps: GraspCounts,
    failures: Vec<(String, usize)>,
    sim_time_s: [f64; 3],
    wall_time_s: [f64; 3],
    total_wall_s: f64,
}

impl Stats {
    fn of(runs: &[SeedRun], total_wall_s: f64) -> Stats {
        let successes = runs.iter().filter(|r| r.report.success).count();
        let mut grasps = GraspCounts::default();
        for r in runs {
            grasps.add_run(&r.report.grasps);
        }
        let mut failures: Vec<(String, usize)> = Vec::new();
        for r in runs.iter().filter(|r| !r.report.success) {
            let cause = root_cause(r.report.reason.as_deref().unwrap_or("no reason"));
            match failures.iter_mut().find(|(c, _)| *c == cause) {
                Some((_, n)) => *n += 1,
                None => failures.push((cause, 1)),
            }
        }
        failures.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        let sim: Vec<f64> = runs.iter().map(|r| r.report.sim_time_s).collect();
        let wall: Vec<f64> = runs.iter().map(|r| r.report.wall_time_s).collect();
        Stats {
            runs: runs.len(),
            successes,
            wilson: wilson_95(successes, runs.len()),
            grasps,
            failures,
            sim_time_s: median_p90_max(&sim),
            wall_time_s: median_p90_max(&wall),
            total_wall_s,
        }
    }

    fn to_text(&self, name: &str, seeds: SeedRange, jobs: usize) -> String {
        let pct = |a: usize, b: usize| {
            if b == 0 {
                0.0
            } else {
                100.0 * a as f64 / b as f64
            }
        };
        let mut out = String::new();
        let _ = writeln!(
            out,
            "\n{name}: {} runs, seeds {}..{}, {jobs} at a time, {:.1} s wall",
            self.runs, seeds.first, seeds.last, self.total_wall_s
        );
        let _ = writeln!(
            out,
            "success        {} / {} = {:.1} % (Wilson 95 %: {:.1} – {:.1} %)",
            self.successes,
            self.runs,
            pct(self.successes, self.runs),
            100.0 * self.wilson[0],
            100.0 * self.wilson[1]
        );
        let g = self.grasps;
        let _ = writeln!(
            out,
            "grasps         first attempt {} / {} = {:.1} %, after retries {} / {} = {:.1} %",
            g.first_attempt,
            g.objects,
            pct(g.first_attempt, g.objects),
            g.after_retry,
            g.objects,
            pct(g.after_retry, g.objects)
        );
        if !self.failures.is_empty() {
            let _ = writeln!(out, "failures by root cause");
            for (cause, n) in &self.failures {
                let _ = writeln!(out, "  {n:>4}  {cause}");
            }
        }
        let t = |v: [f64; 3]| format!("median {:.1} s, p90 {:.1} s, max {:.1} s", v[0], v[1], v[2]);
        let _ = writeln!(out, "simulated time {}", t(self.sim_time_s));
        let _ = writeln!(out, "wall time      {}", t(self.wall_time_s));
        out
    }

    fn output<'a>(
        &'a self,
        name: &'a str,
        seeds: SeedRange,
        jobs: usize,
        runs: &'a [SeedRun],
    ) -> TrialsOutput<'a> {
        let dist = |v: [f64; 3]| Distribution {
            median: round(v[0], 3),
            p90: round(v[1], 3),
            max: round(v[2], 3),
        };
        let rate = if self.runs == 0 {
            0.0
        } else {
            self.successes as f64 / self.runs as f64
        };
        TrialsOutput {
            scenario: name,
            seeds,
            jobs,
            runs: self.runs,
            successes: self.successes,
            success_rate: round(rate, 4),
            wilson_95: round_all(self.wilson, 4),
            grasps: self.grasps,
            failures: self
                .failures
                .iter()
                .map(|(cause, count)| FailureCount {
                    cause,
                    count: *count,
                })
                .collect(),
            sim_time_s: dist(self.sim_time_s),
            wall_time_s: dist(self.wall_time_s),
            total_wall_s: round(self.total_wall_s, 3),
            per_seed: runs
                .iter()
                .map(|r| SeedOutput {
                    seed: r.report.seed,
                    success: r.report.success,
                    reason: r.report.reason.as_deref(),
                    sim_time_s: round(r.report.sim_time_s, 3),
                    wall_time_s: round(r.report.wall_time_s, 3),
                })
                .collect(),
        }
    }
}

/// `mantis trials SCENARIO --seeds A..B --json`: the statistics of the runs (fields in
/// docs/json-outputs.md).
#[derive(Debug, Serialize)]
struct TrialsOutput<'a> {
    scenario: &'a str,
    seeds: SeedRange,
    jobs: usize,
    runs: usize,
    successes: usize,
    success_rate: f64,
    wilson_95: [f64; 2],
    grasps: GraspCounts,
    failures: Vec<FailureCount<'a>>,
    sim_time_s: Distribution,
    wall_time_s: Distribution,
    total_wall_s: f64,
    per_seed: Vec<SeedOutput<'a>>,
}

/// Failed runs of one root cause.
#[derive(Debug, Serialize)]
struct FailureCount<'a> {
    cause: &'a str,
    count: usize,
}

/// Median, 90th percentile and maximum (nearest rank), seconds.
#[derive(Debug, Serialize)]
struct Distribution {
    median: f64,
    p90: f64,
    max: f64,
}

/// One run of the seed range.
#[derive(Debug, Serialize)]
struct SeedOutput<'a> {
    seed: u64,
    success: bool,
    reason: Option<&'a str>,
    sim_time_s: f64,
    wall_time_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_ranges_include_both_ends_and_refuse_bad_text() {
        let r = parse_seeds("1000..1099").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((r.first, r.last, r.len()), (1000, 1099, 100));
        for bad in ["1000", "9..3", "a..4", "0..100000"] {
            let e = parse_seeds(bad).err().unwrap_or_default();
            assert!(e.contains("valid: A..B"), "{bad}: {e}");
        }
        assert!(parse_jobs("0").is_err() && parse_jobs("65").is_err());
        assert_eq!(parse_jobs("2"), Ok(2));
    }
}
