//! The Python remote leaf (examples/python_skill/skill.py, eclipse-zenoh and cbor2, no mantis
//! code) in trees run by `mantis exec`: a tree that mixes built-ins, a Rust skill (on the
//! Python example driver) and the Python `Countdown` succeeds with its outputs on the
//! blackboard; halting the tree (SIGTERM) halts the Python leaf, which reports the cancel;
//! killing the Python process fails the leaf with a reason naming the process within the
//! model's timeout; a process that answers with malformed replies fails the leaf with a clear
//! reason and `mantis exec` ends normally. `mantis check` validates against the announced
//! models and against a models file. Needs the Python venv of .ci/run (or MANTIS_PYTHON).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::Command;
use std::time::{Duration, Instant};

use child::{Mantis, PythonProcess, python, root, run_bounded, temp_path, tree};

/// Longest a command may take.
const LIMIT: Duration = Duration::from_secs(120);
/// The reply timeout the Python skill announces here, seconds.
const TIMEOUT_S: &str = "2";

/// The Countdown skill, announcing `TIMEOUT_S`, once it serves.
fn skill(robot: &str, extra: &[&str]) -> PythonProcess {
    let mut args = vec!["--timeout-s", TIMEOUT_S];
    args.extend_from_slice(extra);
    let mut skill = PythonProcess::start("examples/python_skill/skill.py", robot, &args);
    skill.wait_for(LIMIT, |l| l.starts_with("python skill: serving"));
    skill
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn a_tree_of_built_ins_a_rust_skill_and_the_python_leaf_succeeds() {
    let driver = PythonProcess::start(
        "examples/python_driver/driver.py",
        "pyskill",
        &["--watchdog-ms", "500"],
    );
    let mut skill = skill("pyskill", &[]);
    let board = temp_path("python-skill-board.json");
    let out = run_bounded(
        &[
            "exec",
            "examples/python_skill/settle_while_lifting.xml",
            "--connect",
            &driver.endpoint,
            "--connect",
            &skill.endpoint,
            "--robot",
            "pyskill",
            "--blackboard-out",
            board.to_str().unwrap(),
        ],
        LIMIT,
    );
    let stdout = text(&out.stdout);
    let stderr = text(&out.stderr);
    assert!(
        out.status.success() && stdout.starts_with("SUCCESS"),
        "{stdout}\n{stderr}"
    );
    assert!(
        stderr.contains("remote leaves: Countdown (python_skill/skill.py pid "),
        "{stderr}"
    );
    let board: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&board).unwrap()).unwrap();
    let said = board["said"].as_str().unwrap();
    assert!(said.starts_with("settle: waited 0.6"), "{board}");
    assert_eq!(board["left_s"], 0.0, "{board}");
    // Both runs of the leaf (the settle and the short pause) started and finished.
    skill.wait_for(LIMIT, |l| {
        l.starts_with("finished run") && l.ends_with(" of pause")
    });
    assert_eq!(
        skill
            .seen
            .iter()
            .filter(|l| l.starts_with("started run"))
            .count(),
        2,
        "{:?}",
        skill.seen
    );
}

/// Runs the long countdown tree on the skill (started with `extra`) and, once the skill has
/// started the run, halts the tree with SIGTERM: the skill, `mantis exec`, and the run's id.
fn start_then_halt(robot: &str, extra: &[&str]) -> (PythonProcess, Mantis, String) {
    let mut skill = skill(robot, extra);
    let exec = Mantis::start(&[
        "exec",
        &tree("countdown_long.xml"),
        "--connect",
        &skill.endpoint,
        "--robot",
        robot,
    ]);
    let started = skill.wait_for(LIMIT, |l| l.starts_with("started run"));
    let run = started.split_whitespace().nth(2).unwrap().to_string();
    exec.terminate();
    (skill, exec, run)
}

#[test]
fn halting_the_tree_halts_the_python_leaf_which_sees_the_cancel() {
    let (mut skill, mut exec, run) = start_then_halt("pyhalt", &[]);
    let cancelled = skill.wait_for(LIMIT, |l| l.starts_with("cancelled run"));
    assert!(
        cancelled.starts_with(&format!("cancelled run {run} of long wait with ")),
        "{cancelled}"
    );
    assert_eq!(exec.finish(LIMIT), Some(1), "{:?}", exec.seen);
    assert!(
        exec.has_seen(|l| l.starts_with("FAILURE: stopped before the tree completed")),
        "{:?}",
        exec.seen
    );
    eprintln!("{cancelled}");
}

#[test]
fn a_halt_goes_out_only_after_the_reply_to_the_tick_it_cancels() {
    // Tick 0's reply comes a second late (the run has started); the tree is halted at once.
    let (mut skill, mut exec, run) = start_then_halt("pyorder", &["--slow-first-reply", "1"]);
    let line = skill.wait_for(LIMIT, |l| {
        l.starts_with("cancelled run") || l.starts_with("halt of run")
    });
    assert!(
        line.starts_with(&format!("cancelled run {run} of long wait with ")),
        "the halt overtook the tick: {line}; saw {:?}",
        skill.seen
    );
    assert_eq!(exec.finish(LIMIT), Some(1), "{:?}", exec.seen);
}

#[test]
fn killing_the_python_process_fails_the_leaf_naming_it_within_its_timeout() {
    let mut skill = skill("pykill", &[]);
    let pid = skill.child.id();
    let mut exec = Mantis::start(&[
        "exec",
        &tree("countdown_long.xml"),
        "--connect",
        &skill.endpoint,
        "--robot",
        "pykill",
    ]);
    skill.wait_for(LIMIT, |l| l.starts_with("started run"));
    let killed = Instant::now();
    skill.child.kill().unwrap();
    skill.child.wait().unwrap();
    let line = exec.wait_for(LIMIT, |l| l.starts_with("FAILURE"));
    let after = killed.elapsed();
    assert!(
        line.starts_with(&format!(
            "FAILURE: long wait failed: remote leaf `Countdown` of process `python_skill/skill.py pid {pid}`: "
        )),
        "{line}"
    );
    assert!(
        line.contains("the process is gone")
            || line.contains("the process is not running")
            || line.contains("no reply to tick"),
        "{line}"
    );
    // The bound is the leaf's behaviour (its reply timeout), not a speed claim: the slack is
    // for a loaded machine.
    assert!(
        after < Duration::from_secs(2) + Duration::from_secs(8),
        "failed {after:?} after the kill"
    );
    assert_eq!(exec.finish(LIMIT), Some(1), "{:?}", exec.seen);
    eprintln!("{line} ({after:?} after the kill)");
}

#[test]
fn a_malformed_reply_fails_the_leaf_clearly_and_exec_ends_normally() {
    let skill = skill("pybroken", &["--malformed-replies"]);
    let out = run_bounded(
        &[
            "exec",
            &tree("countdown_long.xml"),
            "--connect",
            &skill.endpoint,
            "--robot",
            "pybroken",
        ],
        LIMIT,
    );
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{stdout}\n{}",
        text(&out.stderr)
    );
    let line = stdout.lines().next().unwrap();
    assert!(
        line.starts_with("FAILURE: long wait failed: remote leaf `Countdown` of process `python_skill/skill.py pid ")
            && line.contains("malformed reply to tick 0")
            && line.contains("expected a CBOR map {v: 1, run, status, outputs, reason}"),
        "{line}"
    );
    eprintln!("{line}");
}

#[test]
fn check_validates_against_the_announced_models_and_a_models_file() {
    let skill = skill("pycheck", &[]);
    let check = |extra: &[&str]| {
        let mut args = vec![
            "check",
            "examples/python_skill/settle_while_lifting.xml",
            "tests/trees/countdown_bad_port.xml",
        ];
        args.extend_from_slice(extra);
        let out = run_bounded(&args, LIMIT);
        (out.status.code(), text(&out.stdout))
    };
    let (code, stdout) = check(&["--connect", &skill.endpoint, "--robot", "pycheck"]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("settle_while_lifting.xml: ok: 1 tree(s) [SettleWhileLifting]"),
        "{stdout}"
    );
    let bad = "tests/trees/countdown_bad_port.xml";
    assert!(
        stdout.contains(&format!(
            "{bad}:4:34: `Countdown` has no port `secs` (its ports: seconds, label, remaining_s, message)"
        )),
        "{stdout}"
    );
    assert!(
        stdout.contains(&format!(
            "{bad}:5:47: port `seconds` of `Countdown` (double): `soon` is not a number"
        )),
        "{stdout}"
    );

    // A tree with another mistake besides the remote leaf is checked with the announced model
    // (one discovery round), so the leaf is not called unknown.
    let beside = "tests/trees/countdown_beside_a_bad_sleep.xml";
    let out = run_bounded(
        &[
            "check",
            beside,
            "--connect",
            &skill.endpoint,
            "--robot",
            "pycheck",
        ],
        LIMIT,
    );
    let reported = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{reported}");
    assert!(
        reported.contains(&format!("{beside}:7:14: `Sleep` has no port `msecs`")),
        "{reported}"
    );
    assert!(!reported.contains("unknown node"), "{reported}");

    // The announced model is among the printed ones.
    let models_out = run_bounded(
        &[
            "check",
            "--models",
            "--connect",
            &skill.endpoint,
            "--robot",
            "pycheck",
        ],
        LIMIT,
    );
    let printed_models = text(&models_out.stdout);
    assert!(models_out.status.success(), "{printed_models}");
    assert!(
        printed_models.contains("<Action ID=\"Countdown\">")
            && printed_models
                .contains("<input_port name=\"seconds\" type=\"double\" default=\"1.0\">"),
        "{printed_models}"
    );

    // The same from the model printed to a file, without Zenoh.
    let models = temp_path("countdown-model.json");
    let printed = Command::new(python())
        .arg(root().join("examples/python_skill/skill.py"))
        .arg("--print-model")
        .output()
        .unwrap();
    assert!(printed.status.success());
    std::fs::write(&models, &printed.stdout).unwrap();
    let (code, from_file) = check(&["--remote-models", models.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{from_file}");
    assert_eq!(from_file, stdout);

    // Without the models the node is unknown, with its position.
    let (code, unknown) = check(&[]);
    assert_eq!(code, Some(1));
    assert!(
        unknown.contains("settle_while_lifting.xml:9:9: unknown node `Countdown`"),
        "{unknown}"
    );
}
