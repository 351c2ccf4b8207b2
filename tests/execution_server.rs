//! The execution server (`mantis exec --serve`, docs/execution-server.md), driven by two
//! clients against one server with its own Zenoh on 127.0.0.1: a Python client (eclipse-zenoh
//! and cbor2, tests/python/executor_client.py) and `mantis executor`. Each loads a bad tree
//! (the reply names file:line:column, the server keeps serving) and a good one that runs a
//! 30 s wait on the Python remote leaf (examples/python_skill/skill.py), starts it, is refused
//! a second start, halts it mid-run (the leaf's process sees the cancel, the final status says
//! halted), and swaps to a short tree that starts and succeeds. Every run is recorded to its
//! own file. Needs the Python venv of .ci/run (or MANTIS_PYTHON).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/child.rs"]
mod child;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use child::{Mantis, PythonProcess, free_port, python, root, run_bounded, temp_path, tree};

/// Longest a command or a wait may take.
const LIMIT: Duration = Duration::from_secs(120);

/// The Python Countdown skill, once it serves.
fn skill(robot: &str) -> PythonProcess {
    let mut skill = PythonProcess::start("examples/python_skill/skill.py", robot, &[]);
    skill.wait_for(LIMIT, |l| l.starts_with("python skill: serving"));
    skill
}

/// `mantis executor ARGS --connect ENDPOINT --robot ROBOT`: exit code and stdout.
fn executor(endpoint: &str, robot: &str, args: &[&str]) -> (Option<i32>, String) {
    let mut all = vec!["executor"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--connect", endpoint, "--robot", robot, "--timeout", "60"]);
    let out = run_bounded(&all, LIMIT);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    eprintln!(
        "mantis {}\n{stdout}{}",
        all.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code(), stdout)
}

/// `mantis executor status --json`'s `server` object.
fn status(endpoint: &str, robot: &str) -> serde_json::Value {
    let (code, stdout) = executor(endpoint, robot, &["status", "--json"]);
    assert_eq!(code, Some(0), "{stdout}");
    let reply: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(reply["v"], 1, "{reply}");
    reply["server"].clone()
}

/// Asks for the status until `pred` holds, at most `LIMIT`.
fn wait_status(
    endpoint: &str,
    robot: &str,
    what: &str,
    pred: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let deadline = Instant::now() + LIMIT;
    loop {
        let server = status(endpoint, robot);
        if pred(&server) {
            return server;
        }
        assert!(Instant::now() < deadline, "{what}: last status {server}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn python_and_mantis_clients_load_start_halt_and_swap_trees_on_one_server() {
    let robot = "execserver";
    let mut skill = skill(robot);
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let record = temp_path("served.mcap");
    let mut server = Mantis::start(&[
        "exec",
        "--serve",
        "--listen",
        &endpoint,
        "--connect",
        &skill.endpoint,
        "--robot",
        robot,
        "--remote-wait",
        "2",
        "--record",
        record.to_str().unwrap(),
    ]);
    server.wait_for(LIMIT, |l| l.starts_with("mantis exec --serve: serving"));
    let long = tree("executor_countdown.xml");
    let short = tree("executor_short.xml");

    // The Python client: runs 1 (halted) and 2 (swapped in, succeeds).
    let out = Command::new(python())
        .arg(root().join("tests/python/executor_client.py"))
        .args([
            "--connect",
            &endpoint,
            "--robot",
            robot,
            "--long",
            &long,
            "--short",
            &short,
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = child::wait_bounded(out, LIMIT);
    let said = String::from_utf8_lossy(&out.stdout).into_owned();
    eprintln!("{said}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains("ok swap: run 2 of ShortRun: SUCCESS"),
        "{said}"
    );
    let cancelled = skill.wait_for(LIMIT, |l| l.starts_with("cancelled run"));
    assert!(
        cancelled.contains(" of python wait with "),
        "the halt reached the Python leaf: {cancelled}"
    );

    // `mantis executor`: a bad tree file, named with file:line:column; nothing changes.
    let bad = "tests/trees/executor_bad.xml";
    let (code, stdout) = executor(&endpoint, robot, &["load", bad]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains(&format!("{bad}:5:7: unknown node `Slep`")),
        "{stdout}"
    );
    assert!(
        stdout.contains(&format!("{bad}:6:14: ")) && stdout.contains("msecs"),
        "{stdout}"
    );
    assert!(
        stdout.contains("load: refused: tests/trees/executor_bad.xml: 3 problem(s); not loaded"),
        "{stdout}"
    );
    assert_eq!(status(&endpoint, robot)["state"], "finished");

    // A main tree the file does not have.
    let (code, stdout) = executor(&endpoint, robot, &["load", &long, "--main-tree", "Nope"]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("the main tree `Nope` asked for is not a <BehaviorTree> of this file"),
        "{stdout}"
    );

    // The long tree by path on the server, its label set; start, a refused second start.
    let (code, stdout) = executor(
        &endpoint,
        robot,
        &[
            "load",
            &long,
            "--path-on-server",
            "--set",
            "label=mantis wait",
        ],
    );
    assert_eq!(code, Some(0), "{stdout}");
    assert!(
        stdout.contains(&format!("loaded: tree ServedWait from {long}")),
        "{stdout}"
    );
    let (code, stdout) = executor(&endpoint, robot, &["start"]);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(
        stdout.contains("running: run 3, tree ServedWait"),
        "{stdout}"
    );
    let (code, stdout) = executor(&endpoint, robot, &["start"]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("start: refused: run 3 is going on; halt it first, or use swap"),
        "{stdout}"
    );
    let (code, stdout) = executor(&endpoint, robot, &["load", &short]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains("load: refused: run 3 is going on"),
        "{stdout}"
    );
    skill.wait_for(LIMIT, |l| {
        l.starts_with("started run") && l.contains(" of mantis wait: 30")
    });
    wait_status(&endpoint, robot, "run 3 ticking", |s| {
        s["state"] == "running" && s["ticks"].as_u64().unwrap_or(0) >= 2
    });

    // Halt mid-run: the reply comes once the tree is halted, with its final status.
    let (code, stdout) = executor(&endpoint, robot, &["halt"]);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(
        stdout.contains("finished: run 3, tree ServedWait from")
            && stdout.contains(
                ": FAILURE (halted): halted (executor/halt or swap) before the tree completed"
            ),
        "{stdout}"
    );
    let cancelled = skill.wait_for(LIMIT, |l| l.starts_with("cancelled run"));
    assert!(cancelled.contains(" of mantis wait with "), "{cancelled}");

    // Start again (a fresh load of the same tree), then swap mid-run to the short tree.
    let (code, stdout) = executor(&endpoint, robot, &["start"]);
    assert_eq!(code, Some(0), "{stdout}");
    skill.wait_for(LIMIT, |l| {
        l.starts_with("started run") && l.contains(" of mantis wait: 30")
    });
    let (code, stdout) = executor(&endpoint, robot, &["swap", &short, "--start", "--json"]);
    assert_eq!(code, Some(0), "{stdout}");
    let reply: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(reply["server"]["run_id"], 5, "{reply}");
    assert_eq!(reply["server"]["tree_id"], "ShortRun", "{reply}");
    skill.wait_for(LIMIT, |l| {
        l.starts_with("cancelled run") && l.contains(" of mantis wait with ")
    });
    let done = wait_status(&endpoint, robot, "run 5 done", |s| s["state"] == "finished");
    assert_eq!(done["status"], "SUCCESS", "{done}");
    assert_eq!(done["halted"], false, "{done}");

    // One recording per run, named with its id.
    for run in 1..=5 {
        let path = record.with_file_name(format!(
            "{}-run{run}.mcap",
            record.file_stem().unwrap().to_str().unwrap()
        ));
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        assert!(size > 0, "no recording {}", path.display());
        let _ = std::fs::remove_file(&path);
    }

    // SIGTERM stops the server cleanly.
    server.terminate();
    assert_eq!(server.finish(LIMIT), Some(0), "{:?}", server.seen);
}

#[test]
fn executor_without_a_server_says_so_and_exits_2() {
    let listen = format!("tcp/127.0.0.1:{}", free_port());
    let out = run_bounded(
        &[
            "executor",
            "status",
            "--listen",
            &listen,
            "--robot",
            "nobody",
            "--timeout",
            "1",
        ],
        LIMIT,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr
            .contains("no execution server answers on `mantis/nobody/executor/status` within 1 s"),
        "{stderr}"
    );
}

#[test]
fn a_run_whose_recording_exists_is_refused_naming_the_file_and_the_server_keeps_serving() {
    let robot = "execrecord";
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let record = temp_path("kept.mcap");
    let first = record.with_file_name(format!(
        "{}-run1.mcap",
        record.file_stem().unwrap().to_str().unwrap()
    ));
    std::fs::write(&first, b"an earlier server's recording").unwrap();
    let mut server = Mantis::start(&[
        "exec",
        "--serve",
        "--listen",
        &endpoint,
        "--robot",
        robot,
        "--record",
        record.to_str().unwrap(),
    ]);
    server.wait_for(LIMIT, |l| l.starts_with("mantis exec --serve: serving"));
    let short = tree("executor_short.xml");
    let (code, stdout) = executor(&endpoint, robot, &["load", &short, "--start"]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stdout.contains(&format!(
            "the recording of run 1, {}, exists already",
            first.display()
        )),
        "{stdout}"
    );
    // The earlier file is untouched; once it is moved away, the same tree starts and runs.
    assert_eq!(
        std::fs::read(&first).unwrap(),
        b"an earlier server's recording"
    );
    std::fs::remove_file(&first).unwrap();
    let (code, stdout) = executor(&endpoint, robot, &["start"]);
    assert_eq!(code, Some(0), "{stdout}");
    let done = wait_status(&endpoint, robot, "run 1 done", |s| s["state"] == "finished");
    assert_eq!(done["status"], "SUCCESS", "{done}");
    assert!(std::fs::metadata(&first).map(|m| m.len()).unwrap_or(0) > 0);
    let _ = std::fs::remove_file(&first);
    server.terminate();
    assert_eq!(server.finish(LIMIT), Some(0), "{:?}", server.seen);
}
