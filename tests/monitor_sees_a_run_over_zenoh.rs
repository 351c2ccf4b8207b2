//! `mantis monitor --plain` in its own process watching `mantis exec` over loopback TCP: it
//! receives the structure and every transition of the run (compared with the run's own
//! record), gets the structure and the run's state when it joins mid-run (no gap), follows a
//! restarted executive, refuses the terminal UI without a terminal and says why it waits
//! when nothing answers.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::time::Duration;

use child::{Mantis, free_port, temp_path, tree};

const LIMIT: Duration = Duration::from_secs(30);

/// `(seq, uid, "PREV->STATUS", path)` of a `transition` line.
fn parse_transition(line: &str) -> (u64, u32, String, String) {
    let field = |name: &str| {
        line.split(' ')
            .find_map(|w| w.strip_prefix(&format!("{name}=")))
            .unwrap_or_else(|| panic!("no {name} in {line}"))
            .to_owned()
    };
    let change = line
        .split(' ')
        .find(|w| w.contains("->"))
        .unwrap()
        .to_owned();
    let path_json = line.split_once(" path=").unwrap().1;
    let path: String = serde_json::Deserializer::from_str(path_json)
        .into_iter::<String>()
        .next()
        .unwrap()
        .unwrap();
    (
        field("seq").parse().unwrap(),
        field("uid").parse().unwrap(),
        change,
        path,
    )
}

#[test]
fn a_monitor_in_another_process_receives_the_structure_and_every_transition() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let record = temp_path("monitored.jsonl");
    let record_arg = record.display().to_string();
    let mut exec = Mantis::start(&[
        "exec",
        &tree("monitored_run.xml"),
        "--robot",
        "watched",
        "--listen",
        &endpoint,
        "--wait-for-monitor",
        "20",
        "--log-transitions",
        &record_arg,
    ]);
    let mut monitor = Mantis::start(&[
        "monitor",
        "--plain",
        "--until-outcome",
        "--robot",
        "watched",
        "--connect",
        &endpoint,
    ]);
    assert_eq!(
        monitor.finish(LIMIT),
        Some(0),
        "{}",
        monitor.seen.join("\n")
    );
    assert_eq!(exec.finish(LIMIT), Some(0));

    let lines = &monitor.seen;
    let structure = lines
        .iter()
        .find(|l| l.starts_with("structure "))
        .expect("no structure line");
    let nodes = lines.iter().filter(|l| l.starts_with("node ")).count();
    assert!(
        structure.ends_with(&format!("nodes={nodes}")),
        "{structure}"
    );
    assert_eq!(nodes, 10, "{structure}");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("FAILURE path=\"ScriptCondition\"")),
        "{lines:?}"
    );
    assert!(!lines.iter().any(|l| l.starts_with("gap ")), "{lines:?}");
    assert!(lines.last().unwrap().starts_with("outcome "), "{lines:?}");
    assert!(lines.last().unwrap().contains("status=SUCCESS dropped=0"));

    let seen: Vec<_> = lines
        .iter()
        .filter(|l| l.starts_with("transition "))
        .map(|l| parse_transition(l))
        .collect();
    let own: Vec<_> = std::fs::read_to_string(&record)
        .unwrap()
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            (
                v["sequence"].as_u64().unwrap(),
                v["uid"].as_u64().unwrap() as u32,
                format!(
                    "{}->{}",
                    v["previous"].as_str().unwrap(),
                    v["status"].as_str().unwrap()
                ),
                v["path"].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    assert!(own.len() > 40, "{} transitions", own.len());
    assert_eq!(seen, own);
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("blackboard ") && l.contains("key=\"done\" value=\"true\"")),
        "{lines:?}"
    );
    let _ = std::fs::remove_file(record);
}

#[test]
fn a_monitor_joining_mid_run_gets_the_structure() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut exec = Mantis::start(&[
        "exec",
        &tree("long_run.xml"),
        "--robot",
        "late",
        "--listen",
        &endpoint,
    ]);
    // The run takes about 3 s; join after about a third of it.
    std::thread::sleep(Duration::from_millis(1000));
    let mut monitor = Mantis::start(&[
        "monitor",
        "--plain",
        "--until-outcome",
        "--robot",
        "late",
        "--connect",
        &endpoint,
    ]);
    let structure = monitor.wait_for(LIMIT, |l| l.starts_with("structure "));
    assert!(structure.contains("tree=\"Long\" nodes=6"), "{structure}");
    let first = monitor.wait_for(LIMIT, |l| l.starts_with("transition "));
    let (seq, ..) = parse_transition(&first);
    assert!(
        seq > 0,
        "joined mid-run, yet saw the first transition: {first}"
    );
    assert_eq!(monitor.finish(LIMIT), Some(0));
    assert!(monitor.seen.last().unwrap().contains("status=SUCCESS"));
    assert_eq!(exec.finish(LIMIT), Some(0));
    // Joining late printed `gap ... lost=N` for the transitions before the join; the monitor
    // now starts from the run's state: the running nodes and the blackboard so far.
    let lines = &monitor.seen;
    assert!(!lines.iter().any(|l| l.starts_with("gap ")), "{lines:?}");
    let state = lines
        .iter()
        .find(|l| l.starts_with("state "))
        .unwrap_or_else(|| panic!("no state line: {lines:?}"));
    let covered: u64 = state
        .split(' ')
        .find_map(|w| w.strip_prefix("seq="))
        .unwrap()
        .parse()
        .unwrap();
    assert!(covered > 0 && covered <= seq, "{state} before {first}");
    for running in [
        "status uid=0 RUNNING path=\"Sequence\"",
        "status uid=2 RUNNING path=\"Repeat\"",
    ] {
        assert!(lines.contains(&running.to_owned()), "{running}: {lines:?}");
    }
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("blackboard ") && l.contains("key=\"steps\"")),
        "{lines:?}"
    );
}

#[test]
fn the_terminal_ui_without_a_terminal_says_to_use_plain() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(["monitor", "--robot", "nobody"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("needs a terminal") && stderr.contains("--plain"),
        "{stderr}"
    );
}

#[test]
fn a_monitor_pointed_at_a_dead_endpoint_says_so() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut monitor = std::process::Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args([
            "monitor",
            "--plain",
            "--robot",
            "nobody",
            "--connect",
            &endpoint,
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = monitor.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stderr).lines() {
            let Ok(line) = line else { return };
            if tx.send(line).is_err() {
                return;
            }
        }
    });
    let deadline = std::time::Instant::now() + LIMIT;
    let mut seen = Vec::new();
    let notice = loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        match rx.recv_timeout(left) {
            Ok(line) if line.starts_with("mantis monitor: ") || line.starts_with("error: ") => {
                break Some(line);
            }
            Ok(line) => seen.push(line),
            Err(_) => break None,
        }
    };
    let _ = monitor.kill();
    let _ = monitor.wait();
    let notice = notice.unwrap_or_else(|| panic!("no waiting notice; stderr: {seen:?}"));
    // Zenoh may refuse the session outright instead; then that error is the message.
    assert!(
        notice.contains(&endpoint) || notice.contains("Unable to connect"),
        "{notice}"
    );
}

#[test]
fn the_monitor_follows_a_restarted_executive() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let run = |endpoint: &str| {
        Mantis::start(&[
            "exec",
            &tree("monitored_run.xml"),
            "--robot",
            "restart",
            "--listen",
            endpoint,
            "--wait-for-monitor",
            "20",
        ])
    };
    let mut first = run(&endpoint);
    let mut monitor = Mantis::start(&[
        "monitor",
        "--plain",
        "--robot",
        "restart",
        "--connect",
        &endpoint,
    ]);
    let one = monitor.wait_for(LIMIT, |l| l.starts_with("structure "));
    monitor.wait_for(LIMIT, |l| l.starts_with("outcome "));
    assert_eq!(first.finish(LIMIT), Some(0));
    // The liveliness token's end can overtake the last messages of the run.
    if !monitor.has_seen(|l| l == "gone") {
        monitor.wait_for(LIMIT, |l| l == "gone");
    }

    let mut second = run(&endpoint);
    // The new run's structure; its liveliness line may come before or after it.
    let two = monitor.wait_for(LIMIT, |l| l.starts_with("structure ") && l != one);
    assert_ne!(one, two, "a restarted executive is a new run");
    let alive = |m: &Mantis| m.count_seen(|l| l == "alive");
    if alive(&monitor) < 2 {
        monitor.wait_for(LIMIT, |l| l == "alive");
    }
    monitor.wait_for(LIMIT, |l| {
        l.starts_with("outcome ") && l.contains("SUCCESS")
    });
    assert_eq!(second.finish(LIMIT), Some(0));
}
