//! `mantis executor load|start|halt|status|swap … --connect ENDPOINT [--robot R] [--json]`:
//! a client of the execution server (`mantis exec --serve`, docs/execution-server.md). Sends
//! one command and prints the reply: what was done and where the server stands, the load's
//! problems with file:line:column (`--json`: the reply as one JSON object).
//!
//! Exit codes: 0 the command was carried out, 1 the server refused it (the reply says why),
//! 2 no server answered, the request was bad, or the options were.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use interfaces::executor::{ExecutorReply, LoadRequest, PlainRequest, ServerState, ServerStatus};

/// Arguments of `mantis executor`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The command to send.
    #[command(subcommand)]
    pub command: Command,
}

/// One command of the execution server.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Load a tree (refused while a run is going on): validated as `mantis check` does.
    Load(LoadArgs),
    /// Start the loaded tree; replies at once with the run id.
    Start(Common),
    /// Halt the running tree; replies once it is halted, with its final status.
    Halt(Common),
    /// Where the server stands: idle, loaded, running or finished (with the last run's status).
    Status(Common),
    /// Halt the running tree (if any), then load this one (and start it with --start).
    Swap(LoadArgs),
}

/// What `load` and `swap` send.
#[derive(Debug, clap::Args)]
pub struct LoadArgs {
    /// The tree file; its XML text is sent, and errors name it as given here.
    pub tree: PathBuf,
    /// Send the path instead of the text: the server reads the file (relative to its working
    /// directory), with its includes.
    #[arg(long)]
    pub path_on_server: bool,
    /// Run this tree of the file instead of its `main_tree_to_execute`.
    #[arg(long, value_name = "ID")]
    pub main_tree: Option<String>,
    /// Initial root blackboard entries: a JSON object of key to value (as for `mantis exec`).
    #[arg(long, value_name = "FILE.json")]
    pub blackboard_in: Option<PathBuf>,
    /// Set a root blackboard entry, after --blackboard-in (as for `mantis exec`). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Start the tree once it is loaded.
    #[arg(long)]
    pub start: bool,
    /// Connection and output options.
    #[command(flatten)]
    pub common: Common,
}

/// Options every command takes.
#[derive(Debug, clap::Args)]
pub struct Common {
    /// Zenoh session options; the server serves `mantis/<robot>/executor/<command>`.
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
    /// Print the reply as one JSON object (the fields of docs/execution-server.md).
    #[arg(long)]
    pub json: bool,
    /// Longest wait for the server to be reachable and for its reply, seconds (a halt waits
    /// for the tree's cleanups, a load may look for remote leaves).
    #[arg(long, value_name = "SECS", default_value = "60", value_parser = reply_timeout)]
    pub timeout: Duration,
}

fn reply_timeout(text: &str) -> Result<Duration, String> {
    let d = super::seconds_up_to_a_day("--timeout", text)?;
    if d.is_zero() {
        return Err("--timeout must be more than 0 seconds".into());
    }
    Ok(d)
}

/// How often the client looks for the server's liveliness token while it waits for it.
const LOOK_AGAIN: Duration = Duration::from_millis(100);

/// Runs `mantis executor`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (name, payload, common) = match &args.command {
        Command::Load(load) => ("load", load_payload(load)?, &load.common),
        Command::Swap(load) => ("swap", load_payload(load)?, &load.common),
        Command::Start(c) => ("start", plain_payload()?, c),
        Command::Halt(c) => ("halt", plain_payload()?, c),
        Command::Status(c) => ("status", plain_payload()?, c),
    };
    if !common.zenoh.reaches_other_processes() {
        anyhow::bail!(
            "give the Zenoh endpoint of the server with --connect ENDPOINT (or --listen, --zenoh-config)"
        );
    }
    let keys = common.zenoh.keys()?;
    let key = keys.executor_command(name);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    let reply = runtime.block_on(async {
        let session = common.zenoh.options().open().await?;
        let reply = send(&session, &key, payload, common.timeout).await;
        let _ = tokio::time::timeout(Duration::from_secs(5), session.close()).await;
        reply
    })?;
    runtime.shutdown_timeout(Duration::from_secs(5));
    if common.json {
        println!("{}", serde_json::to_string(&reply)?);
    } else {
        print!("{}", reply_text(&reply));
    }
    Ok(if reply.ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Waits (at most `timeout`) until the server's token on `key` is visible, sends the request
/// and decodes the reply.
async fn send(
    session: &interfaces::zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    timeout: Duration,
) -> anyhow::Result<ExecutorReply> {
    let deadline = Instant::now() + timeout;
    while !interfaces::service::is_alive(session, key, LOOK_AGAIN).await {
        if Instant::now() >= deadline {
            anyhow::bail!(
                "no execution server answers on `{key}` within {:.0} s (is `mantis exec --serve` running for this robot and reachable?)",
                timeout.as_secs_f64()
            );
        }
        tokio::time::sleep(LOOK_AGAIN).await;
    }
    let left = deadline.saturating_duration_since(Instant::now());
    let raw = interfaces::service::call_raw(session, key, payload, left.max(LOOK_AGAIN))
        .await
        .map_err(anyhow::Error::new)?;
    interfaces::codec::decode::<ExecutorReply>(&raw)
        .with_context(|| format!("the reply on `{key}` is not an executor reply"))
}

fn plain_payload() -> anyhow::Result<Vec<u8>> {
    Ok(interfaces::codec::encode(&PlainRequest::default())?)
}

/// The load request: the file's text (or its path), the main tree, the initial blackboard.
fn load_payload(args: &LoadArgs) -> anyhow::Result<Vec<u8>> {
    let shown = args.tree.display().to_string();
    let (xml, path) = if args.path_on_server {
        (None, Some(shown.clone()))
    } else {
        let text =
            std::fs::read_to_string(&args.tree).with_context(|| format!("cannot read {shown}"))?;
        (Some(text), None)
    };
    let blackboard = match &args.blackboard_in {
        Some(file) => super::initial_blackboard::read_json_object(file)
            .map_err(anyhow::Error::msg)?
            .into_iter()
            .collect(),
        None => Default::default(),
    };
    let request = LoadRequest {
        name: xml.is_some().then_some(shown),
        xml,
        path,
        main_tree: args.main_tree.clone(),
        blackboard,
        set: args.set.clone(),
        start: args.start,
        ..LoadRequest::default()
    };
    Ok(interfaces::codec::encode(&request)?)
}

/// The reply as text: the command and whether it was done, the problems, the server's state.
fn reply_text(reply: &ExecutorReply) -> String {
    let mut text = String::new();
    for d in &reply.diagnostics {
        text.push_str(d);
        text.push('\n');
    }
    for w in &reply.warnings {
        text.push_str(w);
        text.push('\n');
    }
    match (&reply.ok, &reply.error) {
        (true, _) => text.push_str(&format!("{}: ok\n", reply.command)),
        (false, error) => text.push_str(&format!(
            "{}: refused: {}\n",
            reply.command,
            error.as_deref().unwrap_or("no reason given")
        )),
    }
    text.push_str(&status_line(&reply.server));
    text.push('\n');
    text
}

/// One line: the state, the tree, the run and its status.
fn status_line(s: &ServerStatus) -> String {
    let tree = format!(
        "tree {} from {}",
        s.tree_id.as_deref().unwrap_or("?"),
        s.source.as_deref().unwrap_or("?")
    );
    let run = s
        .run_id
        .map_or_else(String::new, |id| format!("run {id}, "));
    let counts = format!(
        "{} ticks, {:.2} s",
        s.ticks.unwrap_or(0),
        s.elapsed_s.unwrap_or(0.0)
    );
    let recording = s
        .recording
        .as_deref()
        .map_or_else(String::new, |r| format!(", recorded to {r}"));
    match s.state {
        ServerState::Idle => "idle: nothing loaded".to_string(),
        ServerState::Loaded => format!("loaded: {tree}"),
        ServerState::Running => format!("running: {run}{tree}, {counts}{recording}"),
        ServerState::Finished => {
            let status = s.status.as_deref().unwrap_or("?");
            let halted = if s.halted { " (halted)" } else { "" };
            let reason = s
                .reason
                .as_deref()
                .map_or_else(String::new, |r| format!(": {r}"));
            format!("finished: {run}{tree}: {status}{halted}{reason}, {counts}{recording}")
        }
    }
}
