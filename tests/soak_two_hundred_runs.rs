//! Soak (issue 19): 200 scenario runs back to back in one `mantis run` process — the Table II
//! trials with 25 orientations per object, each trial a fresh simulated world, perception,
//! planner, Zenoh session and tree — with the process's resident memory and open file
//! descriptors sampled from `/proc/<pid>` every 100 ms. Neither may grow beyond a bound over
//! the last 150 runs, and a second process gives every seed the same result.
//!
//! Ignored in the normal test run (about two minutes on two cores); `.ci/run` runs it with
//! `cargo test --release --test soak_two_hundred_runs -- --ignored --nocapture`, which prints
//! the figures the README quotes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/collected.rs"]
mod collected;

use std::time::{Duration, Instant};

use collected::{Mantis, root, temp_dir};

/// Runs in the soak: 8 objects × 25 orientations.
const RUNS: usize = 200;
/// Growth of the resident memory allowed from the 50th run to the end, bytes.
const RSS_GROWTH: u64 = 48 * 1024 * 1024;
/// Growth of the open file descriptors allowed from the 50th run to the end.
const FD_GROWTH: usize = 8;

/// One sample of the process: resident bytes, open descriptors, trials finished so far.
#[derive(Debug, Clone, Copy)]
struct Sample {
    rss: u64,
    fds: usize,
    done: usize,
}

fn sample(pid: u32) -> Option<(u64, usize)> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).ok()?.count();
    Some((kb * 1024, fds))
}

fn soak_scenario() -> String {
    let text = std::fs::read_to_string(root().join("scenarios/grasp_robustness.toml")).unwrap();
    let tree = root().join("trees/grasp_robustness.xml");
    let dir = temp_dir("soak");
    let path = dir.join("soak.toml");
    std::fs::write(
        &path,
        text.replace(
            "tree = \"../trees/grasp_robustness.xml\"",
            &format!("tree = {:?}", tree.display().to_string()),
        )
        .replace("per_object = 10", "per_object = 25")
        .replace("min_successes = 76", "min_successes = 1"),
    )
    .unwrap();
    path.display().to_string()
}

/// One soak process: its samples and its JSON table.
fn soak(scenario: &str) -> (Vec<Sample>, serde_json::Value, Duration) {
    let started = Instant::now();
    let mut run = Mantis::start(&["run", scenario, "--json"]);
    let pid = run.child.id();
    let mut samples = Vec::new();
    while run.child.try_wait().unwrap().is_none() {
        assert!(
            started.elapsed() < Duration::from_secs(900),
            "the soak takes too long"
        );
        let done = run
            .stderr()
            .lines()
            .filter(|l| l.contains(" wall)"))
            .count();
        if let Some((rss, fds)) = sample(pid) {
            samples.push(Sample { rss, fds, done });
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let status = run.wait(Duration::from_secs(10));
    assert!(
        status.code().is_some_and(|c| c <= 1),
        "{status}: {}",
        run.stderr()
    );
    let json: serde_json::Value = serde_json::from_str(run.stdout().trim()).unwrap();
    (samples, json, started.elapsed())
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

#[test]
#[ignore = "soak: two processes of 200 runs each; .ci/run runs it"]
fn two_hundred_runs_in_one_process_hold_memory_and_descriptors() {
    let scenario = soak_scenario();
    let (samples, first, wall) = soak(&scenario);
    assert_eq!(first["trials"], RUNS, "{first}");
    let settled: Vec<&Sample> = samples.iter().filter(|s| s.done >= 50).collect();
    // The start: once the first run is done (the process has opened its libraries).
    let start = *samples.iter().find(|s| s.done >= 1).unwrap();
    let end = **settled.first().unwrap();
    let last = *samples.last().unwrap();
    let peak_rss = samples.iter().map(|s| s.rss).max().unwrap();
    let peak_fds = samples.iter().map(|s| s.fds).max().unwrap();
    let tail_peak_rss = settled.iter().map(|s| s.rss).max().unwrap();
    let tail_peak_fds = settled.iter().map(|s| s.fds).max().unwrap();
    eprintln!(
        "soak: {RUNS} runs in {:.0} s; RSS after run 1 {:.0} MiB, at run 50 {:.0} MiB, end {:.0} \
         MiB, peak {:.0} MiB; FDs after run 1 {}, at run 50 {}, end {}, peak {}",
        wall.as_secs_f64(),
        mib(start.rss),
        mib(end.rss),
        mib(last.rss),
        mib(peak_rss),
        start.fds,
        end.fds,
        last.fds,
        peak_fds
    );
    assert!(
        tail_peak_rss <= end.rss + RSS_GROWTH,
        "RSS grew from {:.0} MiB at run 50 to {:.0} MiB",
        mib(end.rss),
        mib(tail_peak_rss)
    );
    assert!(
        tail_peak_fds <= end.fds + FD_GROWTH,
        "FDs grew from {} at run 50 to {tail_peak_fds}",
        end.fds
    );
    let (_, second, _) = soak(&scenario);
    assert_eq!(first["runs"], second["runs"], "a seed gave another result");
}
