//! `mantis monitor --plain` in its own process watching `mantis exec` over loopback TCP: it
//! receives the structure and every transition of the run (compared with the run's own
//! record), gets the structure when it joins mid-run, and follows a restarted executive.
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
