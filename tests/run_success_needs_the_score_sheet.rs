//! `mantis run` calls a run a success only when the score sheet says the task was achieved: a
//! tree that ends in SUCCESS without doing the task fails, with the items it missed as the
//! reason, and exits 1.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/collected.rs"]
mod collected;

use std::process::Command;

use collected::temp_dir;

const TREE: &str = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <AlwaysSuccess/>
  </BehaviorTree>
</root>
"#;

/// A cup on a table and one score item, `predicate`.
fn scenario(predicate: &str) -> String {
    format!(
        r#"[scenario]
name = "score_sheet"
tree = "tree.xml"
time_limit_s = 10
[sim]
camera = [160, 120]
[[room]]
name = "room"
min_m = [-1.5, -2.0]
max_m = [3.0, 2.0]
[[furniture]]
name = "table"
kind = "table"
center_m = [1.05, 0.0]
size_m = [0.7, 1.2]
height_m = 0.75
[[object]]
name = "cup"
shape = {{ cylinder = {{ radius_m = 0.035, height_m = 0.10 }} }}
mass_kg = 0.2
colour = [200, 30, 30]
on = "table"
placement = {{ fixed = {{ x_m = 0.9, y_m = 0.0 }} }}
[[score]]
task = "the cup"
points = 100
predicate = {predicate}
"#
    )
}

fn run(predicate: &str, name: &str) -> (i32, serde_json::Value) {
    let dir = temp_dir(name);
    std::fs::write(dir.join("tree.xml"), TREE).unwrap();
    let path = dir.join("scenario.toml");
    std::fs::write(&path, scenario(predicate)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .arg("run")
        .arg(&path)
        .arg("--json")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let json = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "not JSON ({e}): {stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    let _ = std::fs::remove_dir_all(&dir);
    (out.status.code().unwrap_or(-1), json)
}

#[test]
fn a_tree_success_that_leaves_the_task_undone_is_a_failure() {
    let (code, json) = run(r#"{ held_by_robot = { object = "cup" } }"#, "score-undone");
    assert_eq!(json["success"], false, "{json}");
    assert_eq!(code, 1, "{json}");
    let reason = json["reason"].as_str().unwrap_or_default();
    assert!(
        reason.contains("the tree succeeded but the score sheet does not give the cup"),
        "{json}"
    );
    // The same tree with an item the world already satisfies succeeds.
    let (code, json) = run(
        r#"{ on_surface = { object = "cup", surface = "table" } }"#,
        "score-done",
    );
    assert_eq!(
        (code, &json["success"]),
        (0, &serde_json::json!(true)),
        "{json}"
    );
    assert!(json["reason"].is_null(), "{json}");
}
