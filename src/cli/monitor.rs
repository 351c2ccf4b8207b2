//! `mantis monitor [--connect ENDPOINT] [--robot NAME] [--plain] [--zenoh-config FILE]`: watch
//! a running executive over Zenoh.
//!
//! The monitor subscribes to the executive's transitions, blackboard changes and outcome, to
//! the perceived objects and the grasp plans, and watches the executive's liveliness token:
//! each time an executive appears (a new run, or the executive restarted) it queries the
//! tree's structure. It only subscribes and queries, so it works under the read-only
//! configuration `config/zenoh/monitor.json5`.

mod plain;
mod state;
mod tui;

use std::io::Write as _;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use interfaces::zenoh::Session;
use interfaces::zenoh::sample::{Sample, SampleKind};
use interfaces::{Keys, TreeStructure, codec};
use serde::de::DeserializeOwned;
use tokio::sync::mpsc::UnboundedSender;

use state::{Event, RunState};

/// Arguments of `mantis monitor`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Zenoh session options (`--connect` to the executive's `--listen` endpoint).
    #[command(flatten)]
    pub zenoh: super::ZenohArgs,
    /// Print one line per event instead of the terminal UI (format: `mantis monitor --help`
    /// and the README, "Monitoring and recording").
    #[arg(long)]
    pub plain: bool,
    /// Exit after the first run outcome: 0 when the run succeeded, 1 when it failed.
    #[arg(long)]
    pub until_outcome: bool,
}

/// Runs `mantis monitor`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let keys = args.zenoh.keys()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(async {
        let session = args.zenoh.options().open().await?;
        let (events, received) = tokio::sync::mpsc::unbounded_channel();
        let _watch = watch(&session, &keys, events).await?;
        let code = if args.plain {
            print_plain(received, args.until_outcome).await?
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
        let lost = state.apply(&event);
        let mut out = stdout.lock();
        plain::write_event(&mut out, &event, lost).context("cannot write to stdout")?;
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
}

impl Drop for Watch {
    fn drop(&mut self) {
        self.fetcher.abort();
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
    let (session, structure_key) = (session.clone(), keys.executive_structure());
    let fetcher = tokio::spawn(async move {
        while let Some(up) = alive_rx.recv().await {
            let _ = events.send(Event::Alive(up));
            if up {
                fetch_structure(&session, &structure_key, &events).await;
            }
        }
    });
    Ok(Watch {
        _subscribers: subscribers,
        _alive: alive,
        fetcher,
    })
}

/// Queries the structure of a newly seen executive, retrying for a few seconds.
async fn fetch_structure(session: &Session, key: &str, events: &UnboundedSender<Event>) {
    for _ in 0..20 {
        match interfaces::call::<_, TreeStructure>(session, key, &(), Duration::from_secs(2)).await
        {
            Ok(s) => {
                let _ = events.send(Event::Structure(s));
                return;
            }
            Err(e) => {
                tracing::debug!(key = %key, error = %e, "structure not available yet");
                tokio::time::sleep(Duration::from_millis(250)).await;
            }
        }
    }
    tracing::warn!(key = %key, "the executive is alive but its structure never answered");
}
