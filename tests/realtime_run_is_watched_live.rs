//! `mantis run scenarios/pick_and_place.toml --realtime` watched by `mantis monitor --plain`
//! in another process over loopback TCP: the transitions reach the monitor spread over the
//! run's wall time as the robot moves, not all at its end.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::time::{Duration, Instant};

use child::{Mantis, free_port};

const LIMIT: Duration = Duration::from_secs(60);

/// The monitor listens and the run connects to it, so the monitor is there from the run's
/// first transition (a monitor connecting to the run may join seconds late on a loaded
/// machine, and then sees a shorter span).
#[test]
fn a_monitor_sees_a_realtime_run_progress_live() {
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let mut monitor = Mantis::start(&[
        "monitor",
        "--plain",
        "--until-outcome",
        "--robot",
        "live",
        "--listen",
        &endpoint,
    ]);
    let listening = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            listening.elapsed() < LIMIT,
            "the monitor does not listen on {endpoint}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let mut run = Mantis::start(&[
        "run",
        "scenarios/pick_and_place.toml",
        "--realtime",
        "--speed",
        "4",
        "--robot",
        "live",
        "--connect",
        &endpoint,
        "--json",
    ]);
    let started = Instant::now();
    let mut arrivals = Vec::new();
    loop {
        let line = monitor.wait_for(LIMIT, |_| true);
        if line.starts_with("transition ") {
            arrivals.push(started.elapsed().as_secs_f64());
        }
        if line.starts_with("outcome ") {
            break;
        }
    }
    assert_eq!(run.finish(LIMIT), Some(0), "{}", run.seen.join("\n"));
    let report: serde_json::Value = serde_json::from_str(run.seen.last().unwrap()).unwrap();
    let wall_s = report["wall_time_s"].as_f64().unwrap();
    assert!(arrivals.len() >= 20, "{} transitions", arrivals.len());
    let (first, last) = (arrivals[0], *arrivals.last().unwrap());
    let span = last - first;
    // Which tenth of the span each transition arrived in.
    let mut tenths = [0usize; 10];
    for t in &arrivals {
        let k = (((t - first) / span) * 10.0).floor() as usize;
        tenths[k.min(9)] += 1;
    }
    let busiest = tenths.iter().max().copied().unwrap_or(0);
    println!(
        "{} transitions over {span:.2} s of a {wall_s:.2} s run; per tenth of the span: {tenths:?}",
        arrivals.len()
    );
    assert!(
        span >= 0.5 * wall_s && span > 1.5,
        "the transitions arrived within {span:.2} s of a {wall_s:.2} s run"
    );
    assert!(
        tenths.iter().filter(|n| **n > 0).count() >= 4,
        "the transitions came in bursts: {tenths:?}"
    );
    assert!(
        busiest * 10 < arrivals.len() * 8,
        "most transitions arrived at once: {tenths:?}"
    );
    assert_eq!(monitor.finish(LIMIT), Some(0));
}
