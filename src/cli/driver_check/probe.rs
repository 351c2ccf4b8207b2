//! driver-check's side of the robot interface: commands and queries with bounded waits, the
//! published states as they arrive, and an executive's heartbeat.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use interfaces::topics::{self, TopicPublisher};
use interfaces::zenoh::Session;
use interfaces::zenoh::pubsub::Subscriber;
use interfaces::{CallError, CommandResult, Heartbeat, Keys, RobotState};
use serde::Serialize;

/// A published state as it arrived: when, and the state or why it did not decode.
pub type StateSample = (Instant, Result<RobotState, String>);

/// A command's reply (or why there is none) and when it came.
pub type Replied = (Result<CommandResult, String>, Instant);

/// Longest wait for a query that does not move anything (the state, a refusal).
pub const QUERY_TIMEOUT: Duration = Duration::from_secs(5);

/// The driver under test, reached over one Zenoh session.
#[derive(Debug, Clone)]
pub struct Probe {
    /// The session.
    pub session: Session,
    /// The robot's keys.
    pub keys: Keys,
    /// Longest wait for a command's reply (its motion included).
    pub command_timeout: Duration,
}

impl Probe {
    /// Sends `cmd` on its command key (`robot/cmd/<name>`) and waits for its reply.
    pub async fn command<C: Serialize>(
        &self,
        command: topics::Service<C, CommandResult>,
        cmd: &C,
    ) -> Result<CommandResult, String> {
        command
            .call(&self.session, &self.keys, cmd, self.command_timeout)
            .await
            .map_err(|e| call_failure(&e))
    }

    /// Sends `cmd` on its command key in a task of its own: the reply and when it came.
    pub fn command_in_background<C: Serialize + Send + Sync + 'static>(
        &self,
        command: topics::Service<C, CommandResult>,
        cmd: C,
    ) -> tokio::task::JoinHandle<Replied> {
        let probe = self.clone();
        tokio::spawn(async move {
            let result = probe.command(command, &cmd).await;
            (result, Instant::now())
        })
    }

    /// The state, asked on `robot/state/query`.
    pub async fn state(&self) -> Result<RobotState, String> {
        topics::ROBOT_STATE_QUERY
            .call(&self.session, &self.keys, &(), QUERY_TIMEOUT)
            .await
            .map_err(|e| call_failure(&e))
    }

    /// Starts collecting the states published on `robot/state`.
    pub async fn states(&self) -> Result<StateLog, String> {
        let samples = Arc::new(Mutex::new(Vec::new()));
        let sink = samples.clone();
        let subscriber = topics::ROBOT_STATE
            .subscribe(&self.session, &self.keys, move |decoded| {
                sink.lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .push((Instant::now(), decoded.map_err(|e| e.to_string())));
            })
            .await
            .map_err(|e| e.to_string())?;
        Ok(StateLog {
            samples,
            _subscriber: subscriber,
        })
    }

    /// Publishes heartbeats on `executive/heartbeat` every [`interfaces::HEARTBEAT_PERIOD`]
    /// until the returned handle is stopped or dropped.
    pub fn heartbeat(&self) -> HeartbeatTask {
        let running = Arc::new(AtomicBool::new(true));
        let last_sent = Arc::new(Mutex::new(None));
        let (session, keys) = (self.session.clone(), self.keys.clone());
        let (go_on, sent) = (running.clone(), last_sent.clone());
        let task = tokio::spawn(async move {
            let publisher: TopicPublisher<Heartbeat> =
                match topics::EXECUTIVE_HEARTBEAT.publisher(&session, &keys).await {
                    Ok(p) => p,
                    Err(e) => {
                        tracing::warn!(error = %e, "no heartbeats");
                        return;
                    }
                };
            let period = interfaces::HEARTBEAT_PERIOD;
            let mut interval = tokio::time::interval(period);
            let mut sequence = 0;
            while go_on.load(Ordering::Acquire) {
                interval.tick().await;
                let beat = Heartbeat {
                    sequence,
                    period_s: period.as_secs_f64(),
                };
                sequence += 1;
                if publisher.put(&beat).await.is_ok() {
                    *sent.lock().unwrap_or_else(PoisonError::into_inner) = Some(Instant::now());
                }
            }
        });
        HeartbeatTask {
            running,
            last_sent,
            task,
        }
    }
}

/// A call's failure as driver-check reports it.
pub fn call_failure(e: &CallError) -> String {
    match e {
        CallError::NoService { key } => format!("nothing answers on `{key}`"),
        other => other.to_string(),
    }
}

/// The states published on `robot/state` since [`Probe::states`], with their arrival times.
pub struct StateLog {
    samples: Arc<Mutex<Vec<StateSample>>>,
    _subscriber: Subscriber<()>,
}

impl std::fmt::Debug for StateLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StateLog").finish_non_exhaustive()
    }
}

impl StateLog {
    /// Every sample so far: arrival time and the state, or why it did not decode.
    pub fn samples(&self) -> Vec<StateSample> {
        self.samples
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// The decoded states that arrived in `[from, to]`.
    pub fn between(&self, from: Instant, to: Instant) -> Vec<(Instant, RobotState)> {
        self.samples()
            .into_iter()
            .filter(|(at, _)| *at >= from && *at <= to)
            .filter_map(|(at, s)| s.ok().map(|s| (at, s)))
            .collect()
    }
}

/// Heartbeats being published; [`HeartbeatTask::stop`] ends them.
#[derive(Debug)]
pub struct HeartbeatTask {
    running: Arc<AtomicBool>,
    last_sent: Arc<Mutex<Option<Instant>>>,
    task: tokio::task::JoinHandle<()>,
}

impl HeartbeatTask {
    /// Stops the heartbeats; when the last one was sent (`None`: none was).
    pub async fn stop(mut self) -> Option<Instant> {
        self.running.store(false, Ordering::Release);
        self.task.abort();
        let _ = (&mut self.task).await;
        *self
            .last_sent
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }
}

impl Drop for HeartbeatTask {
    fn drop(&mut self) {
        self.running.store(false, Ordering::Release);
        self.task.abort();
    }
}
