//! Publishes a running tree for monitors under `mantis/<robot>/executive/`.
//!
//! [`MonitorPublisher::start`] serves the tree's structure on `executive/structure` (a
//! queryable, so a monitor that joins late gets it; it is also published once, for
//! recorders), where the run stands on `executive/state` (a queryable: every node's status
//! and the latest blackboard values, [`interfaces::RunSnapshot`], so that a monitor joining
//! late starts from the current state), declares a liveliness token on `executive/alive`
//! and spawns a task that
//! publishes every node transition on `executive/status` and every blackboard write on
//! `executive/blackboard`. [`MonitorPublisher::finish`] publishes the run's outcome on
//! `executive/outcome` with the number of messages dropped. The tree feeds the task through
//! a [`MonitorObserver`] that never blocks ticking (see `batch.rs`). Publishing has a budget
//! ([`MonitorOptions::max_transitions_per_s`]): a tree ticking flat out loses transitions
//! (counted, and the receivers see the gap in sequence numbers) instead of the publishing
//! task taking a core from the robot.

mod batch;

use std::collections::BTreeMap;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use interfaces::zenoh::Session;
use interfaces::zenoh::pubsub::Publisher;
use interfaces::zenoh::qos::CongestionControl;
use interfaces::{BlackboardChange, Keys, NodeStatus, RunSnapshot, Service, codec, topics};

pub use batch::MonitorObserver;
use batch::{Batch, Shared};

use executive::{RunOutcome, Tree};

use crate::monitoring;

/// How to publish.
#[derive(Debug, Clone)]
pub struct MonitorOptions {
    /// Transitions and blackboard writes that may wait for the publishing task; beyond, the
    /// newest are dropped and counted.
    pub queue_capacity: usize,
    /// Identifies the run in every message; by default the wall-clock time in nanoseconds.
    pub run_id: Option<u64>,
    /// The most transitions published per second (a token bucket holding one second's worth,
    /// at least `queue_capacity`); a tick whose transitions exceed what is left is dropped and
    /// counted. This bounds the machine time monitoring takes from the robot when a tree ticks
    /// flat out; `None` publishes as fast as the task can.
    pub max_transitions_per_s: Option<u32>,
}

impl Default for MonitorOptions {
    fn default() -> Self {
        Self {
            queue_capacity: 65_536,
            run_id: None,
            max_transitions_per_s: Some(DEFAULT_MAX_TRANSITIONS_PER_S),
        }
    }
}

/// Default publishing budget: far above what a task tree produces (a 200-node tree ticking
/// at 100 Hz with every node changing twice a tick makes 40 000 transitions/s), far below
/// what a tree ticking flat out does (tens of millions).
pub const DEFAULT_MAX_TRANSITIONS_PER_S: u32 = 50_000;

/// The publishing budget: a token bucket of transitions.
struct Budget {
    rate: f64,
    capacity: f64,
    tokens: f64,
    refilled: std::time::Instant,
}

impl Budget {
    fn new(options: &MonitorOptions) -> Option<Self> {
        let rate = f64::from(options.max_transitions_per_s?);
        let capacity = rate.max(options.queue_capacity as f64);
        Some(Self {
            rate,
            capacity,
            tokens: capacity,
            refilled: std::time::Instant::now(),
        })
    }

    /// Takes `n` transitions from the bucket if it holds them.
    fn take(&mut self, n: usize) -> bool {
        let now = std::time::Instant::now();
        let refill = now.duration_since(self.refilled).as_secs_f64() * self.rate;
        self.tokens = (self.tokens + refill).min(self.capacity);
        self.refilled = now;
        if n as f64 <= self.tokens {
            self.tokens -= n as f64;
            true
        } else {
            false
        }
    }
}

/// A Zenoh declaration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MonitorError {
    /// A publisher, queryable or token could not be declared, or a message not sent.
    #[error("monitor publisher: cannot {action} `{key}`: {message}")]
    Zenoh {
        /// What was attempted.
        action: &'static str,
        /// The key expression.
        key: String,
        /// Zenoh's message.
        message: String,
    },
    /// A message could not be encoded.
    #[error("monitor publisher: cannot encode the message for `{key}`: {message}")]
    Encode {
        /// The key expression.
        key: String,
        /// The codec's message.
        message: String,
    },
}

/// What a finished publisher sent and lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MonitorReport {
    /// Transitions published.
    pub transitions: u64,
    /// Blackboard changes published.
    pub writes: u64,
    /// Transitions and writes dropped because the queue was full.
    pub dropped: u64,
}

/// The publishers the task uses, handed back to [`MonitorPublisher::finish`].
struct Publishers {
    status: Publisher<'static>,
    blackboard: Publisher<'static>,
    report: MonitorReport,
}

/// Publishes one tree's run; see the module documentation.
pub struct MonitorPublisher {
    shared: Arc<Shared>,
    run_id: u64,
    capacity: usize,
    keys: Keys,
    session: Session,
    task: tokio::task::JoinHandle<Result<Publishers, MonitorError>>,
    _structure: Service,
    _state: Service,
    _alive: interfaces::zenoh::liveliness::LivelinessToken,
}

impl std::fmt::Debug for MonitorPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MonitorPublisher")
            .field("run_id", &self.run_id)
            .field("robot", &self.keys.robot())
            .field("dropped", &self.dropped())
            .finish()
    }
}

fn zenoh_error(
    action: &'static str,
    key: &str,
) -> impl FnOnce(interfaces::zenoh::Error) -> MonitorError {
    let key = key.to_owned();
    move |e| MonitorError::Zenoh {
        action,
        key,
        message: e.to_string(),
    }
}

async fn declare_publisher(
    session: &Session,
    key: String,
) -> Result<Publisher<'static>, MonitorError> {
    session
        .declare_publisher(key.clone())
        .congestion_control(CongestionControl::Block)
        .await
        .map_err(zenoh_error("declare a publisher on", &key))
}

fn wall_clock_run_id() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

impl MonitorPublisher {
    /// Starts publishing `tree` on `session`; attach [`MonitorPublisher::observer`] to the
    /// tree before ticking it. Must be called inside a tokio runtime.
    pub async fn start(
        session: &Session,
        keys: &Keys,
        tree: &Tree,
        options: MonitorOptions,
    ) -> Result<Self, MonitorError> {
        let run_id = options.run_id.unwrap_or_else(wall_clock_run_id);
        let structure = Arc::new(monitoring::tree_structure(tree, run_id));
        let serve_error = |e: interfaces::service::ServeError| MonitorError::Zenoh {
            action: "serve",
            key: e.key,
            message: e.message,
        };
        let structure_key = keys.executive_structure();
        let served = Arc::clone(&structure);
        let service = topics::STRUCTURE_QUERY
            .serve(session, keys, move |()| {
                let s = Arc::clone(&served);
                async move { Ok::<_, std::convert::Infallible>((*s).clone()) }
            })
            .await
            .map_err(serve_error)?;
        put(session, &structure_key, &*structure).await?;
        let live = Arc::new(Mutex::new(LiveState::new(run_id, structure.nodes.len())));
        let served = Arc::clone(&live);
        let state_service = topics::EXECUTIVE_STATE
            .serve(session, keys, move |()| {
                let snapshot = lock(&served).snapshot();
                async move { Ok::<_, std::convert::Infallible>(snapshot) }
            })
            .await
            .map_err(serve_error)?;
        let alive_key = keys.executive_alive();
        let alive = session
            .liveliness()
            .declare_token(alive_key.clone())
            .await
            .map_err(zenoh_error("declare the liveliness token", &alive_key))?;
        let publishers = Publishers {
            status: declare_publisher(session, keys.executive_status()).await?,
            blackboard: declare_publisher(session, keys.executive_blackboard()).await?,
            report: MonitorReport::default(),
        };
        let shared = Arc::new(Shared::default());
        let paths: Vec<String> = structure.nodes.iter().map(|n| n.path.clone()).collect();
        let budget = Budget::new(&options);
        let task = tokio::spawn(publish_loop(
            Arc::clone(&shared),
            publishers,
            paths,
            run_id,
            budget,
            live,
        ));
        Ok(Self {
            shared,
            run_id,
            capacity: options.queue_capacity,
            keys: keys.clone(),
            session: session.clone(),
            task,
            _structure: service,
            _state: state_service,
            _alive: alive,
        })
    }

    /// The observer that feeds this publisher; attach exactly one to the tree.
    pub fn observer(&self) -> MonitorObserver {
        MonitorObserver::new(Arc::clone(&self.shared), self.capacity)
    }

    /// The run id every message carries.
    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    /// Transitions and writes dropped so far.
    pub fn dropped(&self) -> u64 {
        self.shared.dropped()
    }

    /// Publishes what is still queued, then the outcome (`stamp`: the tree clock's time at
    /// the end), and stops: the structure service and the liveliness token go away.
    pub async fn finish(
        self,
        outcome: &RunOutcome,
        stamp: Duration,
    ) -> Result<MonitorReport, MonitorError> {
        self.shared.closing.store(true, Ordering::Release);
        self.shared.wake.notify_one();
        let key = self.keys.executive_outcome();
        let publishers = match (&mut { self.task }).await {
            Ok(result) => result?,
            Err(join) => {
                return Err(MonitorError::Zenoh {
                    action: "finish publishing on",
                    key: self.keys.executive_status(),
                    message: join.to_string(),
                });
            }
        };
        let mut report = publishers.report;
        report.dropped = self.shared.dropped();
        let message =
            monitoring::outcome_message(outcome, self.run_id, stamp.as_secs_f64(), report.dropped);
        put(&self.session, &key, &message).await?;
        Ok(report)
    }
}

async fn put<T: serde::Serialize>(
    session: &Session,
    key: &str,
    value: &T,
) -> Result<(), MonitorError> {
    let bytes = codec::encode(value).map_err(|e| MonitorError::Encode {
        key: key.to_owned(),
        message: e.to_string(),
    })?;
    session
        .put(key, bytes)
        .congestion_control(CongestionControl::Block)
        .await
        .map_err(zenoh_error("publish on", key))
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    // Each update leaves the state whole (a status, a map entry), so a poisoned lock is used
    // as it is.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Where the run stands, as the publishing task has seen it: what `executive/state` serves.
#[derive(Debug)]
struct LiveState {
    run_id: u64,
    next_sequence: u64,
    stamp_s: f64,
    status: Vec<NodeStatus>,
    blackboard: BTreeMap<(String, String), BlackboardChange>,
}

impl LiveState {
    fn new(run_id: u64, nodes: usize) -> Self {
        Self {
            run_id,
            next_sequence: 0,
            stamp_s: 0.0,
            status: vec![NodeStatus::Idle; nodes],
            blackboard: BTreeMap::new(),
        }
    }

    /// Takes in a batch's transitions (published or dropped for the budget: the tree made
    /// them all) and blackboard writes.
    fn apply(&mut self, batch: &Batch) {
        batch.for_each_transition(|sequence, stamp, t, _| {
            if let Some(s) = self.status.get_mut(t.uid as usize) {
                *s = t.status;
            }
            self.next_sequence = sequence + 1;
            self.stamp_s = stamp.as_secs_f64();
        });
        for w in &batch.writes {
            self.blackboard.insert(
                (w.scope.clone(), w.key.clone()),
                BlackboardChange {
                    run_id: self.run_id,
                    sequence: w.sequence,
                    stamp_s: w.stamp.as_secs_f64(),
                    scope: w.scope.clone(),
                    key: w.key.clone(),
                    value_json: w.value_json.clone(),
                },
            );
        }
    }

    fn snapshot(&self) -> RunSnapshot {
        RunSnapshot {
            run_id: self.run_id,
            next_sequence: self.next_sequence,
            stamp_s: self.stamp_s,
            status: self.status.clone(),
            blackboard: self.blackboard.values().cloned().collect(),
        }
    }
}

/// The publishing task takes the queued batches at most this often.
const PUBLISH_PERIOD: Duration = Duration::from_millis(2);

/// After dropping for the budget, the task waits this long before it takes batches again.
const BUDGET_PAUSE: Duration = Duration::from_millis(20);

/// Publishes batches as they come until the publisher finishes.
async fn publish_loop(
    shared: Arc<Shared>,
    mut publishers: Publishers,
    paths: Vec<String>,
    run_id: u64,
    mut budget: Option<Budget>,
    live: Arc<Mutex<LiveState>>,
) -> Result<Publishers, MonitorError> {
    loop {
        let closing = shared.closing.load(Ordering::Acquire);
        let batches = shared.take();
        let mut over_budget = false;
        for batch in &batches {
            let n = batch.transitions.len();
            let within = budget.as_mut().is_none_or(|b| b.take(n));
            if !within {
                over_budget = true;
                shared
                    .dropped_transitions
                    .fetch_add(n as u64, Ordering::Relaxed);
            }
            publish_batch(&mut publishers, batch, &paths, run_id, within).await?;
            lock(&live).apply(batch);
        }
        shared.recycle(batches);
        if closing {
            return Ok(publishers);
        }
        // Ticks in between queue their batches without waking this task (only the first one
        // after a take notifies, which leaves a permit); over budget, let the bucket refill.
        tokio::time::sleep(if over_budget {
            BUDGET_PAUSE
        } else {
            PUBLISH_PERIOD
        })
        .await;
        shared.wake.notified().await;
    }
}

/// Publishes a batch's blackboard writes and, when `transitions`, its transitions.
async fn publish_batch(
    p: &mut Publishers,
    batch: &Batch,
    paths: &[String],
    run_id: u64,
    transitions: bool,
) -> Result<(), MonitorError> {
    let mut messages = Vec::new();
    if transitions {
        messages.reserve(batch.transitions.len());
        batch.for_each_transition(|sequence, stamp, t, reason| {
            messages.push(interfaces::NodeTransition {
                run_id,
                sequence,
                stamp_s: stamp.as_secs_f64(),
                uid: t.uid,
                path: paths.get(t.uid as usize).cloned().unwrap_or_default(),
                previous: t.previous,
                status: t.status,
                reason: reason.map(str::to_string),
            });
        });
    }
    for m in &messages {
        send(&p.status, m).await?;
        p.report.transitions += 1;
    }
    for w in &batch.writes {
        let m = interfaces::BlackboardChange {
            run_id,
            sequence: w.sequence,
            stamp_s: w.stamp.as_secs_f64(),
            scope: w.scope.clone(),
            key: w.key.clone(),
            value_json: w.value_json.clone(),
        };
        send(&p.blackboard, &m).await?;
        p.report.writes += 1;
    }
    Ok(())
}

async fn send<T: serde::Serialize>(
    publisher: &Publisher<'static>,
    value: &T,
) -> Result<(), MonitorError> {
    let key = publisher.key_expr().as_str();
    let bytes = codec::encode(value).map_err(|e| MonitorError::Encode {
        key: key.to_owned(),
        message: e.to_string(),
    })?;
    publisher
        .put(bytes)
        .await
        .map_err(zenoh_error("publish on", key))
}
