//! docs/architecture.md draws how the workspace crates depend on one another; this checks the
//! drawing against `cargo metadata` (normal dependencies, the edges `cargo tree -e normal`
//! shows) and the rules it states: `interfaces` at the bottom; `perception`, `planner` and
//! `sim` never on each other; the engine (`executive`) without the monitoring transports
//! (Foxglove, MCAP, ZeroMQ, MessagePack) and without a robot message in its source.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Crate name → its normal dependencies (every one, inside and outside the workspace), its
/// dev-dependencies, and the names of the workspace's crates.
struct Graph {
    dependencies: BTreeMap<String, BTreeSet<String>>,
    dev_dependencies: BTreeMap<String, BTreeSet<String>>,
    members: BTreeSet<String>,
}

impl Graph {
    fn from_cargo_metadata() -> Self {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
        let output = Command::new(cargo)
            .args([
                "metadata",
                "--format-version",
                "1",
                "--no-deps",
                "--offline",
            ])
            .current_dir(root())
            .output()
            .expect("cargo metadata runs");
        assert!(
            output.status.success(),
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        let metadata: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
        let mut dependencies = BTreeMap::new();
        let mut dev_dependencies = BTreeMap::new();
        for package in metadata["packages"].as_array().unwrap() {
            let of_kind = |kind: Option<&str>| -> BTreeSet<String> {
                package["dependencies"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter(|d| d["kind"].as_str() == kind)
                    .map(|d| d["name"].as_str().unwrap().to_owned())
                    .collect()
            };
            let name = package["name"].as_str().unwrap().to_owned();
            dependencies.insert(name.clone(), of_kind(None));
            dev_dependencies.insert(name, of_kind(Some("dev")));
        }
        let members = dependencies.keys().cloned().collect();
        Self {
            dependencies,
            dev_dependencies,
            members,
        }
    }

    /// `(crate, workspace crate it depends on)`.
    fn workspace_edges(&self) -> BTreeSet<(String, String)> {
        self.dependencies
            .iter()
            .flat_map(|(from, to)| {
                to.iter()
                    .filter(|t| self.members.contains(*t))
                    .map(move |t| (from.clone(), t.clone()))
            })
            .collect()
    }
}

/// The edges of the first `text` block after the line naming `cargo tree` in
/// docs/architecture.md: a line's crate depends on the crates indented below it.
fn documented_edges() -> BTreeSet<(String, String)> {
    let path = root().join("docs/architecture.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let after = doc
        .split_once("cargo tree -p mantis")
        .map(|(_, rest)| rest)
        .expect("docs/architecture.md names `cargo tree -p mantis` before its graph");
    let block = after
        .split_once("```text\n")
        .and_then(|(_, rest)| rest.split_once("```"))
        .map(|(block, _)| block)
        .expect("a ```text block after it");
    let mut edges = BTreeSet::new();
    let mut parents: Vec<String> = Vec::new();
    for line in block.lines().filter(|l| !l.trim().is_empty()) {
        // `├── ` and `└── ` mark a child, `│   ` and four spaces one more level.
        let name_at = line
            .find(|c: char| c.is_ascii_alphanumeric())
            .unwrap_or_else(|| panic!("no crate name in the graph line `{line}`"));
        let depth = line[..name_at].chars().count() / 4;
        let name = line[name_at..].trim().to_owned();
        parents.truncate(depth);
        if let Some(parent) = parents.last() {
            edges.insert((parent.clone(), name.clone()));
        }
        parents.push(name);
    }
    edges
}

fn describe(edges: &BTreeSet<(String, String)>) -> String {
    edges
        .iter()
        .map(|(a, b)| format!("{a} -> {b}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn the_documented_graph_is_the_real_one() {
    let graph = Graph::from_cargo_metadata();
    let real = graph.workspace_edges();
    let documented = documented_edges();
    let missing: BTreeSet<_> = real.difference(&documented).cloned().collect();
    let extra: BTreeSet<_> = documented.difference(&real).cloned().collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "docs/architecture.md's graph differs from cargo metadata: not drawn: [{}]; drawn but \
         not in any Cargo.toml: [{}]",
        describe(&missing),
        describe(&extra)
    );
    // The binary depends on every crate, so the two levels drawn show every edge.
    let mantis = &graph.dependencies["mantis"];
    for member in graph.members.iter().filter(|m| *m != "mantis") {
        assert!(
            mantis.contains(member),
            "mantis does not depend on `{member}`: the two-level graph misses its edges"
        );
    }
}

#[test]
fn interfaces_is_at_the_bottom_and_the_robot_parts_stand_alone() {
    let graph = Graph::from_cargo_metadata();
    let edges = graph.workspace_edges();
    let on_interfaces: Vec<_> = edges
        .iter()
        .filter(|(from, _)| from == "interfaces")
        .collect();
    assert!(
        on_interfaces.is_empty(),
        "interfaces depends on workspace crates: {on_interfaces:?}"
    );
    let parts = ["perception", "planner", "sim"];
    for a in parts {
        for b in parts {
            assert!(
                !edges.contains(&(a.to_owned(), b.to_owned())),
                "{a} depends on {b}: they meet only over Zenoh"
            );
        }
    }
}

/// Perception's tests render their scenes with the simulator's depth camera (a
/// dev-dependency): that is allowed only while the simulator needs neither perception nor
/// the planner.
#[test]
fn the_simulated_camera_of_the_tests_depends_on_neither_part_it_tests() {
    let graph = Graph::from_cargo_metadata();
    let sim_uses: BTreeSet<&String> = graph.dependencies["sim"]
        .iter()
        .chain(&graph.dev_dependencies["sim"])
        .collect();
    for part in ["perception", "planner"] {
        assert!(
            !sim_uses.contains(&part.to_owned()),
            "sim depends on {part}, whose tests use sim's camera"
        );
    }
    assert!(
        graph.dev_dependencies["perception"].contains("sim"),
        "perception's tests render with sim::DepthCamera (docs/architecture.md)"
    );
}

#[test]
fn the_engine_knows_no_transport_and_no_robot_message() {
    let graph = Graph::from_cargo_metadata();
    let engine = &graph.dependencies["executive"];
    for transport in ["foxglove", "mcap", "zeromq", "rmp-serde"] {
        assert!(
            !engine.contains(transport),
            "executive depends on {transport}: monitoring transports belong to telemetry"
        );
    }
    let robot_messages = [
        "DepthFrame",
        "RobotState",
        "GraspPlan",
        "GraspRequest",
        "SceneObjects",
        "PerceivedObject",
        "CommandResult",
    ];
    let mut found = Vec::new();
    visit(&root().join("executive/src"), &mut |path, text| {
        for message in robot_messages {
            if text.contains(message) {
                found.push(format!("{} names {message}", path.display()));
            }
        }
    });
    assert!(
        found.is_empty(),
        "the engine names robot messages: {found:?}"
    );
}

fn visit(dir: &Path, f: &mut impl FnMut(&Path, &str)) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            visit(&path, f);
        } else if path.extension().is_some_and(|e| e == "rs") {
            f(&path, &std::fs::read_to_string(&path).unwrap());
        }
    }
}
