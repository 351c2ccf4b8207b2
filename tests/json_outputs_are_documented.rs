//! Every field that `perceive --json`, `run --json`, `trials --json` and `driver-check --json` print is
//! described in docs/json-outputs.md (exec's are checked in cli_check_exec.rs): the commands'
//! real outputs are walked key by key, so a new field without a description fails here.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn mantis(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "mantis {args:?}: {e}\n{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// The part of docs/json-outputs.md under the heading that starts with `heading`.
fn section(heading: &str) -> String {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/json-outputs.md"))
        .unwrap();
    let start = doc
        .find(heading)
        .unwrap_or_else(|| panic!("no `{heading}` in docs/json-outputs.md"));
    let rest = &doc[start + heading.len()..];
    rest[..rest.find("\n## ").unwrap_or(rest.len())].to_owned()
}

/// True when `word` stands in `text` as a whole word.
fn has_word(text: &str, word: &str) -> bool {
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    text.match_indices(word).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + word.len()..].chars().next();
        !before.is_some_and(is_word) && !after.is_some_and(is_word)
    })
}

/// Every key at any depth of `value` (objects inside arrays included), with its path.
fn keys(value: &serde_json::Value, path: &str, out: &mut Vec<(String, String)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let at = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                out.push((k.clone(), at.clone()));
                // `rejected` maps reasons to counts: its keys are data, not fields.
                if k != "rejected" {
                    keys(v, &at, out);
                }
            }
        }
        serde_json::Value::Array(items) => {
            for item in items {
                keys(item, &format!("{path}[]"), out);
            }
        }
        _ => {}
    }
}

fn assert_documented(value: &serde_json::Value, heading: &str) {
    let text = section(heading);
    let mut found = Vec::new();
    keys(value, "", &mut found);
    assert!(found.len() > 5, "{value}");
    let missing: Vec<String> = found
        .into_iter()
        .filter(|(key, _)| !has_word(&text, key))
        .map(|(_, path)| path)
        .collect();
    assert!(
        missing.is_empty(),
        "docs/json-outputs.md, {heading}, does not describe {missing:?}"
    );
}

#[test]
fn perceive_json_fields_are_documented() {
    let cloud = "testdata/pcl/milk_cartoon_all_small_clorox.pcd";
    let value = mantis(&["perceive", cloud, "--json", "--grasps", "--candidates"]);
    assert!(value["grasps"].as_array().is_some_and(|g| !g.is_empty()));
    assert_documented(&value, "## `mantis perceive FILE --json`");
}

#[test]
fn run_json_fields_are_documented() {
    let value = mantis(&["run", "scenarios/pick_and_place.toml", "--json"]);
    assert_eq!(value["success"], true, "{value}");
    assert_documented(&value, "## `mantis run SCENARIO --json`");
}

#[test]
fn trials_json_fields_are_documented() {
    // Seeds 2..3 of pick_three_objects: enough for every field, grasps and a failure or not.
    let value = mantis(&[
        "trials",
        "scenarios/pick_three_objects.toml",
        "--seeds",
        "2..3",
        "--jobs",
        "2",
        "--json",
    ]);
    assert_eq!(value["runs"], 2, "{value}");
    assert!(
        value["grasps"]["objects"].as_u64().is_some_and(|n| n > 0),
        "{value}"
    );
    assert_documented(&value, "## `mantis trials SCENARIO --seeds A..B --json`");
}

#[test]
fn driver_check_json_fields_are_documented() {
    // Without a driver every clause fails at once (after the short wait): the fields are the same.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let value = mantis(&[
        "driver-check",
        "--listen",
        &format!("tcp/127.0.0.1:{port}"),
        "--robot",
        "nobody",
        "--wait-for-driver",
        "1",
        "--json",
    ]);
    assert_eq!(value["failed"], 18, "{value}");
    assert_documented(&value, "## `mantis driver-check --json`");
}
