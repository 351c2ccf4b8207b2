//! `mantis run` under signals and bad flags: SIGINT or SIGTERM halts the tree,
//! finishes the recording and prints the score sheet as it stands; `--speed` out of range is
//! refused with the range; `--robot` renames the robot the run uses, and without it `run` and
//! `sim` use the scenario's robot.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/collected.rs"]
mod collected;

use std::path::Path;
use std::time::Duration;

use collected::{Mantis, root, temp_dir};

/// A scenario like `pick_and_place` whose tree only sleeps (a long task, at wall speed).
fn sleeping_scenario(dir: &Path) -> String {
    let tree = dir.join("sleep.xml");
    std::fs::write(
        &tree,
        r#"<root BTCPP_format="4"><BehaviorTree ID="Nap"><Sleep msec="600000"/></BehaviorTree></root>"#,
    )
    .unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/pick_and_place.toml")).unwrap();
    let original_tree = text
        .lines()
        .find(|l| l.starts_with("tree = "))
        .unwrap()
        .to_owned();
    let scenario = dir.join("sleeping.toml");
    std::fs::write(
        &scenario,
        text.replace(
            &original_tree,
            &format!("tree = {:?}", tree.display().to_string()),
        )
        .replace("time_limit_s = 120", "time_limit_s = 900"),
    )
    .unwrap();
    scenario.display().to_string()
}

/// Regression: `mantis run` had no SIGINT handler: Ctrl-C lost the score and cut the MCAP
/// short ("outcome: none recorded; file ends early").
#[test]
fn a_signal_halts_the_run_and_keeps_its_score_and_recording() {
    for signal in ["INT", "TERM"] {
        let dir = temp_dir(&format!("run-{signal}"));
        let scenario = sleeping_scenario(&dir);
        let record = dir.join("run.mcap").display().to_string();
        let mut run = Mantis::start(&["run", &scenario, "--record", &record])
            .ready("recording", Duration::from_secs(30));
        // The tree is running once the recorder saw it; give the sleeper a moment.
        std::thread::sleep(Duration::from_millis(700));
        run.signal(signal);
        let status = run.wait(Duration::from_secs(30));
        let (stdout, stderr) = (run.stdout(), run.stderr());
        assert_eq!(
            status.code(),
            Some(1),
            "stdout:\n{stdout}\nstderr:\n{stderr}"
        );
        assert!(
            stdout.contains(&format!("reason: interrupted by SIG{signal}")),
            "{stdout}"
        );
        assert!(
            stdout.contains("score sheet") && stdout.contains("total"),
            "{stdout}"
        );
        let mut replay = Mantis::start(&["replay", &record]);
        assert_eq!(replay.wait(Duration::from_secs(30)).code(), Some(0));
        let timeline = replay.stdout();
        assert!(timeline.contains("outcome: FAILURE"), "{timeline}");
        assert!(!timeline.contains("ends early"), "{timeline}");
    }
}

/// Regression: `--speed 1e308` passed and panicked in `Duration::from_secs_f64`; speeds
/// above the maximum passed and failed "time limit passed" at once.
#[test]
fn speeds_out_of_range_are_refused_with_the_range() {
    for speed in ["1e308", "inf", "-1", "1000", "NaN"] {
        let flag = format!("--speed={speed}");
        let mut run = Mantis::start(&["run", "scenarios/pick_and_place.toml", &flag]);
        let status = run.wait(Duration::from_secs(30));
        let stderr = run.stderr();
        assert_eq!(status.code(), Some(2), "{speed}: {stderr}");
        assert!(
            stderr.contains("valid: a number from 0 to 10"),
            "{speed}: {stderr}"
        );
    }
}

/// Regression: `mantis run --robot X` was accepted and ignored.
#[test]
fn the_robot_flag_names_the_robot_of_the_run() {
    let dir = temp_dir("run-robot");
    let record = dir.join("renamed.mcap");
    let mut run = Mantis::start(&[
        "run",
        "scenarios/pick_and_place.toml",
        "--robot",
        "tester",
        "--record",
        &record.display().to_string(),
    ]);
    let status = run.wait(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{}\n{}", run.stdout(), run.stderr());
    let bytes = std::fs::read(&record).unwrap();
    let has = |needle: &[u8]| bytes.windows(needle.len()).any(|w| w == needle);
    assert!(has(b"mantis/tester/robot/state"));
    assert!(!has(b"mantis/cosero/"));
    let mut bad = Mantis::start(&["run", "scenarios/pick_and_place.toml", "--robot", "a/b"]);
    assert_eq!(
        bad.wait(Duration::from_secs(30)).code(),
        Some(2),
        "{}",
        bad.stderr()
    );
}

/// Regression: `mantis sim` served under `cosero` whatever robot the scenario named; without
/// `--robot` it serves under the scenario's robot, as `run` does.
#[test]
fn sim_serves_under_the_scenario_robot_without_the_robot_flag() {
    let dir = temp_dir("sim-robot");
    let text = std::fs::read_to_string(root().join("scenarios/pick_and_place.toml")).unwrap();
    let tree = root().join("scenarios/../trees/pick_and_place.xml");
    let scenario = dir.join("renamed.toml");
    std::fs::write(
        &scenario,
        text.replace(
            r#"tree = "../trees/pick_and_place.xml""#,
            &format!("tree = {:?}", tree.display().to_string()),
        )
        .replace(r#"robot = "cosero""#, r#"robot = "tiago""#),
    )
    .unwrap();
    let mut sim = Mantis::start(&["sim", &scenario.display().to_string()])
        .ready("mantis sim: serving", Duration::from_secs(60));
    let stderr = sim.stderr();
    sim.signal("INT");
    sim.wait(Duration::from_secs(30));
    assert!(stderr.contains("on mantis/tiago/robot/"), "{stderr}");
}
