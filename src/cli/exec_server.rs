//! `mantis exec --serve`: the execution server. It keeps running and takes, over Zenoh queries
//! on `mantis/<robot>/executor/<command>` (docs/execution-server.md), `load` (XML text or a
//! path, a main tree, an initial blackboard), `start`, `halt`, `status` and `swap` (halt, then
//! load), with the CBOR messages of [`interfaces::executor`].
//!
//! Each load is validated as `mantis check` validates (the built-ins, the skills and the remote
//! leaves announced over Zenoh or in `--remote-models`); a tree that does not load is replied
//! to with its file:line:column problems and changes nothing. Each run is ticked on a thread
//! of its own, connected to the robot when its skills need it, published for monitors, recorded
//! (`--record`: one file per run, named with the run id) and served to Groot2 (`--groot2`)
//! while it runs. Commands are carried out one at a time; `status` is answered at any moment.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use executive::{
    LoadError, Observer, Registry, RemoteLeafModel, RunOptions, SubstitutionRules, Tree,
    TreeOptions, TreeSource,
};
use interfaces::Keys;
use interfaces::executor::{
    EXECUTOR_COMMANDS, EXECUTOR_PROTOCOL_VERSION, ExecutorReply, ExecutorRequest, LoadRequest,
    MAX_EXECUTOR_REQUEST_BYTES, ServerState, ServerStatus, bounded_lines,
};
use interfaces::service::ServiceFault;
use interfaces::zenoh::Session;
use interfaces::zenoh::query::Query;

use super::exec::Args;
use super::initial_blackboard::InitialBlackboard;

/// The name errors give XML text sent without one.
const DEFAULT_TEXT_NAME: &str = "<request>";
/// Longest wait for each step of the teardown that talks to Zenoh.
const TEARDOWN_TIMEOUT: Duration = Duration::from_secs(5);
/// Longest wait for a halted run to end (its cleanups: a skill retreating the arm, a remote
/// leaf acknowledging).
const HALT_TIMEOUT: Duration = Duration::from_secs(60);

/// Runs `mantis exec --serve` until SIGINT or SIGTERM: exit 0, or 2 when it cannot start.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let keys = args.zenoh.keys()?;
    let (runtime, mut signals) = super::runtime_with_stop_signals(2)?;
    let served = runtime.block_on(async {
        let config = ServerConfig::from_args(&args)?;
        let session = args.zenoh.options().open().await?;
        if !args.zenoh.reaches_other_processes() {
            eprintln!(
                "warning: mantis exec --serve: the session neither listens nor connects; only this process can reach the server (give --listen, --connect or --zenoh-config)"
            );
        }
        let server = Arc::new(Server::new(config, session.clone(), keys.clone()));
        if let Some(path) = &args.tree {
            let initial = InitialBlackboard::from_args(&args.set, args.blackboard_in.as_deref())
                .map_err(anyhow::Error::msg)?;
            let spec = LoadSpec {
                source: TreeSource::file(path),
                initial,
            };
            let answer = server.load_spec(&mut *server.slot.lock().await, spec).await;
            if !answer.ok {
                for d in &answer.diagnostics {
                    eprintln!("{d}");
                }
                anyhow::bail!("{}", answer.error.unwrap_or_default());
            }
        }
        let serving = serve(&server, &session, &keys, &mut signals).await;
        server.shut_down().await;
        let _ = tokio::time::timeout(TEARDOWN_TIMEOUT, session.close()).await;
        serving
    });
    runtime.shutdown_timeout(TEARDOWN_TIMEOUT);
    served.map(|()| ExitCode::SUCCESS)
}

/// Declares the queryable and the commands' liveliness tokens, answers queries until a stop
/// signal.
async fn serve(
    server: &Arc<Server>,
    session: &Session,
    keys: &Keys,
    signals: &mut super::stop_signal::StopSignals,
) -> anyhow::Result<()> {
    let key = keys.executor_commands();
    let queryable = session
        .declare_queryable(key.clone())
        .await
        .map_err(|e| anyhow::anyhow!("cannot declare the queryable `{key}`: {e}"))?;
    let mut tokens = Vec::new();
    for command in EXECUTOR_COMMANDS {
        let at = keys.executor_command(command);
        tokens.push(
            session
                .liveliness()
                .declare_token(at.clone())
                .await
                .map_err(|e| anyhow::anyhow!("cannot declare the liveliness token `{at}`: {e}"))?,
        );
    }
    println!(
        "mantis exec --serve: serving mantis/{}/executor/{{{}}}",
        keys.robot(),
        EXECUTOR_COMMANDS.join(",")
    );
    loop {
        tokio::select! {
            query = queryable.recv_async() => {
                let Ok(query) = query else { return Ok(()) };
                let server = Arc::clone(server);
                tokio::spawn(async move { server.answer(query).await });
            }
            signal = signals.next() => {
                eprintln!("mantis exec --serve: {signal}: halting any run and stopping");
                return Ok(());
            }
        }
    }
}

/// What `mantis exec`'s options fix for every load and run.
struct ServerConfig {
    remote: super::remote_leaves::RemoteLeafArgs,
    remote_from_file: Vec<RemoteLeafModel>,
    discover: bool,
    substitutions: Option<SubstitutionRules>,
    clock: super::exec_robot::ClockChoice,
    wait_for_services: Duration,
    tick_period: Option<Duration>,
    record: Option<PathBuf>,
    foxglove_port: Option<u16>,
    groot2: super::groot2::Groot2Args,
}

impl ServerConfig {
    fn from_args(args: &Args) -> anyhow::Result<Self> {
        let substitutions = match &args.mock {
            Some(path) => Some(SubstitutionRules::from_file(path).map_err(anyhow::Error::msg)?),
            None => None,
        };
        let reaches = args.zenoh.reaches_other_processes();
        Ok(Self {
            remote: args.remote.clone(),
            remote_from_file: super::remote_leaves::models_file(&args.remote)?,
            discover: reaches,
            substitutions,
            clock: args.clock,
            wait_for_services: if reaches {
                args.wait_for_services
            } else {
                Duration::ZERO
            },
            tick_period: args.tick_period_ms.map(Duration::from_millis),
            record: args.record.clone(),
            foxglove_port: args.foxglove.then_some(args.foxglove_port),
            groot2: args.groot2.clone(),
        })
    }

    fn tree_options(&self) -> TreeOptions {
        match &self.substitutions {
            Some(rules) => TreeOptions::default().with_substitutions(rules.clone()),
            None => TreeOptions::default(),
        }
    }

    /// The recording of run `run_id`: `--record`'s name with `-run<id>` before the extension.
    fn recording(&self, run_id: u64) -> Option<PathBuf> {
        self.record
            .as_deref()
            .map(|path| recording_path(path, run_id))
    }
}

/// `runs.mcap` → `runs-run3.mcap`.
fn recording_path(base: &Path, run_id: u64) -> PathBuf {
    let stem = base
        .file_stem()
        .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
    let extension = base
        .extension()
        .map_or_else(|| "mcap".into(), |s| s.to_string_lossy().into_owned());
    base.with_file_name(format!("{stem}-run{run_id}.{extension}"))
}

/// What a load fixed: where the tree comes from and its initial blackboard.
#[derive(Clone)]
struct LoadSpec {
    source: TreeSource,
    initial: InitialBlackboard,
}

/// A loaded tree not started yet, with the registry and options that loaded it.
struct Prepared {
    tree: Tree,
    registry: Registry,
    options: TreeOptions,
}

/// Why a load failed.
enum LoadFailure {
    /// The tree does not load: every problem.
    Tree(LoadError),
    /// The initial blackboard does not fit the tree.
    Blackboard(String),
}

impl super::remote_leaves::AwaitsNodes for LoadFailure {
    fn load_errors(&self) -> &[LoadError] {
        match self {
            LoadFailure::Tree(e) => std::slice::from_ref(e),
            LoadFailure::Blackboard(_) => &[],
        }
    }
}

/// The refusal of a command that arrives while the server stops.
const STOPPING: &str = "the server is stopping; no tree loads or starts";

/// The run going on (or just ended).
struct ActiveRun {
    id: u64,
    halt: Option<tokio::sync::oneshot::Sender<()>>,
    /// Resolves when the run has ended (its status recorded).
    done: Option<tokio::sync::oneshot::Receiver<()>>,
    /// Set when the run's outcome is in the status.
    ended: Arc<AtomicBool>,
}

/// What the commands work on, one command at a time.
#[derive(Default)]
struct Slot {
    spec: Option<LoadSpec>,
    fresh: Option<Prepared>,
    run: Option<ActiveRun>,
    /// The server is stopping: its last run halted, no run starts any more (a command that
    /// was still waiting for the slot would start one that nobody halts).
    stopping: bool,
}

/// The status `status` replies with, and the counters of the run going on.
struct Shared {
    status: ServerStatus,
    live: Option<(Arc<AtomicU64>, Instant)>,
}

impl Shared {
    fn snapshot(&self) -> ServerStatus {
        let mut status = self.status.clone();
        if let Some((ticks, started)) = &self.live {
            status.ticks = Some(ticks.load(Ordering::Relaxed));
            status.elapsed_s = Some(started.elapsed().as_secs_f64());
        }
        status
    }
}

struct Server {
    config: ServerConfig,
    session: Session,
    keys: Keys,
    slot: tokio::sync::Mutex<Slot>,
    shared: Arc<Mutex<Shared>>,
    next_run: AtomicU64,
}

/// A reply before the server's state is added.
struct Answer {
    ok: bool,
    error: Option<String>,
    diagnostics: Vec<String>,
    warnings: Vec<String>,
}

impl Answer {
    fn ok() -> Self {
        Self {
            ok: true,
            error: None,
            diagnostics: Vec::new(),
            warnings: Vec::new(),
        }
    }

    fn refused(error: impl Into<String>) -> Self {
        Self {
            ok: false,
            error: Some(error.into()),
            ..Self::ok()
        }
    }
}

impl Server {
    fn new(config: ServerConfig, session: Session, keys: Keys) -> Self {
        Self {
            config,
            session,
            keys,
            slot: tokio::sync::Mutex::new(Slot::default()),
            shared: Arc::new(Mutex::new(Shared {
                status: ServerStatus::idle(),
                live: None,
            })),
            next_run: AtomicU64::new(1),
        }
    }

    fn status(&self) -> ServerStatus {
        self.shared
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .snapshot()
    }

    fn set_status(&self, f: impl FnOnce(&mut Shared)) {
        f(&mut self.shared.lock().unwrap_or_else(|p| p.into_inner()));
    }

    /// Decodes and carries out one query, and replies: a bad request with an error reply
    /// (a [`ServiceFault`]), every other with an [`ExecutorReply`].
    async fn answer(&self, query: Query) {
        let command = query
            .key_expr()
            .as_str()
            .rsplit('/')
            .next()
            .unwrap_or_default()
            .to_string();
        let decoded = match query.payload() {
            Some(p) if p.len() > MAX_EXECUTOR_REQUEST_BYTES => Err(format!(
                "a {} byte request; at most {MAX_EXECUTOR_REQUEST_BYTES} (send a large tree as a `path` on the server)",
                p.len()
            )),
            Some(p) => ExecutorRequest::decode(&command, &p.to_bytes()),
            None => ExecutorRequest::decode(&command, &[]),
        };
        let sent = match decoded {
            Ok(request) => {
                let reply = self.carry_out(request).await;
                match interfaces::codec::encode(&reply) {
                    Ok(bytes) => query.reply(query.key_expr().clone(), bytes).await,
                    Err(e) => query.reply_err(e.to_string().into_bytes()).await,
                }
            }
            Err(message) => {
                let fault = ServiceFault {
                    bad_request: true,
                    message: format!("{}: {message}", query.key_expr()),
                };
                eprintln!("mantis exec --serve: bad request: {}", fault.message);
                let bytes = interfaces::codec::encode(&fault)
                    .unwrap_or_else(|e| e.to_string().into_bytes());
                query.reply_err(bytes).await
            }
        };
        if let Err(e) = sent {
            eprintln!("warning: mantis exec --serve: cannot reply on `{command}`: {e}");
        }
    }

    /// Carries out one decoded request.
    async fn carry_out(&self, request: ExecutorRequest) -> ExecutorReply {
        let command = request.command();
        let answer = match request {
            ExecutorRequest::Status => Answer::ok(),
            ExecutorRequest::Load(load) => {
                let mut slot = self.slot.lock().await;
                match running(&slot) {
                    _ if slot.stopping => Answer::refused(STOPPING),
                    Some(id) => Answer::refused(format!(
                        "run {id} is going on; halt it first, or use swap (halt, then load)"
                    )),
                    None => self.load_and_maybe_start(&mut slot, load).await,
                }
            }
            ExecutorRequest::Swap(load) => {
                let mut slot = self.slot.lock().await;
                if slot.stopping {
                    Answer::refused(STOPPING)
                } else {
                    match self.halt(&mut slot).await {
                        Ok(()) => self.load_and_maybe_start(&mut slot, load).await,
                        Err(e) => Answer::refused(format!("{e}; nothing loaded")),
                    }
                }
            }
            ExecutorRequest::Start => {
                let mut slot = self.slot.lock().await;
                self.start(&mut slot).await
            }
            ExecutorRequest::Halt => {
                let mut slot = self.slot.lock().await;
                match running(&slot) {
                    Some(_) => match self.halt(&mut slot).await {
                        Ok(()) => Answer::ok(),
                        Err(e) => Answer::refused(e),
                    },
                    None => Answer::refused(format!(
                        "nothing is running (the server is {})",
                        self.status().state.as_str()
                    )),
                }
            }
        };
        ExecutorReply {
            v: EXECUTOR_PROTOCOL_VERSION,
            command: command.to_string(),
            ok: answer.ok,
            error: answer.error,
            diagnostics: bounded_lines(answer.diagnostics),
            warnings: bounded_lines(answer.warnings),
            server: self.status(),
        }
    }

    async fn load_and_maybe_start(&self, slot: &mut Slot, load: LoadRequest) -> Answer {
        let start = load.start;
        let mut answer = self.load(slot, load).await;
        if answer.ok && start {
            let started = self.start(slot).await;
            answer.ok = started.ok;
            answer.error = started.error;
        }
        answer
    }

    /// Loads the request's tree into `slot` (nothing changes when it does not load).
    async fn load(&self, slot: &mut Slot, load: LoadRequest) -> Answer {
        let initial = match InitialBlackboard::from_request(&load.blackboard, &load.set) {
            Ok(initial) => initial,
            Err(e) => return Answer::refused(e),
        };
        let source = match (load.xml, load.path) {
            (Some(xml), _) => TreeSource::text(
                xml,
                load.name.unwrap_or_else(|| DEFAULT_TEXT_NAME.to_string()),
            ),
            (None, Some(path)) => TreeSource::file(path),
            (None, None) => return Answer::refused("no tree: give `xml` or `path`"),
        };
        let source = match load.main_tree {
            Some(id) => source.with_main_tree(id),
            None => source,
        };
        self.load_spec(slot, LoadSpec { source, initial }).await
    }

    /// Loads `spec` into `slot` (nothing changes when it does not load).
    async fn load_spec(&self, slot: &mut Slot, spec: LoadSpec) -> Answer {
        match self.prepare(&spec).await {
            Ok(prepared) => {
                let warnings = prepared
                    .tree
                    .load_warnings()
                    .iter()
                    .map(|w| format!("{}:{}:{}: warning: {}", w.file, w.line, w.column, w.message))
                    .collect();
                let tree_id = prepared.tree.tree_id().to_string();
                let name = spec.source.name();
                println!(
                    "mantis exec --serve: loaded {tree_id} from {name} ({} nodes)",
                    prepared.tree.len()
                );
                slot.spec = Some(spec);
                slot.fresh = Some(prepared);
                self.set_status(|s| {
                    s.live = None;
                    s.status = ServerStatus {
                        state: ServerState::Loaded,
                        tree_id: Some(tree_id),
                        source: Some(name),
                        ..ServerStatus::idle()
                    };
                });
                Answer {
                    warnings,
                    ..Answer::ok()
                }
            }
            Err(LoadFailure::Tree(e)) => {
                let count = e.diagnostics.len();
                let mut answer = Answer::refused(format!(
                    "{}: {count} problem(s); not loaded",
                    spec.source.name()
                ));
                answer.diagnostics = e.diagnostics.iter().map(ToString::to_string).collect();
                answer
            }
            Err(LoadFailure::Blackboard(e)) => Answer::refused(e),
        }
    }

    /// Loads `spec` with the built-ins, the skills and the remote leaves, its blackboard
    /// written.
    async fn prepare(&self, spec: &LoadSpec) -> Result<Prepared, LoadFailure> {
        let options = self.config.tree_options();
        let load = |registry: &Registry| {
            let mut tree = registry
                .load_source(&spec.source, &options)
                .map_err(LoadFailure::Tree)?;
            spec.initial
                .apply(&mut tree)
                .map_err(LoadFailure::Blackboard)?;
            Ok(tree)
        };
        let (registry, loaded) = super::remote_leaves::load_known_first(
            &self.config.remote,
            &self.config.remote_from_file,
            &self.session,
            &self.keys,
            "mantis exec --serve",
            self.config.discover,
            load,
        )
        .await;
        loaded.map(|tree| Prepared {
            tree,
            registry,
            options,
        })
    }

    /// Starts the loaded tree in a task of its own; refused while a run goes on or when
    /// nothing is loaded.
    async fn start(&self, slot: &mut Slot) -> Answer {
        if slot.stopping {
            return Answer::refused(STOPPING);
        }
        if let Some(id) = running(slot) {
            return Answer::refused(format!(
                "run {id} is going on; halt it first, or use swap (halt, then load)"
            ));
        }
        let Some(spec) = slot.spec.clone() else {
            return Answer::refused("nothing is loaded; load a tree first");
        };
        let prepared = match slot.fresh.take() {
            Some(prepared) => prepared,
            // A tree that ran is loaded again: a fresh blackboard, a fresh check.
            None => match self.prepare(&spec).await {
                Ok(prepared) => prepared,
                Err(LoadFailure::Tree(e)) => {
                    let mut answer = Answer::refused(format!(
                        "{} no longer loads; not started",
                        spec.source.name()
                    ));
                    answer.diagnostics = e.diagnostics.iter().map(ToString::to_string).collect();
                    return answer;
                }
                Err(LoadFailure::Blackboard(e)) => return Answer::refused(e),
            },
        };
        let id = self.next_run.load(Ordering::Relaxed);
        let recording = self.config.recording(id);
        if let Some(path) = recording.as_ref().filter(|p| p.exists()) {
            slot.fresh = Some(prepared);
            return Answer::refused(format!(
                "the recording of run {id}, {}, exists already; move it away, or start the server with another --record name",
                path.display()
            ));
        }
        self.next_run.fetch_add(1, Ordering::Relaxed);
        let ticks = Arc::new(AtomicU64::new(0));
        let tree_id = prepared.tree.tree_id().to_string();
        self.set_status(|s| {
            s.live = Some((Arc::clone(&ticks), Instant::now()));
            s.status = ServerStatus {
                state: ServerState::Running,
                tree_id: Some(tree_id.clone()),
                source: Some(spec.source.name()),
                run_id: Some(id),
                status: Some("RUNNING".into()),
                recording: recording.as_ref().map(|p| p.display().to_string()),
                ..ServerStatus::idle()
            };
        });
        let (halt, halted_rx) = tokio::sync::oneshot::channel();
        let run = RunTask {
            id,
            spec,
            ticks,
            recording,
            session: self.session.clone(),
            keys: self.keys.clone(),
            shared: Arc::clone(&self.shared),
            ended: Arc::new(AtomicBool::new(false)),
            clock: self.config.clock,
            wait_for_services: self.config.wait_for_services,
            tick_period: self.config.tick_period,
            foxglove_port: self.config.foxglove_port,
            groot2: self.config.groot2.clone(),
        };
        let ended = Arc::clone(&run.ended);
        let (done_tx, done) = tokio::sync::oneshot::channel();
        // A thread and a runtime of its own per run: a tree is `Send` but not `Sync`, and the
        // monitor publisher holds a `&Tree` across awaits, so the run cannot be a task of the
        // server's runtime; Zenoh needs a multi-threaded runtime under it.
        let spawned = std::thread::Builder::new()
            .name(format!("run-{id}"))
            .spawn(move || {
                match tokio::runtime::Builder::new_multi_thread()
                    .worker_threads(1)
                    .enable_all()
                    .build()
                {
                    Ok(runtime) => {
                        let (shared, ended, ticks) = (
                            Arc::clone(&run.shared),
                            Arc::clone(&run.ended),
                            Arc::clone(&run.ticks),
                        );
                        let ran = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            runtime.block_on(run.run(prepared, halted_rx));
                        }));
                        if let Err(panic) = ran {
                            let message = panic
                                .downcast_ref::<&str>()
                                .map(|s| s.to_string())
                                .or_else(|| panic.downcast_ref::<String>().cloned())
                                .unwrap_or_else(|| "no message".into());
                            eprintln!("mantis exec --serve: run {id} panicked: {message}");
                            record_end(
                                &shared,
                                &ended,
                                id,
                                RunEnd {
                                    status: executive::NodeStatus::Failure,
                                    reason: Some(format!("the run's thread panicked: {message}")),
                                    halted: false,
                                    ticks: ticks.load(Ordering::Relaxed),
                                    elapsed_s: 0.0,
                                    recording: None,
                                },
                            );
                        }
                        runtime.shutdown_timeout(TEARDOWN_TIMEOUT);
                    }
                    Err(e) => run.record_end(RunEnd {
                        status: executive::NodeStatus::Failure,
                        reason: Some(format!("cannot start the run's async runtime: {e}")),
                        halted: false,
                        ticks: 0,
                        elapsed_s: 0.0,
                        recording: None,
                    }),
                }
                let _ = done_tx.send(());
            });
        if let Err(e) = spawned {
            self.set_status(|s| {
                s.live = None;
                s.status.state = ServerState::Finished;
                s.status.status = Some("FAILURE".into());
                s.status.reason = Some(format!("cannot start a thread for the run: {e}"));
            });
            return Answer::refused(format!("cannot start a thread for run {id}: {e}"));
        }
        println!("mantis exec --serve: started run {id} of {tree_id}");
        slot.run = Some(ActiveRun {
            id,
            halt: Some(halt),
            done: Some(done),
            ended,
        });
        Answer::ok()
    }

    /// Halts the run going on (if any) and waits until it has ended, at most `HALT_TIMEOUT`:
    /// a run whose cleanups take longer stays the run going on, and the error says so.
    async fn halt(&self, slot: &mut Slot) -> Result<(), String> {
        let Some(run) = slot.run.as_mut() else {
            return Ok(());
        };
        if let Some(halt) = run.halt.take() {
            let _ = halt.send(());
        }
        if let Some(done) = run.done.as_mut() {
            match tokio::time::timeout(HALT_TIMEOUT, done).await {
                Err(_) => {
                    return Err(format!(
                        "run {} did not halt within {} s (a cleanup is still going on); ask again, or stop the server",
                        run.id,
                        HALT_TIMEOUT.as_secs()
                    ));
                }
                Ok(Err(_)) => eprintln!(
                    "warning: mantis exec --serve: run {}: its thread ended without its outcome",
                    run.id
                ),
                Ok(Ok(())) => {}
            }
        }
        slot.run = None;
        Ok(())
    }

    /// Halts the run going on before the server stops; no run starts after it.
    async fn shut_down(&self) {
        let mut slot = self.slot.lock().await;
        slot.stopping = true;
        if let Err(e) = self.halt(&mut slot).await {
            eprintln!("warning: mantis exec --serve: stopping anyway: {e}");
        }
    }
}

/// The id of the run going on, if one is.
fn running(slot: &Slot) -> Option<u64> {
    slot.run
        .as_ref()
        .filter(|run| !run.ended.load(Ordering::Acquire))
        .map(|run| run.id)
}

/// Counts the ticks of a run for `status`.
struct TickCounter(Arc<AtomicU64>);

impl Observer for TickCounter {
    fn on_tick_end(&mut self) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
}

/// How a run ended.
struct RunEnd {
    status: executive::NodeStatus,
    reason: Option<String>,
    halted: bool,
    ticks: u64,
    elapsed_s: f64,
    recording: Option<PathBuf>,
}

/// One run, ticked on its own thread.
struct RunTask {
    id: u64,
    spec: LoadSpec,
    ticks: Arc<AtomicU64>,
    recording: Option<PathBuf>,
    session: Session,
    keys: Keys,
    shared: Arc<Mutex<Shared>>,
    ended: Arc<AtomicBool>,
    clock: super::exec_robot::ClockChoice,
    wait_for_services: Duration,
    tick_period: Option<Duration>,
    foxglove_port: Option<u16>,
    groot2: super::groot2::Groot2Args,
}

impl RunTask {
    /// Connects the tree to the robot (when its skills need it), attaches the telemetry, ticks
    /// until the tree completes or `halt` fires, and records the outcome in the status.
    async fn run(self, prepared: Prepared, halt: tokio::sync::oneshot::Receiver<()>) {
        let halted = AtomicBool::new(false);
        let halt = async {
            // A dropped sender (the server stopping) halts too.
            let _ = halt.await;
            halted.store(true, Ordering::Relaxed);
        };
        let started = Instant::now();
        let (outcome, recording) = self.run_until(prepared, halt).await;
        let halted = halted.load(Ordering::Relaxed);
        let (status, reason, ticks) = match &outcome {
            Ok(o) if halted && o.status == executive::NodeStatus::Failure => (
                o.status,
                Some("halted (executor/halt or swap) before the tree completed".to_string()),
                o.ticks,
            ),
            Ok(o) => (o.status, o.reason.clone(), o.ticks),
            Err(e) => (executive::NodeStatus::Failure, Some(format!("{e:#}")), 0),
        };
        match &reason {
            Some(r) => println!(
                "mantis exec --serve: run {}: {status}: {r}, {ticks} ticks",
                self.id
            ),
            None => println!(
                "mantis exec --serve: run {}: {status}, {ticks} ticks",
                self.id
            ),
        }
        self.record_end(RunEnd {
            status,
            reason,
            halted,
            ticks,
            elapsed_s: started.elapsed().as_secs_f64(),
            recording,
        });
    }

    /// Puts how the run ended in the status and marks it ended.
    fn record_end(&self, end: RunEnd) {
        record_end(&self.shared, &self.ended, self.id, end);
    }

    /// The run itself; its outcome (or why it could not run) and the recording it wrote.
    async fn run_until(
        &self,
        prepared: Prepared,
        halt: impl std::future::Future<Output = ()>,
    ) -> (anyhow::Result<executive::RunOutcome>, Option<PathBuf>) {
        let mut halt = std::pin::pin!(halt);
        let Prepared {
            tree,
            registry,
            options,
        } = prepared;
        // Connecting to the robot may wait for its services: a halt cancels the wait.
        let connected = tokio::select! {
            c = self.connect(tree, &registry, &options) => c,
            () = &mut halt => {
                return (Err(anyhow::anyhow!("halted before the tree started")), None);
            }
        };
        let (mut tree, robot) = match connected {
            Ok(c) => c,
            Err(e) => return (Err(e), None),
        };
        let telemetry = match super::telemetry::attach(
            "mantis exec --serve",
            &self.session,
            &self.keys,
            &registry,
            &mut tree,
            self.recording.as_deref(),
            self.foxglove_port,
            &self.groot2,
        )
        .await
        {
            Ok(t) => t,
            Err(e) => return (Err(e.context("cannot start the run's telemetry")), None),
        };
        tree.attach_observer(Box::new(TickCounter(Arc::clone(&self.ticks))));
        let run_options = RunOptions {
            tick_period: self.tick_period,
        };
        let outcome = tree.run_until(run_options, halt).await;
        super::telemetry::finish(
            "mantis exec --serve",
            telemetry,
            &outcome,
            tree.clock().now(),
        )
        .await;
        drop(robot);
        (Ok(outcome), self.recording.clone())
    }

    /// The tree connected to the robot when its skills need it (loaded again with the
    /// skills' resources and the robot's clock), its blackboard written.
    async fn connect(
        &self,
        tree: Tree,
        registry: &Registry,
        options: &TreeOptions,
    ) -> anyhow::Result<(Tree, Option<super::exec_robot::RobotConnection>)> {
        let (mut tree, robot) = super::exec_robot::connect_source(
            self.clock,
            &self.session,
            &self.keys,
            tree,
            registry,
            &self.spec.source,
            options,
            self.wait_for_services,
        )
        .await?;
        self.spec
            .initial
            .apply(&mut tree)
            .map_err(anyhow::Error::msg)?;
        Ok((tree, robot))
    }
}

/// Puts how run `id` ended in the status (unless another run is the server's now) and marks
/// it ended.
fn record_end(shared: &Mutex<Shared>, ended: &AtomicBool, id: u64, end: RunEnd) {
    let mut shared = shared.lock().unwrap_or_else(|p| p.into_inner());
    if shared.status.run_id == Some(id) {
        shared.live = None;
        let status = &mut shared.status;
        status.state = ServerState::Finished;
        status.status = Some(end.status.as_str().to_string());
        status.reason = end.reason;
        status.halted = end.halted;
        status.ticks = Some(end.ticks);
        status.elapsed_s = Some(end.elapsed_s);
        status.recording = end.recording.map(|p| p.display().to_string());
    }
    ended.store(true, Ordering::Release);
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use clap::Parser as _;

    #[derive(clap::Parser)]
    struct Command {
        #[command(flatten)]
        exec: Args,
    }

    /// Once the server has stopped its last run, every command that would load or start a
    /// tree (an answer task spawned before the stop signal and carried out after it) is
    /// refused, so no run outlives the server unhalted.
    #[test]
    fn no_run_starts_once_the_server_is_stopping() {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .unwrap();
        runtime.block_on(async {
            let args = Command::try_parse_from(["exec", "--serve", "--robot", "stopping"])
                .unwrap()
                .exec;
            let session = args.zenoh.options().open().await.unwrap();
            let keys = args.zenoh.keys().unwrap();
            let server = Server::new(ServerConfig::from_args(&args).unwrap(), session, keys);
            let spec = LoadSpec {
                source: TreeSource::text(
                    r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sleep msec="50"/></BehaviorTree></root>"#,
                    "sleep.xml",
                ),
                initial: InitialBlackboard::default(),
            };
            let loaded = server.load_spec(&mut *server.slot.lock().await, spec).await;
            assert!(loaded.ok, "{:?}", loaded.error);
            server.shut_down().await;
            let load = || LoadRequest {
                xml: Some(
                    r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sleep msec="50"/></BehaviorTree></root>"#
                        .into(),
                ),
                start: true,
                ..LoadRequest::default()
            };
            for request in [
                ExecutorRequest::Start,
                ExecutorRequest::Load(load()),
                ExecutorRequest::Swap(load()),
            ] {
                let command = request.command();
                let reply = server.carry_out(request).await;
                assert!(!reply.ok, "{command}");
                assert_eq!(reply.error.as_deref(), Some(STOPPING), "{command}");
                assert!(server.slot.lock().await.run.is_none(), "{command}");
            }
        });
    }

    #[test]
    fn each_run_records_to_its_own_file() {
        assert_eq!(
            recording_path(Path::new("out/runs.mcap"), 3),
            PathBuf::from("out/runs-run3.mcap")
        );
        assert_eq!(
            recording_path(Path::new("runs"), 12),
            PathBuf::from("runs-run12.mcap")
        );
    }
}
