//! Groot2 attaches to `mantis exec --groot2 PORT` as to a BehaviorTree.CPP executor: a Python
//! client (pyzmq, msgpack; tests/python/groot2_client.py) speaks the Groot2 protocol, gets the
//! tree XML, sees a node's status change during the run, reads the blackboards, records
//! transitions, and checks each reply's bytes against groot2_protocol.h. Needs the Python venv
//! of .ci/run (or MANTIS_PYTHON).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use child::{Mantis, python, root, tree, wait_bounded};

/// Two consecutive free loopback ports (the server and its publisher).
fn free_port_pair() -> u16 {
    for _ in 0..50 {
        let first = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = first.local_addr().unwrap().port();
        if port < u16::MAX && std::net::TcpListener::bind(("127.0.0.1", port + 1)).is_ok() {
            return port;
        }
    }
    panic!("no two consecutive free ports in 50 tries");
}

#[test]
fn a_python_groot2_client_watches_a_run() {
    let port = free_port_pair();
    let port_text = port.to_string();
    let mut exec = Mantis::start(&[
        "exec",
        &tree("groot2_counting.xml"),
        "--groot2",
        &port_text,
        "--set",
        "cycles=150",
    ]);
    let started = Instant::now();
    let client = Command::new(python())
        .arg(root().join("tests/python/groot2_client.py"))
        .args(["--port", &port_text])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Python client");
    let output = wait_bounded(client, Duration::from_secs(60));
    let code = exec.finish(Duration::from_secs(30));
    assert_eq!(code, Some(0), "mantis exec: {:?}", exec.seen);
    let text = String::from_utf8_lossy(&output.stdout);
    let report: serde_json::Value = serde_json::from_str(text.trim())
        .unwrap_or_else(|e| panic!("client output is not JSON ({e}): {text}"));
    assert_eq!(report["ok"], true, "{report}");
    println!("client report after {:?}: {report}", started.elapsed());

    // FULLTREE: every node with its _uid; the subtree as its own <BehaviorTree>; the models
    assert_eq!(report["blackboards"], serde_json::json!(["Main", "Step"]));
    let names = report["node_names"].as_array().unwrap();
    assert!(names.iter().any(|n| n == "wait"), "{report}");
    let models = report["models"].as_array().unwrap();
    for id in ["Repeat", "Sleep", "Script", "Sequence"] {
        assert!(models.iter().any(|m| m == id), "model {id} in {report}");
    }
    // STATUS: 3 bytes per node, the Sleep seen RUNNING during the run and done afterwards
    assert_eq!(report["status_len_ok"], true, "{report}");
    let statuses = report["wait_statuses"].as_array().unwrap();
    assert!(statuses.iter().any(|s| s == "RUNNING"), "{report}");
    // the Sleep succeeds and is reset within one tick: the recorded transitions show it all
    assert_eq!(
        report["wait_transitions"],
        serde_json::json!(["IDLE_FROM_SUCCESS", "RUNNING", "SUCCESS"]),
        "{report}"
    );
    // BLACKBOARD: the root's count grows while the client watches; the subtree's own entry
    let counts: Vec<i64> = report["counts"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c.as_f64().map(|c| c as i64))
        .collect();
    assert!(
        counts.len() >= 3 && counts.last() > counts.first(),
        "the count grows: {counts:?}"
    );
    assert!(counts.windows(2).all(|w| w[0] <= w[1]), "{counts:?}");
    assert_eq!(report["step_board_keys"], serde_json::json!(["doubled"]));
    // GET_TRANSITIONS: 9-byte records of known nodes, in time order
    assert!(report["transitions"].as_u64().unwrap() > 10, "{report}");
    assert_eq!(report["transition_uids_known"], true, "{report}");
    assert_eq!(report["transition_stamps_increase"], true, "{report}");
    // hooks: none to dump; inserting one is refused with the error reply
    assert_eq!(report["hooks_dump"], "[]", "{report}");
    assert_eq!(report["hook_insert"][0], "error", "{report}");
    // a request whose header is not 6 bytes gets the error reply
    assert_eq!(
        report["wrong_header"],
        serde_json::json!(["error", "wrong request header"]),
        "{report}"
    );
    // as one for another protocol than groot2_protocol.h's kProtocolID (2)
    assert_eq!(
        report["wrong_protocol"],
        serde_json::json!(["error", "wrong protocol"]),
        "{report}"
    );
}
