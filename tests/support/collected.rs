//! A `mantis` child process whose stdout and stderr are collected on threads of their own,
//! with bounded waits; killed (after a SIGCONT, in case it was stopped) and reaped when dropped.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The repository root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The `mantis` binary under test: this build's, or the one `MANTIS_BIN` names (to run these
/// tests against another build, e.g. an older one to see a regression test fail there).
pub fn mantis_binary() -> PathBuf {
    std::env::var_os("MANTIS_BIN").map_or_else(
        || PathBuf::from(env!("CARGO_BIN_EXE_mantis")),
        PathBuf::from,
    )
}

/// A free loopback TCP endpoint, `tcp/127.0.0.1:PORT`.
pub fn free_endpoint() -> String {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    format!("tcp/127.0.0.1:{port}")
}

/// A fresh directory in the temp directory.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mantis-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn collect(stream: impl Read + Send + 'static) -> Arc<Mutex<String>> {
    let text = Arc::new(Mutex::new(String::new()));
    let sink = text.clone();
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines() {
            let Ok(line) = line else { break };
            let mut text = sink.lock().unwrap();
            text.push_str(&line);
            text.push('\n');
        }
    });
    text
}

/// A running `mantis` subcommand.
pub struct Mantis {
    pub name: String,
    pub child: Child,
    stdout: Arc<Mutex<String>>,
    stderr: Arc<Mutex<String>>,
}

impl Mantis {
    /// Starts `mantis ARGS` in the repository root.
    pub fn start(args: &[&str]) -> Mantis {
        Mantis::start_with_env(args, &[])
    }

    /// Starts `mantis ARGS` in the repository root with these environment variables set.
    pub fn start_with_env(args: &[&str], env: &[(&str, &str)]) -> Mantis {
        let mut child = Command::new(mantis_binary())
            .args(args)
            .envs(env.iter().copied())
            .current_dir(root())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start mantis {args:?}: {e}"));
        let stdout = collect(child.stdout.take().unwrap());
        let stderr = collect(child.stderr.take().unwrap());
        Mantis {
            name: args.first().copied().unwrap_or_default().to_owned(),
            child,
            stdout,
            stderr,
        }
    }

    pub fn stdout(&self) -> String {
        self.stdout.lock().unwrap().clone()
    }

    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// Waits (at most `limit`) until stderr contains `banner`.
    pub fn ready(self, banner: &str, limit: Duration) -> Mantis {
        let deadline = Instant::now() + limit;
        let mut me = self;
        while !me.stderr().contains(banner) {
            if let Some(status) = me.child.try_wait().unwrap() {
                panic!("mantis {} exited ({status}): {}", me.name, me.stderr());
            }
            assert!(
                Instant::now() < deadline,
                "mantis {} did not say `{banner}` within {limit:?}: {}",
                me.name,
                me.stderr()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        me
    }

    /// Waits at most `limit` for the process to end; fails the test otherwise.
    pub fn wait(&mut self, limit: Duration) -> ExitStatus {
        let deadline = Instant::now() + limit;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                // Let the reader threads take in what the process wrote last.
                std::thread::sleep(Duration::from_millis(50));
                return status;
            }
            if Instant::now() >= deadline {
                self.kill();
                panic!(
                    "mantis {} did not end within {limit:?}\nstdout:\n{}\nstderr:\n{}",
                    self.name,
                    self.stdout(),
                    self.stderr()
                );
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Sends `signal` (a name `kill -s` takes: STOP, CONT, INT, TERM).
    pub fn signal(&self, signal: &str) {
        let status = Command::new("kill")
            .args(["-s", signal, &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success(), "kill -s {signal} failed");
    }

    pub fn kill(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = Command::new("kill")
                .args(["-s", "CONT", &self.child.id().to_string()])
                .status();
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}

impl Drop for Mantis {
    fn drop(&mut self) {
        self.kill();
    }
}
