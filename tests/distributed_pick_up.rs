//! The pick-and-place scenario in its distributed form: `mantis sim`, `mantis perception`,
//! `mantis planner` and `mantis exec` as four processes on 127.0.0.1, connected directly and
//! through a Zenoh router; and the fault of issue 7: the planner process killed mid-run makes
//! the tree fail at once with a reason naming the planner, and once the planner is restarted
//! the next run succeeds against the same simulated world.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use interfaces::zenoh::Session;
use interfaces::{CallError, Keys, RobotState, ZenohOptions, call, codec};

/// Longest a service process may take to come up.
const START: Duration = Duration::from_secs(30);
/// Longest one run of the pick-and-place tree may take (it takes about a second).
const RUN: Duration = Duration::from_secs(60);
/// The skills' planner call timeout (`skills::Timeouts::default().planner`).
const PLANNER_TIMEOUT: Duration = Duration::from_secs(5);

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn client_config() -> PathBuf {
    root().join("config/zenoh/client.json5")
}

/// `first`, then the arguments that make a part a client of the router at `endpoint`.
fn router_client(first: &[&str], endpoint: &str) -> Vec<String> {
    let mut a = strings(first);
    a.extend(strings(&[
        "--zenoh-config",
        &client_config().display().to_string(),
        "--connect",
        endpoint,
    ]));
    a
}

/// A Zenoh router session of the test on `endpoint`, as `zenohd` would be.
async fn router_on(endpoint: &str) -> Session {
    ZenohOptions {
        listen: vec![endpoint.to_owned()],
        config_file: Some(root().join("config/zenoh/router.json5")),
        ..ZenohOptions::default()
    }
    .open()
    .await
    .unwrap()
}

fn free_endpoint() -> String {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    format!("tcp/127.0.0.1:{port}")
}

fn keys() -> Keys {
    Keys::new("cosero").unwrap()
}

fn strings(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| (*s).to_owned()).collect()
}

/// Collects a child's output stream line by line on a thread of its own.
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

/// A `mantis` process whose output is collected; killed and reaped when dropped.
struct Mantis {
    name: &'static str,
    child: Child,
    stdout: Arc<Mutex<String>>,
    stderr: Arc<Mutex<String>>,
}

impl Mantis {
    fn start(name: &'static str, args: &[String]) -> Mantis {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mantis"))
            .args(args)
            .current_dir(root())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start mantis {name}: {e}"));
        let stdout = collect(child.stdout.take().unwrap());
        let stderr = collect(child.stderr.take().unwrap());
        Mantis {
            name,
            child,
            stdout,
            stderr,
        }
    }

    fn stdout(&self) -> String {
        self.stdout.lock().unwrap().clone()
    }

    fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// Waits (bounded) until the process says on stderr that it serves.
    fn ready(mut self, banner: &str) -> Mantis {
        let deadline = Instant::now() + START;
        while !self.stderr().contains(banner) {
            if let Some(status) = self.child.try_wait().unwrap() {
                panic!("mantis {} exited ({status}): {}", self.name, self.stderr());
            }
            assert!(
                Instant::now() < deadline,
                "mantis {} did not come up within {START:?}: {}",
                self.name,
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        self
    }

    /// Waits at most `limit` for the process to end; kills it and fails the test otherwise.
    fn wait(&mut self, limit: Duration) -> ExitStatus {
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

    /// Kills the process (SIGKILL: it says no goodbye on Zenoh) and reaps it.
    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Mantis {
    fn drop(&mut self) {
        self.kill();
    }
}

/// How the four processes reach one another.
enum Topology {
    /// Peer to peer: the sim, perception and the planner listen; perception connects to the
    /// sim (its camera), `mantis exec` to all three. Zenoh peers do not forward for one
    /// another, so every pair that talks is connected.
    Direct,
    /// Every process is a client of one Zenoh router (here a router session of the test, as
    /// `zenohd` would be).
    Router { endpoint: String, _router: Session },
}

/// The sim, perception and the planner, running.
struct Deployment {
    topology: Topology,
    _sim: Mantis,
    _perception: Mantis,
    planner: Mantis,
    /// What `mantis exec` connects to (direct: sim, perception, planner).
    exec_connect: Vec<String>,
}

impl Deployment {
    fn direct() -> Deployment {
        let (sim_at, perception_at, planner_at) =
            (free_endpoint(), free_endpoint(), free_endpoint());
        let sim = start_sim(strings(&["--listen", &sim_at]));
        let perception =
            start_perception(strings(&["--listen", &perception_at, "--connect", &sim_at]));
        let planner = start_planner(strings(&["--listen", &planner_at]));
        Deployment {
            topology: Topology::Direct,
            _sim: sim,
            _perception: perception,
            planner,
            exec_connect: vec![sim_at, perception_at, planner_at],
        }
    }

    async fn through_router() -> Deployment {
        let endpoint = free_endpoint();
        let router = router_on(&endpoint).await;
        let client = |extra: &[&str]| router_client(extra, &endpoint);
        let sim = start_sim(client(&[]));
        let perception = start_perception(client(&[]));
        let planner = start_planner(client(&[]));
        Deployment {
            _sim: sim,
            _perception: perception,
            planner,
            exec_connect: vec![endpoint.clone()],
            topology: Topology::Router {
                endpoint,
                _router: router,
            },
        }
    }

    /// Starts the planner (again): directly on a fresh endpoint, or as a router client.
    fn restart_planner(&mut self) {
        self.planner.kill();
        match &self.topology {
            Topology::Direct => {
                let at = free_endpoint();
                self.planner = start_planner(strings(&["--listen", &at]));
                self.exec_connect.truncate(2);
                self.exec_connect.push(at);
            }
            Topology::Router { endpoint, .. } => {
                self.planner = start_planner(strings(&[
                    "--zenoh-config",
                    &client_config().display().to_string(),
                    "--connect",
                    endpoint,
                ]));
            }
        }
    }

    /// `mantis exec trees/pick_and_place.xml` against the deployment.
    fn exec(&self) -> Mantis {
        let mut a = strings(&["exec", "trees/pick_and_place.xml", "--summary"]);
        if matches!(self.topology, Topology::Router { .. }) {
            a.extend(strings(&[
                "--zenoh-config",
                &client_config().display().to_string(),
            ]));
        }
        for e in &self.exec_connect {
            a.extend(strings(&["--connect", e]));
        }
        Mantis::start("exec", &a)
    }

    /// A session of the test that reaches the sim (to ask the score, to watch the robot).
    async fn watcher(&self) -> Session {
        let options = match &self.topology {
            Topology::Direct => ZenohOptions {
                connect: self.exec_connect.clone(),
                ..ZenohOptions::default()
            },
            Topology::Router { endpoint, .. } => ZenohOptions {
                connect: vec![endpoint.clone()],
                config_file: Some(client_config()),
                ..ZenohOptions::default()
            },
        };
        options.open().await.unwrap()
    }
}

fn start_sim(zenoh: Vec<String>) -> Mantis {
    let mut a = strings(&["sim", "scenarios/pick_and_place.toml"]);
    a.extend(zenoh);
    Mantis::start("sim", &a).ready("mantis sim: serving")
}

fn start_perception(zenoh: Vec<String>) -> Mantis {
    let mut a = strings(&["perception", "--no-stream"]);
    a.extend(zenoh);
    Mantis::start("perception", &a).ready("perception: ")
}

fn start_planner(zenoh: Vec<String>) -> Mantis {
    let mut a = strings(&["planner"]);
    a.extend(zenoh);
    Mantis::start("planner", &a).ready("mantis planner: serving")
}

/// Asks the sim for its score sheet, repeating while its queryable is not yet known.
async fn score(session: &Session) -> sim::ScoreReport {
    let deadline = Instant::now() + START;
    loop {
        match call(session, &keys().sim_score(), &(), Duration::from_secs(5)).await {
            Ok(score) => return score,
            Err(CallError::NoService { .. }) if Instant::now() < deadline => {
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            Err(e) => panic!("no score sheet from the sim: {e}"),
        }
    }
}

fn points(score: &sim::ScoreReport, task: &str) -> i64 {
    score
        .items
        .iter()
        .find(|i| i.task == task)
        .unwrap_or_else(|| panic!("no `{task}` on the score sheet: {score:?}"))
        .points
}

/// Runs the pick-and-place tree once; it must succeed and put the cup into the bowl.
async fn pick_and_place_succeeds(deployment: &Deployment, watcher: &Session) {
    let started = Instant::now();
    let mut exec = deployment.exec();
    let status = exec.wait(RUN);
    let wall = started.elapsed();
    let out = exec.stdout();
    assert!(
        status.success() && out.starts_with("SUCCESS"),
        "{status}\nstdout:\n{out}\nstderr:\n{}",
        exec.stderr()
    );
    assert!(
        out.contains("with the right arm, held") || out.contains("with the left arm, held"),
        "{out}"
    );
    let score = score(watcher).await;
    assert_eq!(points(&score, "cup in the bowl"), 100, "{score:?}");
    eprintln!(
        "distributed pick-and-place: exec {:.2} s wall; {}",
        wall.as_secs_f64(),
        out.lines().take(3).collect::<Vec<_>>().join("; ")
    );
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

#[test]
fn four_processes_connected_directly_put_the_cup_into_the_bowl() {
    let rt = runtime();
    let deployment = Deployment::direct();
    rt.block_on(async {
        let watcher = deployment.watcher().await;
        pick_and_place_succeeds(&deployment, &watcher).await;
        watcher.close().await.unwrap();
    });
    drop(deployment);
}

#[test]
fn four_processes_through_a_zenoh_router_put_the_cup_into_the_bowl() {
    let rt = runtime();
    rt.block_on(async {
        let deployment = Deployment::through_router().await;
        let watcher = deployment.watcher().await;
        pick_and_place_succeeds(&deployment, &watcher).await;
        watcher.close().await.unwrap();
        drop(deployment);
    });
}

/// The next published robot state, waited for at most `START`.
async fn next_state(
    states: &interfaces::zenoh::pubsub::Subscriber<
        interfaces::zenoh::handlers::FifoChannelHandler<interfaces::zenoh::sample::Sample>,
    >,
) -> RobotState {
    let sample = tokio::time::timeout(START, states.recv_async())
        .await
        .expect("the sim published no robot state")
        .unwrap();
    codec::decode_zbytes(sample.payload()).unwrap()
}

/// Waits (bounded) until the service on `key` is seen alive.
async fn wait_alive(session: &Session, key: &str) {
    let deadline = Instant::now() + START;
    while !interfaces::service::is_alive(session, key, Duration::from_secs(1)).await {
        assert!(Instant::now() < deadline, "`{key}` never came alive");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The seconds in a `--summary` row's `running_s` column of every node with this ID.
fn running_s(summary: &str, id: &str) -> Vec<f64> {
    let suffix = format!("({id})");
    summary
        .lines()
        .filter(|l| l.trim_end().ends_with(&suffix))
        .map(|l| l.split_whitespace().nth(4).unwrap().parse().unwrap())
        .collect()
}

/// Issue 7's fault: the planner process is killed (SIGKILL) after the tree has started to move
/// the robot and before any grasp is planned. The tree must end in FAILURE with a reason that
/// names the planner, its planner calls must not wait out their timeout (a dead service is
/// reported at once), and `mantis exec` must not hang. With the planner restarted, the next
/// run against the same simulated world succeeds.
#[test]
fn a_planner_killed_mid_run_fails_the_tree_naming_it_and_the_next_run_succeeds() {
    let rt = runtime();
    let mut deployment = Deployment::direct();
    rt.block_on(async {
        let watcher = deployment.watcher().await;
        wait_alive(&watcher, &keys().planner_grasp()).await;
        let states = watcher
            .declare_subscriber(keys().robot_state())
            .await
            .unwrap();
        let before = next_state(&states).await.t_map_base;
        let mut exec = deployment.exec();
        loop {
            let at = next_state(&states).await.t_map_base;
            if (at.x_m - before.x_m).hypot(at.y_m - before.y_m) > 0.05 {
                break;
            }
        }
        deployment.planner.kill();
        let killed = Instant::now();
        let status = exec.wait(RUN);
        let after_kill = killed.elapsed();
        let out = exec.stdout();
        assert_eq!(status.code(), Some(1), "{out}\n{}", exec.stderr());
        let first = out.lines().next().unwrap_or_default();
        assert!(
            first.starts_with("FAILURE: ")
                && first.contains("the grasp planner: ")
                && first.contains("`mantis/cosero/planner/grasp`"),
            "the reason names the planner and its key: {out}"
        );
        assert!(
            !out.contains("grasp at"),
            "a grasp was executed: the planner answered before it was killed: {out}"
        );
        let planning_s: f64 = running_s(&out, "PlanGrasp").iter().sum();
        assert!(
            planning_s < PLANNER_TIMEOUT.as_secs_f64(),
            "the planner calls failed at once, not after their timeout: {planning_s} s\n{out}"
        );
        eprintln!(
            "planner killed: exec ended {:.2} s later; PlanGrasp ran {planning_s:.3} s in all; {first}",
            after_kill.as_secs_f64()
        );

        deployment.restart_planner();
        pick_and_place_succeeds(&deployment, &watcher).await;
        drop(states);
        watcher.close().await.unwrap();
    });
    drop(deployment);
}

/// The README's distributed block started the wrong way round: `mantis exec`, the planner and
/// perception first, as clients of a router that is not there yet, then `mantis sim`, which
/// runs the router. Each client keeps trying to connect (`--connect-timeout`), exec waits for
/// the services its skills call, and the run succeeds.
#[test]
fn parts_started_in_reverse_order_find_each_other_and_put_the_cup_into_the_bowl() {
    let endpoint = free_endpoint();
    let client = |first: &[&str]| router_client(first, &endpoint);
    let mut exec = Mantis::start(
        "exec",
        &client(&["exec", "trees/pick_and_place.xml", "--summary"]),
    );
    let _planner = Mantis::start("planner", &client(&["planner"]));
    let _perception = Mantis::start("perception", &client(&["perception", "--no-stream"]));
    std::thread::sleep(Duration::from_millis(1500));
    let _sim = Mantis::start(
        "sim",
        &strings(&[
            "sim",
            "scenarios/pick_and_place.toml",
            "--zenoh-config",
            &root()
                .join("config/zenoh/router.json5")
                .display()
                .to_string(),
            "--listen",
            &endpoint,
        ]),
    )
    .ready("mantis sim: serving");
    let status = exec.wait(RUN);
    let out = exec.stdout();
    let err = exec.stderr();
    assert!(
        status.success() && out.starts_with("SUCCESS"),
        "{status}\nstdout:\n{out}\nstderr:\n{err}"
    );
    assert!(
        err.contains("waiting for"),
        "exec said what it waited for: {err}"
    );
    assert!(!err.contains(".rs:"), "no source paths in messages: {err}");
}

/// `mantis exec` started while perception is not up yet (the sim and the planner are): it
/// says it waits for perception (`--wait-for-services`), perception starts while it waits,
/// and the run succeeds.
#[test]
fn exec_started_before_perception_waits_for_it_and_succeeds() {
    let rt = runtime();
    rt.block_on(async {
        let endpoint = free_endpoint();
        let _router = router_on(&endpoint).await;
        let client = |first: &[&str]| router_client(first, &endpoint);
        let _sim = start_sim(client(&[]));
        let _planner = start_planner(client(&[]));
        let mut exec = Mantis::start(
            "exec",
            &client(&[
                "exec",
                "trees/pick_and_place.xml",
                "--summary",
                // Longer than the default 10 s: perception comes up slowly on a loaded machine.
                "--wait-for-services",
                "60",
            ]),
        );
        let deadline = Instant::now() + START;
        while !exec.stderr().contains("waiting for perception") {
            assert!(
                exec.child.try_wait().unwrap().is_none(),
                "exec ended before saying it waits for perception: {}",
                exec.stderr()
            );
            assert!(
                Instant::now() < deadline,
                "exec never said it waits for perception: {}",
                exec.stderr()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        let waiting = exec.stderr();
        assert!(
            !waiting.contains("the robot") && !waiting.contains("the grasp planner"),
            "only perception is missing: {waiting}"
        );
        let _perception = start_perception(client(&[]));
        let status = exec.wait(RUN);
        let (out, err) = (exec.stdout(), exec.stderr());
        assert!(
            status.success() && out.starts_with("SUCCESS"),
            "{status}\nstdout:\n{out}\nstderr:\n{err}"
        );
        assert!(err.contains("all services are up"), "{err}");
        assert!(!err.contains("still no"), "{err}");
    });
}
