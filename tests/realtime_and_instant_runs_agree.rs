//! Real-time mode changes when commands end, not how: `mantis run --realtime --speed 10` and
//! the instant run of the same scenario and seed give the same success, score, grasps and
//! world events, on scenarios and seeds spread over a range (simulated times differ: the wall
//! time perception and planning take counts ten times as much at speed 10).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::time::Duration;

use child::Mantis;

const LIMIT: Duration = Duration::from_secs(120);

/// What must agree: success, points, grasps (object, kind, held), events (kind, subject).
fn outcome(scenario: &str, seed: u64, realtime: bool) -> serde_json::Value {
    let path = format!("scenarios/{scenario}.toml");
    let seed = seed.to_string();
    let mut args = vec!["run", &path, "--seed", &seed, "--json"];
    if realtime {
        args.extend(["--realtime", "--speed", "10"]);
    }
    let mut run = Mantis::start(&args);
    run.finish(LIMIT);
    let report: serde_json::Value = serde_json::from_str(run.seen.last().unwrap()).unwrap();
    let grasps: Vec<_> = report["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| (g["object"].clone(), g["kind"].clone(), g["success"].clone()))
        .collect();
    let events: Vec<_> = report["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (e["kind"].clone(), e["subject"].clone()))
        .collect();
    serde_json::json!({
        "success": report["success"],
        "points": report["score"]["points"],
        "grasps": grasps,
        "events": events,
    })
}

#[test]
fn realtime_and_instant_runs_end_alike_per_seed() {
    let cases = [
        ("pick_and_place", 3),
        ("pick_and_place", 250),
        ("ir_abort", 41),
        ("fetch_and_handover", 99),
        ("receive_object", 17),
    ];
    let mut agree = 0;
    for (scenario, seed) in cases {
        let instant = outcome(scenario, seed, false);
        let realtime = outcome(scenario, seed, true);
        println!("{scenario} seed {seed}: {instant}");
        assert_eq!(instant, realtime, "{scenario} seed {seed}");
        agree += 1;
    }
    println!("{agree}/{} scenario runs agree", cases.len());
}
