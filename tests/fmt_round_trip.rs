//! `mantis fmt` over every tree file of the repository: the canonical XML loads to the same
//! trees (same nodes, paths, IDs and port attributes; same problems for the files that do not
//! load alone), formatting it again changes nothing, and its comments are all kept.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::path::{Path, PathBuf};

use child::{root, run_bounded, temp_path};
use executive::{Registry, TreeOptions};

/// Every `.xml` under trees/, tests/trees/ and examples/, relative to the root, sorted.
fn tree_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, found: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, found);
            } else if path.extension().is_some_and(|e| e == "xml") {
                found.push(path.strip_prefix(root()).unwrap().to_path_buf());
            }
        }
    }
    let mut found = Vec::new();
    for dir in ["trees", "tests/trees", "examples"] {
        walk(&root().join(dir), &mut found);
    }
    found.sort();
    found
}

fn registry() -> Registry {
    let mut registry = Registry::with_builtins();
    skills::register(&mut registry).unwrap();
    registry
}

/// What loading `path` gives: the nodes of its main tree, or its problems without positions
/// (the formatted file has its elements on other lines), and what checking every tree finds.
fn loaded(registry: &Registry, path: &Path) -> String {
    let options = TreeOptions::default();
    let main = match registry.load_file(path, &options) {
        Ok(tree) => format!("{:?}", tree.nodes()),
        Err(e) => e
            .diagnostics
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("\n"),
    };
    let all = match registry.check_file(path, &options) {
        Ok(s) => format!("{:?} {:?} {}", s.trees, s.main, s.nodes),
        Err(e) => format!("{} problems", e.diagnostics.len()),
    };
    format!("{main}\n{all}")
}

#[test]
fn formatted_trees_load_the_same_keep_comments_and_format_to_themselves() {
    let files = tree_files();
    assert!(files.len() >= 15, "{files:?}");
    // The formatted copies keep the relative paths, so includes find the formatted files.
    let mirror = temp_path("fmt-mirror");
    let _ = std::fs::remove_dir_all(&mirror);
    for file in &files {
        let text = std::fs::read_to_string(root().join(file)).unwrap();
        let formatted = executive::format_xml(&text, &file.display().to_string()).unwrap();
        assert_eq!(
            executive::format_xml(&formatted, "again").unwrap(),
            formatted,
            "{}: formatting is not idempotent",
            file.display()
        );
        assert_eq!(
            text.matches("<!--").count(),
            formatted.matches("<!--").count(),
            "{}: comments lost",
            file.display()
        );
        let copy = mirror.join(file);
        std::fs::create_dir_all(copy.parent().unwrap()).unwrap();
        std::fs::write(&copy, formatted).unwrap();
    }
    let registry = registry();
    let mut loads = 0;
    for file in &files {
        let original = loaded(&registry, &root().join(file));
        assert_eq!(
            loaded(&registry, &mirror.join(file)),
            original,
            "{}: the formatted file loads differently",
            file.display()
        );
        loads += usize::from(original.starts_with('['));
    }
    eprintln!(
        "{} files, {loads} load as a tree, all the same after mantis fmt",
        files.len()
    );
    assert!(loads >= 10);
    let _ = std::fs::remove_dir_all(&mirror);
}

#[test]
fn mantis_fmt_prints_checks_and_rewrites() {
    let messy = temp_path("fmt-messy.xml");
    std::fs::write(
        &messy,
        "<root BTCPP_format='4'><!-- keep me --><BehaviorTree ID='M'><AlwaysSuccess/></BehaviorTree></root>",
    )
    .unwrap();
    let path = messy.to_str().unwrap();
    let printed = run_bounded(&["fmt", path], std::time::Duration::from_secs(60));
    assert!(printed.status.success());
    let expected = "<root BTCPP_format=\"4\">\n  <!-- keep me -->\n  <BehaviorTree ID=\"M\">\n    <AlwaysSuccess/>\n  </BehaviorTree>\n</root>\n";
    assert_eq!(String::from_utf8_lossy(&printed.stdout), expected);
    let check = run_bounded(
        &["fmt", "--check", path],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(check.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&check.stdout).contains("not canonical"));
    let write = run_bounded(
        &["fmt", "--write", path],
        std::time::Duration::from_secs(60),
    );
    assert!(write.status.success());
    assert_eq!(std::fs::read_to_string(&messy).unwrap(), expected);
    let check = run_bounded(
        &["fmt", "--check", path],
        std::time::Duration::from_secs(60),
    );
    assert_eq!(check.status.code(), Some(0));
    std::fs::write(&messy, "<root>\n  <Sequence>\n</root>\n").unwrap();
    let broken = run_bounded(&["fmt", path], std::time::Duration::from_secs(60));
    assert_eq!(broken.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&broken.stderr);
    assert!(stderr.starts_with(&format!("{path}:3:")), "{stderr}");
    let _ = std::fs::remove_file(&messy);
}
