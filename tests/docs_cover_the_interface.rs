//! docs/ is the single place users read: every key expression of `interfaces::Keys` is in
//! docs/zenoh-keys.md, every message type of the robot interface (with its fields and, for
//! enums, its wire names) in docs/robot-interface.md, every clause `mantis driver-check`
//! checks is a numbered heading there, the documents link one another, and nothing in the
//! repository points users to a design document outside it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(relative: &str) -> String {
    std::fs::read_to_string(root().join(relative))
        .unwrap_or_else(|e| panic!("cannot read {relative}: {e}"))
}

/// `(method, key suffix)` for every `pub fn` of `Keys` that builds a key, the suffix with
/// `{arg}` written `<arg>` as the documents write it: the methods written in keys.rs, and
/// those the tables of topics.rs generate (`method => CONSTANT…= "suffix";`).
fn keys_methods() -> Vec<(String, String)> {
    let source = read("interfaces/src/keys.rs");
    let mut found = Vec::new();
    let mut method: Option<String> = None;
    for line in source.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("pub fn ") {
            let name = rest.split('(').next().unwrap().to_owned();
            method = rest.contains("-> String").then_some(name);
        } else if let (Some(name), Some(at)) = (&method, line.find("self.key(")) {
            let call = &line[at..];
            let start = call.find('"').unwrap() + 1;
            let end = start + call[start..].find('"').unwrap();
            let suffix = call[start..end].replace('{', "<").replace('}', ">");
            found.push((name.clone(), suffix));
            method = None;
        }
    }
    for line in read("interfaces/src/topics.rs").lines() {
        let line = line.trim();
        let Some((name, rest)) = line.split_once(" => ") else {
            continue;
        };
        let is_method = name.chars().all(|c| c.is_ascii_lowercase() || c == '_');
        if let (true, Some((_, quoted))) = (is_method, rest.split_once(" = \"")) {
            let suffix = quoted.trim_end_matches("\";");
            found.push((name.to_owned(), suffix.to_owned()));
        }
    }
    found
}

#[test]
fn every_key_of_keys_is_in_zenoh_keys_md() {
    let doc = read("docs/zenoh-keys.md");
    let methods = keys_methods();
    assert!(methods.len() >= 20, "parsed too few keys: {methods:?}");
    for (method, suffix) in &methods {
        assert!(
            doc.contains(&format!("`{method}")),
            "docs/zenoh-keys.md does not name `Keys::{method}`"
        );
        assert!(
            doc.contains(suffix.as_str()),
            "docs/zenoh-keys.md does not list `{suffix}` (Keys::{method})"
        );
    }
}

#[test]
fn every_robot_key_is_in_robot_interface_md() {
    let doc = read("docs/robot-interface.md");
    for (method, suffix) in keys_methods() {
        let robot_side = suffix.starts_with("robot/")
            || method == "executive_alive"
            || method == "executive_heartbeat";
        if robot_side && !suffix.ends_with("**") {
            assert!(
                doc.contains(&suffix),
                "docs/robot-interface.md does not list `{suffix}` (Keys::{method})"
            );
        }
    }
}

/// A public type of a source file: its name, its public fields, its variants in snake_case.
#[derive(Debug, Default)]
struct Item {
    name: String,
    fields: Vec<String>,
    variants: Vec<String>,
}

fn snake_case(camel: &str) -> String {
    let mut out = String::new();
    for (i, c) in camel.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// The `pub struct`s and `pub enum`s of a file, read line by line (rustfmt's layout).
fn items(relative: &str, only: Option<&[&str]>) -> Vec<Item> {
    let source = read(relative);
    let mut items = Vec::new();
    let mut current: Option<(Item, bool)> = None;
    for line in source.lines() {
        if line.starts_with("#[cfg(test)]") {
            break;
        }
        let declared = line
            .strip_prefix("pub struct ")
            .map(|r| (r, false))
            .or_else(|| line.strip_prefix("pub enum ").map(|r| (r, true)));
        if let Some((rest, is_enum)) = declared {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let item = Item {
                name,
                ..Item::default()
            };
            if rest.trim_end().ends_with('{') {
                current = Some((item, is_enum));
            } else {
                items.push(item);
            }
            continue;
        }
        if line.starts_with('}') {
            if let Some((item, _)) = current.take() {
                items.push(item);
            }
            continue;
        }
        let Some((item, is_enum)) = current.as_mut() else {
            continue;
        };
        if let Some(rest) = line.strip_prefix("    pub ") {
            if let Some((field, _)) = rest.split_once(':') {
                item.fields.push(field.to_owned());
            }
        } else if *is_enum
            && let Some(rest) = line.strip_prefix("    ")
            && rest.starts_with(|c: char| c.is_ascii_uppercase())
        {
            let variant: String = rest.chars().take_while(|c| c.is_alphanumeric()).collect();
            item.variants.push(snake_case(&variant));
        } else if let Some(rest) = line.strip_prefix("        pub ")
            && let Some((field, _)) = rest.split_once(':')
        {
            item.fields.push(field.to_owned());
        }
    }
    items
        .into_iter()
        .filter(|i| only.is_none_or(|names| names.contains(&i.name.as_str())))
        .collect()
}

fn mentioned(doc: &str, word: &str) -> bool {
    doc.contains(&format!("`{word}`"))
        || doc.contains(&format!("\"{word}\""))
        || doc.contains(&format!("`{word}:"))
}

#[test]
fn every_robot_message_type_field_and_wire_name_is_in_robot_interface_md() {
    let doc = read("docs/robot-interface.md");
    let mut all = items("interfaces/src/robot.rs", None);
    all.extend(items(
        "interfaces/src/geometry.rs",
        Some(&["Pose", "Pose2"]),
    ));
    all.extend(items(
        "interfaces/src/camera.rs",
        Some(&["DepthFrame", "Intrinsics"]),
    ));
    all.extend(items("interfaces/src/robot_model.rs", Some(&["Arm"])));
    if root().join("interfaces/src/watchdog.rs").exists() {
        all.extend(items("interfaces/src/watchdog.rs", None));
    }
    let names: Vec<&str> = all.iter().map(|i| i.name.as_str()).collect();
    for expected in [
        "RobotState",
        "ArmCommand",
        "CommandOutcome",
        "CommandResult",
    ] {
        assert!(names.contains(&expected), "parsed {names:?}");
    }
    let mut missing = Vec::new();
    for item in &all {
        if !mentioned(&doc, &item.name) {
            missing.push(format!("type `{}`", item.name));
        }
        for f in &item.fields {
            if !mentioned(&doc, f) && !doc.contains(&format!("\"{f}\"")) {
                missing.push(format!("field `{}.{f}`", item.name));
            }
        }
        for v in &item.variants {
            if !mentioned(&doc, v) {
                missing.push(format!("wire name `{}::{v}`", item.name));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/robot-interface.md does not describe: {}",
        missing.join(", ")
    );
}

#[test]
fn every_driver_check_clause_is_a_numbered_heading_of_robot_interface_md() {
    let doc = read("docs/robot-interface.md");
    let out = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["driver-check", "--list"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let listed = String::from_utf8(out.stdout).unwrap();
    let clauses: Vec<&str> = listed.lines().collect();
    assert!(clauses.len() >= 10, "{listed}");
    for clause in clauses {
        assert!(
            doc.contains(&format!("\n### {clause}\n")),
            "docs/robot-interface.md has no heading `### {clause}`"
        );
    }
}

#[test]
fn the_documents_link_one_another_and_the_links_resolve() {
    let index = read("docs/README.md");
    for doc in [
        "architecture.md",
        "robot-interface.md",
        "robot-motion.md",
        "zenoh-keys.md",
        "json-outputs.md",
        "eval-seg.md",
    ] {
        assert!(
            index.contains(&format!("]({doc})")),
            "docs/README.md does not link {doc}"
        );
    }
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "md") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for link in text.split("](").skip(1) {
            let target = link.split(')').next().unwrap().split('#').next().unwrap();
            if target.is_empty() || target.contains("://") {
                continue;
            }
            let resolved = path.parent().unwrap().join(target);
            assert!(
                resolved.exists(),
                "{}: the link to {target} does not resolve",
                path.display()
            );
        }
    }
}

/// Every text file of the repository outside `target/` and `.git/`.
fn repository_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if !name.starts_with('.') && name != "target" {
                repository_files(&path, out);
            }
        } else if ["rs", "md", "toml", "xml", "py", "json5", "json"]
            .iter()
            .any(|e| name.ends_with(&format!(".{e}")))
            || name == "run"
        {
            out.push(path);
        }
    }
}

#[test]
fn nothing_cites_a_design_document_outside_the_repository() {
    let needle = concat!("DESIGN", ".md");
    let mut files = Vec::new();
    repository_files(&root(), &mut files);
    files.push(root().join(".ci/run"));
    let citing: Vec<String> = files
        .iter()
        .filter(|p| {
            std::fs::read_to_string(p)
                .map(|t| t.contains(needle))
                .unwrap_or(false)
        })
        .map(|p| p.strip_prefix(root()).unwrap().display().to_string())
        .collect();
    assert!(citing.is_empty(), "{needle} is cited in {citing:?}");
}

/// The message column of docs/zenoh-keys.md's row for `suffix`.
fn message_column<'a>(doc: &'a str, suffix: &str) -> Option<&'a str> {
    doc.lines()
        .find(|l| l.starts_with(&format!("| `{suffix}` |")))
        .and_then(|l| l.trim_end_matches('|').rsplit('|').next())
}

#[test]
fn zenoh_keys_md_names_the_types_of_the_topic_table() {
    let doc = read("docs/zenoh-keys.md");
    for (suffix, message) in interfaces::topics::PUBLISHED {
        let column = message_column(&doc, suffix)
            .unwrap_or_else(|| panic!("docs/zenoh-keys.md has no row for `{suffix}`"));
        assert!(
            column.contains(&format!("`{message}`")),
            "docs/zenoh-keys.md: `{suffix}` carries `{message}` (interfaces::topics), the row says {column}"
        );
    }
    let commands = interfaces::topics::COMMANDS
        .iter()
        .map(|(suffix, command)| (*suffix, *command, "CommandResult"));
    for (suffix, request, reply) in interfaces::topics::SERVICES.iter().copied().chain(commands) {
        let column = message_column(&doc, suffix)
            .unwrap_or_else(|| panic!("docs/zenoh-keys.md has no row for `{suffix}`"));
        let (asked, answered) = column.split_once('→').unwrap_or_else(|| {
            panic!("docs/zenoh-keys.md: the row of `{suffix}` has no `request → reply`: {column}")
        });
        let request_named = if request == "()" {
            asked.contains("empty")
        } else {
            asked.contains(&format!("`{request}`"))
        };
        assert!(
            request_named && answered.contains(&format!("`{reply}`")),
            "docs/zenoh-keys.md: `{suffix}` takes `{request}` and answers `{reply}` \
             (interfaces::topics), the row says {column}"
        );
    }
}
