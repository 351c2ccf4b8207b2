//! Every query without arguments answers a plain Zenoh `get` with no payload, as `z_get` or
//! any client sends it: the robot state, the score sheet, the camera trigger and `cmd/stop` of
//! `mantis sim`, the tree structure and the run's state of `mantis exec`, asked from Python
//! (eclipse-zenoh). They answered "cannot decode 0 bytes as CBOR" before.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use child::{Mantis, free_port, python, root, tree};

#[test]
fn argument_less_queries_answer_a_get_without_payload_from_python() {
    let sim_at = format!("tcp/127.0.0.1:{}", free_port());
    let exec_at = format!("tcp/127.0.0.1:{}", free_port());
    let _sim = Mantis::start(&[
        "sim",
        "scenarios/pick_and_place.toml",
        "--robot",
        "bare",
        "--listen",
        &sim_at,
    ]);
    // Waits (serving its structure and state) until a monitor subscribes, which nobody does.
    let _exec = Mantis::start(&[
        "exec",
        &tree("long_run.xml"),
        "--robot",
        "bare",
        "--listen",
        &exec_at,
        "--wait-for-monitor",
        "120",
    ]);
    let expected: [(&str, &str); 6] = [
        ("robot/state/query", "torso_lift_m"),
        ("sim/score", "items"),
        ("robot/camera/trigger", "depth_mm_le"),
        ("robot/cmd/stop", "outcome"),
        ("executive/structure", "nodes"),
        ("executive/state", "next_sequence"),
    ];
    let keys: Vec<String> = expected
        .iter()
        .map(|(suffix, _)| format!("mantis/bare/{suffix}"))
        .collect();
    // The script bounds its own waits (20 s per key).
    let output = std::process::Command::new(python())
        .arg(root().join("tests/python/empty_gets.py"))
        .arg(format!("{sim_at},{exec_at}"))
        .args(&keys)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let answers: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    for ((suffix, field), key) in expected.iter().zip(&keys) {
        let fields = answers[key]["ok"]
            .as_array()
            .unwrap_or_else(|| panic!("`{key}` did not answer an empty get: {}", answers[key]));
        assert!(
            fields.iter().any(|f| f == field),
            "`{suffix}` answered without `{field}`: {fields:?}"
        );
    }
}
