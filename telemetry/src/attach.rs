//! Everything that watches one run, attached and finished together: the MCAP recorder (and
//! its Foxglove server), the Zenoh monitor publisher and the Groot2 server.
//!
//! [`Telemetry::attach`] starts the recorder first, so that it records the tree's structure,
//! then publishes the tree for monitors and serves it to Groot2, attaching the observers to
//! the tree. [`Telemetry::finish`] publishes the outcome (within
//! [`TelemetryOptions::teardown_timeout`]: a frozen router never answers), finishes the
//! recording and stops the Groot2 server; its [`TelemetryReport`] says what each lost.

use std::path::PathBuf;
use std::time::Duration;

use executive::{Registry, RunOutcome, Tree};
use interfaces::Keys;
use interfaces::zenoh::Session;

use crate::{
    Groot2Error, Groot2Options, Groot2Server, MonitorError, MonitorOptions, MonitorPublisher,
    MonitorReport, RecordError, RecordOptions, RecordSummary, Recorder,
};

/// What to attach to a run.
#[derive(Debug, Clone)]
pub struct TelemetryOptions {
    /// Record every Zenoh message of the robot to this MCAP file (it must not exist yet).
    pub record: Option<PathBuf>,
    /// How to record; `foxglove_port` serves the channels live (without `record` too).
    pub recording: RecordOptions,
    /// How to publish for monitors.
    pub monitor: MonitorOptions,
    /// Serve the run to Groot2.
    pub groot2: Option<Groot2Options>,
    /// Longest wait for the outcome to be published.
    pub teardown_timeout: Duration,
}

impl Default for TelemetryOptions {
    fn default() -> Self {
        Self {
            record: None,
            recording: RecordOptions::default(),
            monitor: MonitorOptions::default(),
            groot2: None,
            teardown_timeout: Duration::from_secs(5),
        }
    }
}

/// A part of the telemetry could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TelemetryError {
    /// The recorder (or its Foxglove server).
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The monitor publisher.
    #[error(transparent)]
    Monitor(#[from] MonitorError),
    /// The Groot2 server.
    #[error(transparent)]
    Groot2(#[from] Groot2Error),
}

/// The recorder, the monitor publisher and the Groot2 server of one run.
#[derive(Debug)]
pub struct Telemetry {
    recorder: Option<Recorder>,
    publisher: MonitorPublisher,
    groot2: Option<Groot2Server>,
    teardown_timeout: Duration,
}

/// How publishing the outcome ended.
#[derive(Debug, Clone, PartialEq)]
pub enum MonitorEnd {
    /// Published; what was sent and dropped.
    Published(MonitorReport),
    /// Not published.
    Failed(MonitorError),
    /// Not published within the teardown timeout.
    TimedOut(Duration),
}

/// What the telemetry of a finished run sent and lost.
#[derive(Debug, Clone, PartialEq)]
pub struct TelemetryReport {
    /// The monitor publisher's end.
    pub monitor: MonitorEnd,
    /// The recording's end, when recording.
    pub recording: Option<Result<RecordSummary, RecordError>>,
}

impl TelemetryReport {
    /// Every loss and failure, one sentence each: messages the monitor publisher or the
    /// recorder dropped, an outcome not published, a recording not finished cleanly.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        match &self.monitor {
            MonitorEnd::Published(r) if r.dropped > 0 => out.push(format!(
                "monitoring dropped {} of {} messages (slow subscriber)",
                r.dropped,
                r.dropped + r.transitions + r.writes
            )),
            MonitorEnd::Published(_) => {}
            MonitorEnd::Failed(e) => {
                out.push(format!(
                    "cannot publish the run's outcome for monitors: {e}"
                ));
            }
            MonitorEnd::TimedOut(limit) => out.push(format!(
                "the run's outcome was not published for monitors within {limit:?}"
            )),
        }
        match &self.recording {
            Some(Ok(summary)) if summary.dropped > 0 => {
                out.push(format!(
                    "the recording dropped {} messages",
                    summary.dropped
                ));
            }
            Some(Ok(_)) | None => {}
            Some(Err(e)) => out.push(format!("the recording did not finish cleanly: {e}")),
        }
        out
    }
}

impl Telemetry {
    /// Starts what `options` asks for on `session` and attaches the observers to `tree`
    /// (whose node models come from `registry`, for Groot2). The monitor publisher always
    /// runs. Must be called inside a tokio runtime.
    pub async fn attach(
        session: &Session,
        keys: &Keys,
        tree: &mut Tree,
        registry: &Registry,
        options: TelemetryOptions,
    ) -> Result<Self, TelemetryError> {
        let recorder = match (&options.record, options.recording.foxglove_port) {
            (Some(path), _) => Some(Recorder::start(session, keys, path, options.recording).await?),
            (None, Some(_)) => Some(Recorder::live(session, keys, options.recording).await?),
            (None, None) => None,
        };
        let publisher = MonitorPublisher::start(session, keys, tree, options.monitor).await?;
        tree.attach_observer(Box::new(publisher.observer()));
        let groot2 = match &options.groot2 {
            Some(groot2) => {
                let server = Groot2Server::start(tree, registry, groot2).await?;
                tree.attach_observer(Box::new(server.observer()));
                Some(server)
            }
            None => None,
        };
        Ok(Self {
            recorder,
            publisher,
            groot2,
            teardown_timeout: options.teardown_timeout,
        })
    }

    /// The port of the Foxglove WebSocket server, when serving.
    pub fn foxglove_port(&self) -> Option<u16> {
        self.recorder.as_ref().and_then(Recorder::foxglove_port)
    }

    /// The port of the Groot2 server (its publisher is on the next), when serving.
    pub fn groot2_port(&self) -> Option<u16> {
        self.groot2.as_ref().map(Groot2Server::port)
    }

    /// The monitor publisher's run id.
    pub fn run_id(&self) -> u64 {
        self.publisher.run_id()
    }

    /// Publishes the outcome (`stamp`: the tree clock's time at the end), finishes the
    /// recording and stops the Groot2 server. The run's outcome stands whatever this reports.
    pub async fn finish(self, outcome: &RunOutcome, stamp: Duration) -> TelemetryReport {
        let finished =
            tokio::time::timeout(self.teardown_timeout, self.publisher.finish(outcome, stamp));
        let monitor = match finished.await {
            Ok(Ok(report)) => MonitorEnd::Published(report),
            Ok(Err(e)) => MonitorEnd::Failed(e),
            Err(_) => MonitorEnd::TimedOut(self.teardown_timeout),
        };
        let recording = match self.recorder {
            Some(recorder) => Some(recorder.finish().await),
            None => None,
        };
        if let Some(groot2) = self.groot2 {
            groot2.stop().await;
        }
        TelemetryReport { monitor, recording }
    }
}
