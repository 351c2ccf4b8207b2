//! `mantis check --xsd` against an independent validator (Python's `xmlschema`, XSD 1.0):
//! the schema is valid XSD; every tree file of the repository that `mantis check` accepts is
//! valid against it (the remote leaf example with the Python skill's model from a file); the
//! files of tests/trees/xsd_refuses/ (an unknown port, a missing required port, a decorator
//! with two children, an unknown node), which `mantis check` refuses, are invalid against it.
//! Needs the Python venv of .ci/run (or MANTIS_PYTHON).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use child::{python, root, run_bounded, temp_path};

const LIMIT: Duration = Duration::from_secs(60);

fn xml_files(dir: &Path, found: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            xml_files(&path, found);
        } else if path.extension().is_some_and(|e| e == "xml") {
            found.push(path.strip_prefix(root()).unwrap().display().to_string());
        }
    }
}

/// `validate_xsd.py` over `files`: `(file, verdict line)`.
fn validate(schema: &Path, files: &[String]) -> Vec<(String, String)> {
    let out = Command::new(python())
        .arg(root().join("tests/python/validate_xsd.py"))
        .arg(schema)
        .args(files)
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    files
        .iter()
        .map(|f| {
            let line = stdout
                .lines()
                .find(|l| {
                    l.strip_prefix("valid ") == Some(f) || l.starts_with(&format!("invalid {f}:"))
                })
                .unwrap_or_else(|| panic!("no verdict for {f}:\n{stdout}"));
            (f.clone(), line.to_string())
        })
        .collect()
}

#[test]
fn the_xsd_accepts_what_check_accepts_and_refuses_structural_errors() {
    let models = temp_path("xsd-countdown-model.json");
    let printed = Command::new(python())
        .arg(root().join("examples/python_skill/skill.py"))
        .arg("--print-model")
        .output()
        .unwrap();
    assert!(printed.status.success());
    std::fs::write(&models, &printed.stdout).unwrap();
    let models = models.to_str().unwrap().to_string();

    let xsd = run_bounded(&["check", "--xsd", "--remote-models", &models], LIMIT);
    assert!(
        xsd.status.success(),
        "{}",
        String::from_utf8_lossy(&xsd.stderr)
    );
    let schema = temp_path("mantis-trees.xsd");
    std::fs::write(&schema, &xsd.stdout).unwrap();
    let text = String::from_utf8_lossy(&xsd.stdout);
    assert!(
        text.contains("<xs:element name=\"Countdown\">"),
        "the remote model is in it"
    );
    assert!(
        text.contains("<xs:element name=\"ExecuteGrasp\">"),
        "the skills are in it"
    );

    let mut files = Vec::new();
    for dir in ["trees", "tests/trees", "examples"] {
        xml_files(&root().join(dir), &mut files);
    }
    files.sort();
    let mut accepted = Vec::new();
    let mut refused_by_check = Vec::new();
    for f in &files {
        let out = run_bounded(&["check", f, "--remote-models", &models], LIMIT);
        match out.status.code() {
            Some(0) => accepted.push(f.clone()),
            _ => refused_by_check.push(f.clone()),
        }
    }
    assert!(accepted.len() >= 12, "{accepted:?}");
    for (file, verdict) in validate(&schema, &accepted) {
        assert!(
            verdict.starts_with("valid "),
            "{file}: check accepts it, the XSD does not: {verdict}"
        );
    }
    let refused: Vec<String> = files
        .iter()
        .filter(|f| f.starts_with("tests/trees/xsd_refuses/"))
        .cloned()
        .collect();
    assert_eq!(refused.len(), 4);
    for (file, verdict) in validate(&schema, &refused) {
        assert!(
            refused_by_check.contains(&file),
            "{file}: mantis check accepts it"
        );
        assert!(verdict.starts_with("invalid "), "{file}: {verdict}");
        eprintln!("{verdict}");
    }
    eprintln!(
        "{} files mantis check accepts are valid against the XSD; {} it refuses",
        accepted.len(),
        refused_by_check.len()
    );
}
