//! A `mantis` child process, or a Python one of the examples, whose stdout is read line by
//! line, with bounded waits, killed when dropped.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// The repository root (where config/ and tests/ are).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A test tree under tests/trees/.
pub fn tree(name: &str) -> String {
    root().join("tests/trees").join(name).display().to_string()
}

/// A free loopback TCP port.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A fresh path in the temp directory (removed first if it exists).
pub fn temp_path(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mantis-{}-{name}", std::process::id()));
    let _ = std::fs::remove_file(&p);
    p
}

/// Reads `child`'s piped stdout line by line on a thread of its own.
fn read_lines(child: &mut Child) -> Receiver<String> {
    let stdout = child.stdout.take().unwrap();
    let (tx, lines) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                return;
            }
        }
    });
    lines
}

/// Reads `lines` into `seen` until one satisfies `pred` (returned) or `limit` passes (panics).
fn wait_for_line(
    lines: &Receiver<String>,
    seen: &mut Vec<String>,
    limit: Duration,
    pred: impl Fn(&str) -> bool,
) -> String {
    let deadline = Instant::now() + limit;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(line) => {
                seen.push(line.clone());
                if pred(&line) {
                    return line;
                }
            }
            Err(RecvTimeoutError::Timeout) => {
                panic!(
                    "no expected line within {limit:?}; saw:\n{}",
                    seen.join("\n")
                )
            }
            Err(RecvTimeoutError::Disconnected) => {
                panic!("output ended; saw:\n{}", seen.join("\n"))
            }
        }
    }
}

/// A running `mantis` subcommand.
pub struct Mantis {
    pub child: Child,
    lines: Receiver<String>,
    pub seen: Vec<String>,
}

impl Mantis {
    /// Starts `mantis ARGS` in the repository root, stdout piped, stderr inherited.
    pub fn start(args: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mantis"))
            .args(args)
            .current_dir(root())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start mantis");
        let lines = read_lines(&mut child);
        Self {
            child,
            lines,
            seen: Vec::new(),
        }
    }

    /// How many lines read so far satisfy `pred`.
    pub fn count_seen(&self, pred: impl Fn(&str) -> bool) -> usize {
        self.seen.iter().filter(|l| pred(l)).count()
    }

    /// True when a line read so far satisfies `pred`.
    pub fn has_seen(&self, pred: impl Fn(&str) -> bool) -> bool {
        self.seen.iter().any(|l| pred(l))
    }

    /// Reads lines until one satisfies `pred` (returned) or `limit` passes (panics).
    pub fn wait_for(&mut self, limit: Duration, pred: impl Fn(&str) -> bool) -> String {
        wait_for_line(&self.lines, &mut self.seen, limit, pred)
    }

    /// Sends SIGTERM (a user's Ctrl-C or a service manager's stop).
    pub fn terminate(&self) {
        let sent = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success(), "kill -TERM {}", self.child.id());
    }

    /// Waits (bounded) for the process to exit, reading the rest of its output; its code.
    pub fn finish(&mut self, limit: Duration) -> Option<i32> {
        let deadline = Instant::now() + limit;
        loop {
            while let Ok(line) = self.lines.try_recv() {
                self.seen.push(line);
            }
            if let Some(status) = self.child.try_wait().unwrap() {
                // Drain what the reader thread still holds.
                while let Ok(line) = self.lines.recv_timeout(Duration::from_millis(200)) {
                    self.seen.push(line);
                }
                return status.code();
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!(
                    "mantis did not exit within {limit:?}; saw:\n{}",
                    self.seen.join("\n")
                );
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Mantis {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The Python with the interop packages: `MANTIS_PYTHON`, else the venv .ci/run prepares.
pub fn python() -> PathBuf {
    if let Ok(p) = std::env::var("MANTIS_PYTHON") {
        return PathBuf::from(p);
    }
    let home = std::env::var_os("HOME").unwrap_or_default();
    let venv = Path::new(&home).join(".cache/mantis/venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with the mcap package: run .ci/run once (it creates {}) or set MANTIS_PYTHON",
        venv.display()
    );
    venv
}

/// Runs `mantis ARGS` in the repository root to its end, its output captured; killed after
/// `limit`.
pub fn run_bounded(args: &[&str], limit: Duration) -> std::process::Output {
    let child = Command::new(env!("CARGO_BIN_EXE_mantis"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start mantis");
    wait_bounded(child, limit)
}

/// Waits for `child` to exit, killing it after `limit`; its captured output.
pub fn wait_bounded(mut child: Child, limit: Duration) -> std::process::Output {
    let deadline = Instant::now() + limit;
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

/// A Python process of the examples (`script` under the repository root) listening on a free
/// port, its stdout read line by line; killed when dropped.
pub struct PythonProcess {
    pub child: Child,
    pub endpoint: String,
    lines: Receiver<String>,
    pub seen: Vec<String>,
}

impl PythonProcess {
    /// Starts `python SCRIPT --listen tcp/127.0.0.1:PORT --robot ROBOT EXTRA…`.
    pub fn start(script: &str, robot: &str, extra: &[&str]) -> PythonProcess {
        let endpoint = format!("tcp/127.0.0.1:{}", free_port());
        let mut child = Command::new(python())
            .arg(root().join(script))
            .args(["--listen", &endpoint, "--robot", robot])
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("start the Python process");
        let lines = read_lines(&mut child);
        PythonProcess {
            child,
            endpoint,
            lines,
            seen: Vec::new(),
        }
    }

    /// Reads lines until one satisfies `pred` (returned), at most `limit` (panics).
    pub fn wait_for(&mut self, limit: Duration, pred: impl Fn(&str) -> bool) -> String {
        wait_for_line(&self.lines, &mut self.seen, limit, pred)
    }
}

impl Drop for PythonProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
