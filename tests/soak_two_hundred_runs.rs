//! Soak (issue 19): 200 scenario runs back to back in one `mantis run` process — the Table II
//! trials with 25 orientations per object, each trial a fresh simulated world, perception,
//! planner, Zenoh session and tree — with the process's anonymous resident memory and open file
//! descriptors sampled from `/proc/<pid>` every 100 ms. Neither may grow beyond a bound from
//! the 50th run to the last ten (medians), and a second process gives every seed the same result.
//!
//! The leak check runs the process with one glibc malloc arena (`MALLOC_ARENA_MAX=1`), so that
//! its resident memory follows the live heap. With the default arenas (up to 8 per core, one
//! taken by each thread that finds the others locked) the resident memory depends on how the
//! threads met: with the machine's other core busy it climbed 40 MiB by run 57 and fell back
//! by 15 MiB, while glibc's own count of bytes in use (`malloc_stats`) grew 2.4 MB over 280
//! runs. The second process runs with the default allocator as a user's does; its memory is
//! reported and held under an absolute bound.
//!
//! Ignored in the normal test run (about 70 s on two cores); `.ci/run` runs it with
//! `cargo test --release --test soak_two_hundred_runs -- --ignored --nocapture`, which prints
//! the figures the README quotes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/collected.rs"]
mod collected;

use std::time::{Duration, Instant};

use collected::{Mantis, root, temp_dir};

/// Runs in the soak: 8 objects × 25 orientations.
const RUNS: usize = 200;
/// Growth allowed from the 50th run to the end (medians over ten runs each), bytes, of the
/// anonymous resident memory with one malloc arena: over the 145 runs between the two medians a
/// leak of 120 KB a run exceeds it.
const RSS_GROWTH: u64 = 16 * 1024 * 1024;
/// The resident memory allowed at any time with the default allocator, bytes.
const RSS_PEAK: u64 = 512 * 1024 * 1024;
/// Growth of the open file descriptors allowed from the 50th run to the end.
const FD_GROWTH: usize = 8;

/// One sample of the process: resident bytes (all, and anonymous only: the heap, without the
/// pages of the binary and libraries, which come and go with the page cache), open
/// descriptors, trials finished so far.
#[derive(Debug, Clone, Copy)]
struct Sample {
    rss: u64,
    anon: u64,
    fds: usize,
    done: usize,
}

/// A `/proc/<pid>/status` field in kB, as bytes.
fn status_bytes(status: &str, field: &str) -> Option<u64> {
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix(field))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

fn sample(pid: u32, done: usize) -> Option<Sample> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).ok()?.count();
    Some(Sample {
        rss: status_bytes(&status, "VmRSS:")?,
        anon: status_bytes(&status, "RssAnon:")?,
        fds,
        done,
    })
}

fn soak_scenario() -> String {
    let text = std::fs::read_to_string(root().join("scenarios/grasp_robustness.toml")).unwrap();
    let tree = root().join("trees/grasp_robustness.xml");
    let mut soak = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or_default().trim();
        soak.push_str(&match key {
            "tree" => format!("tree = {:?}", tree.display().to_string()),
            "per_object" => "per_object = 25".to_owned(),
            "min_successes" => "min_successes = 1".to_owned(),
            _ => line.to_owned(),
        });
        soak.push('\n');
    }
    // The meshes are relative to the scenario's directory; the soak's is elsewhere.
    let meshes = root().join("scenarios/meshes");
    let soak = soak.replace("\"meshes/", &format!("\"{}/", meshes.display()));
    for key in ["tree = ", "per_object = 25", "min_successes = 1"] {
        assert!(
            soak.contains(key),
            "the soak scenario lacks `{key}`:\n{soak}"
        );
    }
    let dir = temp_dir("soak");
    let path = dir.join("soak.toml");
    std::fs::write(&path, soak).unwrap();
    path.display().to_string()
}

/// One soak process: its samples and its JSON table.
fn soak(scenario: &str, env: &[(&str, &str)]) -> (Vec<Sample>, serde_json::Value, Duration) {
    let started = Instant::now();
    let mut run = Mantis::start_with_env(&["run", scenario, "--json"], env);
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
        samples.extend(sample(pid, done));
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

/// The median of `value` over the samples taken while runs `from..to` were going on.
fn median(samples: &[Sample], from: usize, to: usize, value: fn(&Sample) -> u64) -> u64 {
    let mut values: Vec<u64> = samples
        .iter()
        .filter(|s| (from..to).contains(&s.done))
        .map(value)
        .collect();
    assert!(!values.is_empty(), "no samples during runs {from}..{to}");
    values.sort_unstable();
    values[values.len() / 2]
}

/// One line of figures for a soak process.
fn report(label: &str, samples: &[Sample], wall: Duration) {
    let first = median(samples, 1, 10, |s| s.rss);
    let at_50 = median(samples, 45, 55, |s| s.rss);
    let end = median(samples, RUNS - 10, RUNS + 1, |s| s.rss);
    let anon_at_50 = median(samples, 45, 55, |s| s.anon);
    let anon_end = median(samples, RUNS - 10, RUNS + 1, |s| s.anon);
    let peak = samples.iter().map(|s| s.rss).max().unwrap_or(0);
    let fds = |from, to| median(samples, from, to, |s| s.fds as u64);
    eprintln!(
        "soak ({label}): {RUNS} runs in {:.0} s; RSS runs 1-10 {:.0} MiB, runs 45-55 {:.0} MiB, \
         last 10 runs {:.0} MiB, peak {:.0} MiB; anonymous RSS runs 45-55 {:.0} MiB, last 10 \
         runs {:.0} MiB; FDs runs 1-10 {}, runs 45-55 {}, last 10 runs {}, peak {}",
        wall.as_secs_f64(),
        mib(first),
        mib(at_50),
        mib(end),
        mib(peak),
        mib(anon_at_50),
        mib(anon_end),
        fds(1, 10),
        fds(45, 55),
        fds(RUNS - 10, RUNS + 1),
        samples.iter().map(|s| s.fds).max().unwrap_or(0),
    );
}

#[test]
#[ignore = "soak: two processes of 200 runs each; .ci/run runs it"]
fn two_hundred_runs_in_one_process_hold_memory_and_descriptors() {
    let scenario = soak_scenario();
    let (samples, first, wall) = soak(&scenario, &[("MALLOC_ARENA_MAX", "1")]);
    assert_eq!(first["trials"], RUNS, "{first}");
    report("one malloc arena", &samples, wall);
    let anon_at_50 = median(&samples, 45, 55, |s| s.anon);
    let anon_end = median(&samples, RUNS - 10, RUNS + 1, |s| s.anon);
    assert!(
        anon_end <= anon_at_50 + RSS_GROWTH,
        "the anonymous resident memory grew from {:.0} MiB at run 50 to {:.0} MiB over the \
         last 10 runs",
        mib(anon_at_50),
        mib(anon_end)
    );
    let fds_at_50 = samples.iter().find(|s| s.done >= 50).unwrap().fds;
    let tail_peak_fds = samples
        .iter()
        .filter(|s| s.done >= 50)
        .map(|s| s.fds)
        .max()
        .unwrap();
    assert!(
        tail_peak_fds <= fds_at_50 + FD_GROWTH,
        "FDs grew from {fds_at_50} at run 50 to {tail_peak_fds}"
    );
    let (samples, second, wall) = soak(&scenario, &[]);
    report("default allocator", &samples, wall);
    let peak = samples.iter().map(|s| s.rss).max().unwrap();
    assert!(
        peak <= RSS_PEAK,
        "the resident memory reached {:.0} MiB with the default allocator",
        mib(peak)
    );
    assert_eq!(first["runs"], second["runs"], "a seed gave another result");
}
