//! End-to-end tests of `mantis check` and `mantis exec`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mantis(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .output()
        .expect("run mantis")
}

fn tree(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/trees")
        .join(name)
        .display()
        .to_string()
}

fn executive_tree(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("executive/tests/trees")
        .join(name)
        .display()
        .to_string()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn temp_file(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("mantis-cli-{}-{name}", std::process::id()))
}

#[test]
fn check_accepts_a_valid_tree_with_a_summary() {
    let out = mantis(&["check", &tree("count_to_three.xml")]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("ok: 1 tree(s) [Count], main tree Count with 8 nodes"),
        "{}",
        stdout(&out)
    );
}

/// A tree named by two scenarios, and on the command line, is checked (and printed) once.
#[test]
fn check_checks_a_shared_tree_once() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("scenarios/breakfast.toml").display().to_string();
    let shared = root.join("trees/breakfast.xml").display().to_string();
    let out = mantis(&["check", &scenario, &scenario, &shared]);
    let text = stdout(&out);
    assert!(out.status.success(), "{text}");
    assert_eq!(text.matches("breakfast.xml: ok:").count(), 1, "{text}");
    assert_eq!(text.matches("scenario ok").count(), 2, "{text}");
}

/// `mantis check SCENARIO.toml` said "not well-formed XML" of the TOML: it checks the scenario,
/// then its tree; a bad scenario is a problem named at its line, and its tree is not read.
#[test]
fn check_takes_a_scenario_for_its_tree() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("scenarios/breakfast.toml").display().to_string();
    let out = mantis(&["check", &scenario]);
    let text = stdout(&out);
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("breakfast.toml: scenario ok (its world builds): tree"),
        "{text}"
    );
    assert!(text.contains("breakfast.xml: ok:"), "{text}");
    let good = std::fs::read_to_string(root.join("scenarios/breakfast.toml")).unwrap();
    let bad = good.replacen("time_limit_s = ", "time_limit_s = -", 1);
    assert_ne!(good, bad);
    let path = temp_file("bad_scenario.toml");
    std::fs::write(&path, bad).unwrap();
    let out = mantis(&["check", &path.display().to_string()]);
    let text = stdout(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("time_limit_s"), "{text}");
    assert!(text.contains("the scenario is invalid"), "{text}");
    assert!(!text.contains("not well-formed"), "{text}");
    std::fs::remove_file(&path).unwrap();
    // A scenario whose world cannot be built (two objects in one spot) is a problem too, in a
    // file named in capitals.
    let table = std::fs::read_to_string(root.join("scenarios/pick_and_place.toml"))
        .unwrap()
        .replace(
            "tree = \"../trees/",
            &format!("tree = \"{}/trees/", root.display()),
        );
    let crowded = format!(
        "{table}\n[[object]]\nname = \"twin\"\nlabel = \"box\"\nshape = {{ box = {{ size_m = [0.4, 0.4, 0.1] }} }}\nmass_kg = 0.1\ncolour = [1, 2, 3]\non = \"table\"\nplacement = {{ fixed = {{ x_m = 1.05, y_m = 0.0 }} }}\n"
    );
    let path = temp_file("crowded.TOML");
    std::fs::write(&path, crowded).unwrap();
    let out = mantis(&["check", &path.display().to_string()]);
    let text = stdout(&out);
    std::fs::remove_file(&path).unwrap();
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("twin"), "{text}");
    assert!(text.contains("the scenario is invalid"), "{text}");
}

#[test]
fn check_prints_every_problem_and_exits_1() {
    let file = executive_tree("broken.xml");
    let out = mantis(&["check", &file, &tree("count_to_three.xml")]);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert!(
        text.contains(&format!(
            "{file}:3:5: unknown node `Sequense`; did you mean `Sequence`?"
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!(
            "{file}:11:7: `Repeat` is missing its required port `num_cycles`"
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!("{file}:5:9: unknown node `Work`")),
        "{text}"
    );
    assert!(text.contains("broken.xml: 12 problem(s)"), "{text}");
    assert!(
        text.contains("count_to_three.xml: ok"),
        "the valid file is still checked: {text}"
    );
}

#[test]
fn check_models_prints_groot2_tree_nodes_model() {
    let out = mantis(&["check", "--models", "--with-builtins"]);
    assert_eq!(out.status.code(), Some(0));
    let text = stdout(&out);
    assert!(text.contains("<TreeNodesModel>"), "{text}");
    assert!(text.contains("<Decorator ID=\"Timeout\">"), "{text}");
    // Type names as BehaviorTree.CPP's `writeTreeNodesModelXML` writes them (demangled C++),
    // node descriptions as its metadata: what Groot2 imports.
    assert!(
        text.contains("<input_port name=\"msec\" type=\"unsigned long\">"),
        "{text}"
    );
    assert!(
        !text.contains("type=\"u64\"") && !text.contains("type=\"u32\""),
        "{text}"
    );
    assert!(!text.contains("<description>"), "{text}");
    assert!(text.contains("<MetadataFields>"), "{text}");
}

#[test]
fn exec_runs_a_tree_and_writes_the_blackboard() {
    let out_file = temp_file("bb.json");
    let out = mantis(&[
        "exec",
        &tree("count_to_three.xml"),
        "--blackboard-out",
        &out_file.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert!(stdout(&out).starts_with("SUCCESS\n"), "{}", stdout(&out));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    assert_eq!(
        json,
        serde_json::json!({"done": "true", "label": "count", "n": 3, "ratio": 0.25})
    );
    std::fs::remove_file(out_file).unwrap();
}

#[test]
fn exec_with_mock_rules_runs_a_tree_of_unregistered_skills() {
    let out_file = temp_file("mock.json");
    let out = mantis(&[
        "exec",
        &tree("fetch_with_skills.xml"),
        "--mock",
        &tree("fetch_rules.json"),
        "--blackboard-out",
        &out_file.display().to_string(),
        "--summary",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("side_grasp (GraspObject)"),
        "{}",
        stdout(&out)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    assert_eq!(
        json,
        serde_json::json!({"at_table": true, "fetched": "cup", "slipped": true})
    );
    std::fs::remove_file(out_file).unwrap();
}

#[test]
fn exec_exits_1_on_failure_with_the_reason() {
    let out = mantis(&[
        "exec",
        &tree("fetch_with_skills.xml"),
        "--mock",
        &tree("fetch_rules_fail.json"),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stdout(&out)
            .starts_with("FAILURE: top_grasp failed: substituted test node returned FAILURE"),
        "{}",
        stdout(&out)
    );
}

/// `mantis exec --json`: one JSON object with the fields docs/json-outputs.md lists, and
/// nothing else on stdout.
#[test]
fn exec_json_prints_the_outcome_as_one_object() {
    let out = mantis(&[
        "exec",
        &tree("fetch_with_skills.xml"),
        "--mock",
        &tree("fetch_rules_fail.json"),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert_eq!(text.lines().count(), 1, "{text}");
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["status"], "FAILURE", "{json}");
    assert!(
        json["reason"]
            .as_str()
            .unwrap()
            .starts_with("top_grasp failed"),
        "{json}"
    );
    assert!(json["ticks"].as_u64().unwrap() > 0, "{json}");
    assert!(json["elapsed_s"].as_f64().unwrap() >= 0.0, "{json}");
    assert!(
        json["tree"]
            .as_str()
            .unwrap()
            .ends_with("fetch_with_skills.xml")
    );
    assert_eq!(json["grasps"], serde_json::json!([]), "{json}");
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/json-outputs.md"))
            .unwrap();
    let section = &docs[docs.find("## `mantis exec TREE --json`").unwrap()..];
    for field in json.as_object().unwrap().keys() {
        assert!(
            section.contains(&format!("| `{field}` |")),
            "docs/json-outputs.md does not describe exec's `{field}`"
        );
    }
}

#[test]
fn exec_exits_2_on_a_load_error() {
    let out = mantis(&["exec", &tree("fetch_with_skills.xml")]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown node `GraspObject`"), "{err}");
    let bad_rules = temp_file("bad.json");
    std::fs::write(&bad_rules, "{\"SubstitutionRules\": 3}").unwrap();
    let out = mantis(&[
        "exec",
        &tree("count_to_three.xml"),
        "--mock",
        &bad_rules.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_file(bad_rules).unwrap();
}

#[test]
fn exec_starts_from_the_blackboard_given_by_file_and_set() {
    let input = temp_file("bb-in.json");
    std::fs::write(
        &input,
        r#"{"times": 10, "step": 0.5, "count": 1.0, "greeting": "hi"}"#,
    )
    .unwrap();
    let output = temp_file("bb-in-out.json");
    let out = mantis(&[
        "exec",
        &tree("repeat_from_the_blackboard.xml"),
        "--blackboard-in",
        &input.display().to_string(),
        "--set",
        "times=3",
        "--set",
        "object=cup",
        "--blackboard-out",
        &output.display().to_string(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        stdout(&out),
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&output).unwrap()).unwrap();
    // --set overrides the file: 3 repeats, not 10; numbers keep their JSON types
    assert_eq!(json["count"], serde_json::json!(2.5));
    assert_eq!(json["times"], serde_json::json!(3));
    assert_eq!(json["label"], serde_json::json!("hi cup"));
    std::fs::remove_file(output).unwrap();

    let out = mantis(&[
        "exec",
        &tree("repeat_from_the_blackboard.xml"),
        "--set",
        "tims=3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "--set tims=3: the tree uses no root blackboard entry `tims`; did you mean `times`?"
        ),
        "{err}"
    );
    std::fs::write(&input, "{\"times\": 3,\n \"step\": }").unwrap();
    let out = mantis(&[
        "exec",
        &tree("repeat_from_the_blackboard.xml"),
        "--blackboard-in",
        &input.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(":2:10: not JSON"), "{err}");
    std::fs::remove_file(input).unwrap();
}
