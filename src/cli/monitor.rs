//! `mantis monitor [--connect ENDPOINT] [--robot NAME] [--plain] [--zenoh-config FILE]`: watch
//! a running executive over Zenoh.
//!
//! The monitor subscribes to the executive's transitions, blackboard changes and outcome, to
//! the perceived objects and the grasp plans, and watches the executive's liveliness token:
//! each time an executive appears (a new run, or the executive restarted) it queries the
//! tree's structure and then where the run stands (`executive/state`: every node's status and
//! the blackboard), so a monitor joining mid-run starts from the current state without a gap.
//! It only subscribes and queries, so it works under the read-only configuration
//! `config/zenoh/monitor.json5`. While no executive is heard of, it says so every few seconds
//! (on stderr with `--plain`, in the header otherwise), telling a missing connection from a
//! missing executive.

mod plain;
mod state;
mod tui;

use std::io::{IsTerminal as _, Write as _};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use interfaces::zenoh::Session;
use interfaces::zenoh::sample::{Sample, SampleKind};
use interfaces::{Keys, RunSnapshot, TreeStructure, codec};
use serde::de::DeserializeOwned;
use tokio::sync::mpsc::UnboundedSender;

use state::{Event, RunState};

/// Arguments of `mantis monitor`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Zenoh session options (`--connect` to the executive's `--listen` endpoint).
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
    /// Print one line per event instead of the terminal UI (for scripts, logs and output that
    /// is not a terminal).
    #[arg(long, long_help = PLAIN_HELP)]
    pub plain: bool,
    /// With --plain, print blackboard values whole (by default a value longer than 120 bytes
    /// is cut, followed by `... bytes=N`).
    #[arg(long, requires = "plain")]
    pub full: bool,
    /// Exit after the first run outcome: 0 when the run succeeded, 1 when it failed.
    #[arg(long)]
    pub until_outcome: bool,
}

/// The long help of `--plain`: the line format (`plain.rs` documents it in full).
const PLAIN_HELP: &str = "Print one line per event instead of the terminal UI (for scripts, \
logs and output that is not a terminal). Each line is a word naming the event and name=value \
fields (strings as JSON strings): alive, gone, structure (then one node line per node), state \
(where a run stood when the monitor joined; then status and blackboard lines), transition, gap \
(transitions lost), blackboard, call, scene, plan, outcome, undecodable. Blackboard values \
longer than 120 bytes are cut (`... bytes=N`) unless --full. README, \"Watching and \
recording\", shows the commands.";

/// How long the monitor waits for an executive before it says so; the wait before each
/// further notice doubles, up to [`WAITING_NOTICE_MAX`].
const WAITING_NOTICE: Duration = Duration::from_secs(3);

/// The longest wait between two notices.
const WAITING_NOTICE_MAX: Duration = Duration::from_secs(60);

/// Runs `mantis monitor`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let keys = args.zenoh.keys()?;
    let terminal = std::io::stdout().is_terminal() && std::io::stdin().is_terminal();
    let tui = !args.plain;
    if tui && !terminal {
        eprintln!(
            "error: the terminal UI of `mantis monitor` needs a terminal, and {} is not one \
             (a pipe, a file or no terminal at all); use --plain for one line per event",
            if std::io::stdout().is_terminal() {
                "stdin"
            } else {
                "stdout"
            }
        );
        return Ok(ExitCode::from(2));
    }
    let values = if args.full {
        plain::Values::Full
    } else {
        plain::Values::Shortened
    };
    let endpoints = args.zenoh.connect.clone();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(async {
        let session = args.zenoh.options().open().await?;
        let (events, received) = tokio::sync::mpsc::unbounded_channel();
        let _watch = watch(&session, &keys, events, endpoints).await?;
        let code = if args.plain {
            print_plain(received, args.until_outcome, values).await?
        } else {
            tui::show(received, &keys, args.until_outcome).await?
        };
        session
            .close()
            .await
            .map_err(|e| anyhow::anyhow!("cannot close the Zenoh session: {e}"))?;
        Ok(code)
    })
}

/// Prints every event until Ctrl-C (or the outcome, with `--until-outcome`).
async fn print_plain(
    mut received: tokio::sync::mpsc::UnboundedReceiver<Event>,
    until_outcome: bool,
    values: plain::Values,
) -> anyhow::Result<ExitCode> {
    let mut state = RunState::default();
    let stdout = std::io::stdout();
    loop {
        let event = tokio::select! {
            e = received.recv() => e,
            _ = tokio::signal::ctrl_c() => None,
        };
        let Some(event) = event else {
            return Ok(ExitCode::SUCCESS);
        };
        if matches!(&event, Event::Structure(s) if state.structure.as_ref().is_some_and(|o| o.run_id == s.run_id))
        {
            continue;
        }
        // A monitor that saw the run from its start learns nothing from the snapshot.
        let known = matches!(&event, Event::Snapshot(s)
            if state.run_id == Some(s.run_id) && state.saw_start);
        let lost = state.apply(&event);
        if known {
            continue;
        }
        if let Event::Waiting(why) = &event {
            // stdout keeps its line format; the notice is for the person watching.
            eprintln!("mantis monitor: {why}");
            continue;
        }
        let mut out = stdout.lock();
        plain::write_event(&mut out, &event, lost, &state, values)
            .context("cannot write to stdout")?;
        out.flush().context("cannot write to stdout")?;
        if let (true, Event::Outcome(o)) = (until_outcome, &event) {
            return Ok(outcome_code(o.status));
        }
    }
}

fn outcome_code(status: interfaces::NodeStatus) -> ExitCode {
    match status {
        interfaces::NodeStatus::Failure => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    }
}

/// The subscriptions that feed the monitor; dropping it stops them.
struct Watch {
    _subscribers: Vec<interfaces::zenoh::pubsub::Subscriber<()>>,
    _alive: interfaces::zenoh::pubsub::Subscriber<()>,
    fetcher: tokio::task::JoinHandle<()>,
    notices: tokio::task::JoinHandle<()>,
}

impl Drop for Watch {
    fn drop(&mut self) {
        self.fetcher.abort();
        self.notices.abort();
    }
}

fn decoded<T: DeserializeOwned + 'static>(
    events: UnboundedSender<Event>,
    wrap: fn(T) -> Event,
) -> impl Fn(Sample) + Send + Sync + 'static {
    move |sample: Sample| {
        let event = match codec::decode_zbytes::<T>(sample.payload()) {
            Ok(v) => wrap(v),
            Err(e) => Event::Undecodable {
                key: sample.key_expr().as_str().to_owned(),
                error: e.to_string(),
            },
        };
        let _ = events.send(event);
    }
}

async fn subscribe(
    session: &Session,
    key: String,
    callback: impl Fn(Sample) + Send + Sync + 'static,
) -> anyhow::Result<interfaces::zenoh::pubsub::Subscriber<()>> {
    session
        .declare_subscriber(key.clone())
        .callback(callback)
        .await
        .map_err(|e| anyhow::anyhow!("cannot subscribe to `{key}`: {e}"))
}

/// Subscribes to everything the monitor shows and queries the structure whenever an
/// executive appears.
async fn watch(
    session: &Session,
    keys: &Keys,
    events: UnboundedSender<Event>,
    endpoints: Vec<String>,
) -> anyhow::Result<Watch> {
    let e = || events.clone();
    let subscribers = vec![
        subscribe(
            session,
            keys.executive_status(),
            decoded(e(), Event::Transition),
        )
        .await?,
        subscribe(
            session,
            keys.executive_blackboard(),
            decoded(e(), Event::Blackboard),
        )
        .await?,
        subscribe(
            session,
            keys.executive_outcome(),
            decoded(e(), Event::Outcome),
        )
        .await?,
        subscribe(
            session,
            keys.executive_structure(),
            decoded(e(), Event::Structure),
        )
        .await?,
        subscribe(session, keys.executive_calls(), decoded(e(), Event::Call)).await?,
        subscribe(
            session,
            keys.perception_objects(),
            decoded(e(), |s| Event::Scene(Box::new(s))),
        )
        .await?,
        subscribe(
            session,
            keys.planner_plans(),
            decoded(e(), |p| Event::Plan(Box::new(p))),
        )
        .await?,
    ];
    let alive_key = keys.executive_alive();
    let (alive_tx, mut alive_rx) = tokio::sync::mpsc::unbounded_channel();
    let alive = session
        .liveliness()
        .declare_subscriber(alive_key.clone())
        .history(true)
        .callback(move |sample: Sample| {
            let _ = alive_tx.send(sample.kind() == SampleKind::Put);
        })
        .await
        .map_err(|e| anyhow::anyhow!("cannot watch the liveliness of `{alive_key}`: {e}"))?;
    let heard = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let notices = tokio::spawn(waiting_notices(
        session.clone(),
        keys.clone(),
        endpoints,
        heard.clone(),
        events.clone(),
    ));
    let (session, structure_key, state_key) = (
        session.clone(),
        keys.executive_structure(),
        keys.executive_state(),
    );
    let fetcher = tokio::spawn(async move {
        while let Some(up) = alive_rx.recv().await {
            heard.store(up, std::sync::atomic::Ordering::Relaxed);
            let _ = events.send(Event::Alive(up));
            if up && fetch_structure(&session, &structure_key, &events).await {
                fetch_state(&session, &state_key, &events).await;
            }
        }
    });
    Ok(Watch {
        _subscribers: subscribers,
        _alive: alive,
        fetcher,
        notices,
    })
}

/// While no executive is alive, says after [`WAITING_NOTICE`] (then at doubling intervals) why,
/// as far as the session can tell: nothing answers at the `--connect` endpoints, or connected
/// but no executive runs.
async fn waiting_notices(
    session: Session,
    keys: Keys,
    endpoints: Vec<String>,
    heard: std::sync::Arc<std::sync::atomic::AtomicBool>,
    events: UnboundedSender<Event>,
) {
    let started = std::time::Instant::now();
    let mut wait = WAITING_NOTICE;
    loop {
        tokio::time::sleep(wait).await;
        if heard.load(std::sync::atomic::Ordering::Relaxed) {
            wait = WAITING_NOTICE;
            continue;
        }
        wait = (wait * 2).min(WAITING_NOTICE_MAX);
        let waited_s = started.elapsed().as_secs();
        let connected = session.info().peers_zid().await.next().is_some()
            || session.info().routers_zid().await.next().is_some();
        let why = if !connected && !endpoints.is_empty() {
            format!(
                "nothing answers at {} after {waited_s} s; still trying (is `mantis exec` or \
                 `mantis run` listening there, e.g. with --listen {}?)",
                endpoints.join(", "),
                endpoints[0]
            )
        } else if !connected {
            format!(
                "no Zenoh peer after {waited_s} s; give the executive's endpoint with \
                 --connect ENDPOINT (its --listen)"
            )
        } else {
            format!(
                "connected, but no executive of robot `{}` after {waited_s} s (nothing on \
                 `{}`); still waiting (is --robot right?)",
                keys.robot(),
                keys.executive_alive()
            )
        };
        if events.send(Event::Waiting(why)).is_err() {
            return;
        }
    }
}

/// Queries the structure of a newly seen executive, retrying for a few seconds; true when
/// it answered.
async fn fetch_structure(session: &Session, key: &str, events: &UnboundedSender<Event>) -> bool {
    for _ in 0..20 {
        match interfaces::call::<_, TreeStructure>(session, key, &(), Duration::from_secs(2)).await
        {
            Ok(s) => {
                let _ = events.send(Event::Structure(s));
                return true;
            }
            Err(e) => {
                tracing::debug!(key = %key, error = %e, "structure not available yet");
                tokio::time::sleep(Duration::from_millis(250)).await;
            }
        }
    }
    tracing::warn!(key = %key, "the executive is alive but its structure never answered");
    false
}

/// Queries where the run stands, after its structure (a run that has just ended answers no
/// more, and an executive of an older mantis has no such service: then the transitions alone
/// tell).
async fn fetch_state(session: &Session, key: &str, events: &UnboundedSender<Event>) {
    for _ in 0..4 {
        match interfaces::call::<_, RunSnapshot>(session, key, &(), Duration::from_secs(2)).await {
            Ok(s) => {
                let _ = events.send(Event::Snapshot(s));
                return;
            }
            Err(e) => {
                tracing::debug!(key = %key, error = %e, "run state not available");
                tokio::time::sleep(Duration::from_millis(250)).await;
            }
        }
    }
}
