//! `mantis driver-check` against `mantis sim`: with `--realtime` every clause passes; in
//! instant mode (every command completes at once) the clauses D1–D13 pass and the timing
//! clauses are N/A with `--instant`, and without `--instant` they fail, saying the driver does
//! not run commands in wall time.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::Output;
use std::time::Duration;

use child::{Mantis, free_port, run_bounded};

/// Longest one driver-check run may take.
const LIMIT: Duration = Duration::from_secs(180);

fn driver_check(args: &[&str]) -> Output {
    let mut all = vec!["driver-check"];
    all.extend_from_slice(args);
    run_bounded(&all, LIMIT)
}

/// Runs driver-check with `args`; it must exit 0, and each range of clauses must read its label.
fn assert_clauses(args: &[&str], expected: &[(&str, std::ops::RangeInclusive<u32>)]) {
    let out = driver_check(args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("{stdout}");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for (label, numbers) in expected {
        for n in numbers.clone() {
            let prefix = format!("{label:<4} D{n} ");
            assert!(
                stdout.lines().any(|l| l.starts_with(&prefix)),
                "D{n} is not {label}:\n{stdout}"
            );
        }
    }
}

#[test]
fn driver_check_passes_the_instant_simulator_and_marks_timing_not_applicable() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let _sim = Mantis::start(&[
        "sim",
        "scenarios/pick_and_place.toml",
        "--robot",
        "simcheck",
        "--listen",
        &endpoint,
    ]);
    let instant = ["--connect", &endpoint, "--robot", "simcheck", "--instant"];
    assert_clauses(&instant, &[("PASS", 1..=13), ("N/A", 14..=18)]);

    // Without --instant, the timing clauses are checked, and fail, saying why.
    let out = driver_check(&["--connect", &endpoint, "--robot", "simcheck", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let json: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).unwrap();
    let d14 = json["clauses"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "D14")
        .unwrap();
    assert_eq!(d14["verdict"], "FAIL", "{d14}");
    assert!(
        d14["detail"].as_str().unwrap().contains("--instant"),
        "{d14}"
    );
}

#[test]
fn driver_check_passes_every_clause_against_the_realtime_simulator() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let _sim = Mantis::start(&[
        "sim",
        "scenarios/pick_and_place.toml",
        "--realtime",
        "--speed",
        "1",
        // Longer than the default 100 ms: a heartbeat held up on a loaded 2-core CI machine
        // must not stop the run; driver-check is told, and gets more slack on its bounds.
        "--watchdog-ms",
        "500",
        "--robot",
        "simrt",
        "--listen",
        &endpoint,
    ]);
    let checked = [
        "--connect",
        &endpoint,
        "--robot",
        "simrt",
        "--watchdog-ms",
        "500",
        "--slack-ms",
        "500",
    ];
    assert_clauses(&checked, &[("PASS", 1..=18)]);
}
