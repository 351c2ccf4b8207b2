//! The main job end to end: `mantis run` on the scenarios in `scenarios/`, each a full run of
//! the simulated robot, perception, the planner and the executive in one process, judged by the
//! score sheet of `--json`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn scenario(name: &str) -> PathBuf {
    root().join("scenarios").join(format!("{name}.toml"))
}

/// `mantis run SCENARIO --json [--seed N]`: the exit code and the parsed score sheet.
fn run(path: &Path, seed: Option<u64>) -> (i32, Value) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mantis"));
    cmd.arg("run").arg(path).arg("--json");
    if let Some(seed) = seed {
        cmd.args(["--seed", &seed.to_string()]);
    }
    let out = cmd.output().expect("mantis runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let json: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "{}: not JSON ({e}): {stdout}\nstderr: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap_or(-1), json)
}

/// Runs the seeds on both cores; returns (seed, exit code, score sheet) in seed order.
fn run_seeds(path: &Path, seeds: impl IntoIterator<Item = u64>) -> Vec<(u64, i32, Value)> {
    let seeds: Arc<Vec<u64>> = Arc::new(seeds.into_iter().collect());
    let next = Arc::new(AtomicU64::new(0));
    let results = Arc::new(Mutex::new(Vec::new()));
    let workers: Vec<_> = (0..2)
        .map(|_| {
            let (next, results, path) = (next.clone(), results.clone(), path.to_owned());
            let seeds = seeds.clone();
            std::thread::spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst) as usize;
                    let Some(&seed) = seeds.get(i) else {
                        break;
                    };
                    let (code, json) = run(&path, Some(seed));
                    results.lock().unwrap().push((seed, code, json));
                }
            })
        })
        .collect();
    for w in workers {
        w.join().unwrap();
    }
    let mut results = Arc::try_unwrap(results).unwrap().into_inner().unwrap();
    results.sort_by_key(|r| r.0);
    results
}

fn succeeded(json: &Value) -> bool {
    json["success"].as_bool() == Some(true)
}

/// Asserts at least `need` of the seeds succeed, listing each failure's reason.
fn assert_seeds(name: &str, seeds: impl IntoIterator<Item = u64>, need: usize) {
    let results = run_seeds(&scenario(name), seeds);
    let failures: Vec<String> = results
        .iter()
        .filter(|(_, code, json)| !(succeeded(json) && *code == 0))
        .map(|(seed, code, json)| format!("seed {seed} (exit {code}): {}", json["reason"]))
        .collect();
    let ok = results.len() - failures.len();
    assert!(
        ok >= need,
        "{name}: {ok} of {} seeds succeeded, need {need}:\n{}",
        results.len(),
        failures.join("\n")
    );
    for (seed, _, json) in &results {
        let sim = json["sim_time_s"].as_f64().unwrap();
        let wall = json["wall_time_s"].as_f64().unwrap();
        assert!(sim > 0.0 && wall > 0.0, "{name} seed {seed}: {json}");
    }
}

#[test]
fn pick_three_objects_succeeds_on_at_least_19_of_20_seeds() {
    assert_seeds("pick_three_objects", 1..=20, 19);
}

#[test]
fn breakfast_succeeds_on_at_least_9_of_10_seeds() {
    assert_seeds("breakfast", 1..=10, 9);
}

/// The cluttered table, its layout drawn per seed: 20 seeds spread over 40–990 (the README's
/// trials use 1000–1099). Measured 20 of 20 here (README).
#[test]
fn clear_the_table_succeeds_on_at_least_18_of_20_spread_seeds() {
    assert_seeds("clear_the_table", (40..=990).step_by(50), 18);
}

#[test]
fn every_scenario_succeeds_with_its_own_seed() {
    let mut names: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 6, "{names:?}");
    for path in names {
        if path.file_stem().is_some_and(|s| s == "grasp_robustness") {
            continue; // 80 runs: its own test below.
        }
        let (code, json) = run(&path, None);
        assert!(
            code == 0 && succeeded(&json),
            "{}: exit {code}: {json}",
            path.display()
        );
        let items = json["score"]["items"].as_array().unwrap();
        assert!(
            items.iter().all(|i| i["points"] == i["max"]),
            "{}: {json}",
            path.display()
        );
    }
}

#[test]
fn the_ir_sensors_stop_an_approach_into_an_unseen_glass_and_the_tree_recovers() {
    for seed in [1, 2, 3] {
        let (code, json) = run(&scenario("ir_abort"), Some(seed));
        assert_eq!(code, 0, "{json}");
        let grasps = json["grasps"].as_array().unwrap();
        let first = &grasps[0];
        assert_eq!(first["success"], false, "{json}");
        // The failed side grasp was reported under the glass, the body nearest to its grasp
        // position; it is named after its target, the cup.
        assert_eq!(first["object"], "cup", "{json}");
        let reason = first["reason"].as_str().unwrap();
        assert!(
            reason.contains("premature contact") && reason.contains("IR sensor"),
            "{reason}"
        );
        let last = grasps.last().unwrap();
        assert!(last["success"] == true && last["object"] == "cup", "{json}");
        // The glass still stands and nothing was knocked over.
        let items = json["score"]["items"].as_array().unwrap();
        assert!(items.iter().all(|i| i["points"] == i["max"]), "{json}");
        let knocked = json["score"]["penalties"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["kind"] == "knocked_over")
            .unwrap();
        assert_eq!(knocked["count"], 0, "{json}");
    }
}

/// Table II with the arm's execution error (±5 mm, ±2°) and IR noise: the top grasps of the
/// thin objects (the pen, 12 mm across, the chewing gums, the tissues) descend until the
/// averaged finger-tip IR reading sees the table, so a hand a few millimetres low or high
/// neither touches the table nor closes above the object's widest part. The cup (with its
/// handle) and the banana (curved) are meshes of convex parts. The scenario's seed holds 80 of
/// 80 at the first attempt and after retries (seeds 1–5: 79–80 and 80); the misses elsewhere
/// are the pen's top grasps where a pad touches it just under the 5 mm a grip needs.
#[test]
fn table_ii_with_the_full_system_holds_at_least_79_of_80_grasps() {
    let (code, json) = run(&scenario("grasp_robustness"), None);
    assert_eq!(json["trials"], 80, "{json}");
    let ok = json["successes"].as_u64().unwrap();
    let first = json["first_attempt_successes"].as_u64().unwrap();
    let failed: Vec<&Value> = json["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["first_attempt"]["success"] != true)
        .collect();
    assert!(
        ok >= 79,
        "{ok} of 80 held; first attempts missed: {failed:?}"
    );
    assert!(
        first >= 79,
        "{first} of 80 held at the first attempt; missed: {failed:?}"
    );
    assert_eq!(code, 0);
    let rows = json["table"].as_array().unwrap();
    assert_eq!(rows.len(), 8, "{json}");
    for row in rows {
        let trials = row["side"]["trials"].as_u64().unwrap()
            + row["top"]["trials"].as_u64().unwrap()
            + row["no_grasp"].as_u64().unwrap();
        assert_eq!(trials, 10, "{row}");
    }
}

#[test]
fn every_tree_passes_mantis_check() {
    let trees: Vec<PathBuf> = std::fs::read_dir(root().join("trees"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    assert!(trees.len() >= 5, "{trees:?}");
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .arg("check")
        .args(&trees)
        .arg(root().join("trees/lib/manipulation.xml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
