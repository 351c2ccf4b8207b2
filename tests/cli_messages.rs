//! What `mantis` says to a new user: each thing once, and where to go next.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn mantis(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// `mantis perceive missing.pcd` printed "No such file or directory (os error 2): No such
/// file or directory (os error 2)".
#[test]
fn a_missing_file_is_named_once_with_the_reason_once() {
    let out = mantis(&["perceive", "missing.pcd"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.matches("missing.pcd").count(), 1, "{stderr}");
    assert_eq!(stderr.matches("os error 2").count(), 1, "{stderr}");
}

/// `mantis run` without a scenario only said a required argument was missing.
#[test]
fn run_without_a_scenario_lists_the_scenarios() {
    let out = mantis(&["run"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let listed = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect::<Vec<_>>();
    assert!(listed.len() >= 2);
    for name in &listed {
        assert!(
            stderr.contains(&format!("scenarios/{name}")),
            "{name}: {stderr}"
        );
    }
    assert!(
        stderr.contains("Pick the red cup from the table and place it into the blue bowl."),
        "descriptions are listed: {stderr}"
    );
    // Other missing arguments keep clap's own message.
    let out = mantis(&["replay"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("<FILE>"));
}

/// `mantis exec` waits for the services its skills call, 10 s by default, and `--help` says so.
#[test]
fn exec_help_names_the_wait_for_services_and_its_default() {
    let out = mantis(&["exec", "--help"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    let at = stdout
        .find("--wait-for-services")
        .unwrap_or_else(|| panic!("no --wait-for-services in:\n{stdout}"));
    let rest = &stdout[at..];
    let entry = &rest[..rest.find("\n  -").unwrap_or(rest.len())];
    assert!(entry.contains("[default: 10]"), "{entry}");
}

/// `mantis sim` on a `[trials]` scenario failed with "cannot place `tea_box`": it placed every
/// trial's object at once. It serves one trial's world, chosen with `--trial`, and `mantis run
/// --trial` runs that one trial as a run of its own.
#[test]
fn a_trials_scenario_is_served_one_trial_at_a_time() {
    let dir = std::env::temp_dir().join(format!("mantis-trial-snapshot-{}", std::process::id()));
    let snapshot = dir.display().to_string();
    let table_two = "scenarios/grasp_robustness.toml";
    let out = mantis(&["sim", table_two, "--snapshot", &snapshot]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--trial N (1 to 80)"), "{stderr}");
    for bad in ["0", "81"] {
        let out = mantis(&["sim", table_two, "--trial", bad, "--snapshot", &snapshot]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("trials 1 to 80"), "{stderr}");
    }
    let out = mantis(&["run", "scenarios/pick_three_objects.toml", "--trial", "1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no [trials] table"), "{stderr}");
    // Trial 23: the banana (the third object) at 20°.
    let out = mantis(&["sim", table_two, "--trial", "23", "--snapshot", &snapshot]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("trial 23: banana at 20.0°, seed 4013 = 2011 (--seed) + 2002"),
        "{stderr}"
    );
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("ground_truth.json")).unwrap()).unwrap();
    let objects: Vec<&str> = truth["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "object")
        .map(|b| b["name"].as_str().unwrap())
        .collect();
    assert_eq!(objects, ["banana"], "{truth}");
    std::fs::remove_dir_all(&dir).unwrap();
}
