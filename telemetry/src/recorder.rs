//! Records every Zenoh message of a robot to MCAP, and serves the same channels live to the
//! Foxglove app.
//!
//! [`Recorder::start`] subscribes to `mantis/<robot>/**` and writes each message on a channel
//! named by its key expression (message encoding `cbor`, no schema: the types are those of
//! `interfaces`), plus the channels Foxglove shows natively ([`topics`]): the depth image,
//! the perceived scene, the grasps, the robot's transforms and the tree transitions as log
//! lines. Log times are the wall-clock times at which the messages arrived.
//!
//! The file is chunked and compressed. A chunk is built in memory and written whole when it
//! reaches [`RecordOptions::chunk_size_bytes`] or when [`RecordOptions::flush_interval`] has
//! passed, so a process killed mid-run (even with SIGKILL) loses at most the chunk being
//! built and leaves a file that ends on a complete record: readers that read linearly (the
//! `mcap` crate's `MessageStream`, Python's `NonSeekingReader`) read every chunk before it.
//! [`Recorder::finish`] writes the last chunk and the summary (index) section.

mod channels;
mod file;
pub mod foxglove_messages;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::time::{Duration, Instant};

use foxglove::Context;
use interfaces::Keys;
use interfaces::zenoh::Session;

pub use channels::{ChannelCounts, topics};
pub use file::RecordCompression;

/// How to record.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    /// Uncompressed size at which a chunk is written; also the most a killed process loses.
    pub chunk_size_bytes: u64,
    /// A chunk is written at the latest this long after the previous one.
    pub flush_interval: Duration,
    /// Chunk compression.
    pub compression: RecordCompression,
    /// Messages that may wait for the writing thread; beyond, new ones are dropped and counted.
    pub queue_capacity: usize,
    /// Also serve the channels on a Foxglove WebSocket server on 127.0.0.1 at this port
    /// (0: any free port).
    pub foxglove_port: Option<u16>,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self {
            chunk_size_bytes: 4 * 1024 * 1024,
            flush_interval: Duration::from_secs(1),
            compression: RecordCompression::Zstd,
            queue_capacity: 4096,
            foxglove_port: None,
        }
    }
}

/// Why recording could not start or finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The MCAP file could not be created or written.
    #[error("MCAP recording {path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// The subscription could not be declared.
    #[error("cannot record `{key}`: {message}")]
    Subscribe {
        /// The key expression.
        key: String,
        /// Zenoh's message.
        message: String,
    },
    /// The Foxglove WebSocket server could not start.
    #[error(
        "cannot serve Foxglove on 127.0.0.1:{port}: {message}; choose another port with --foxglove-port"
    )]
    Live {
        /// The port asked for.
        port: u16,
        /// The server's message.
        message: String,
    },
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RecordSummary {
    /// The file, when recording to one.
    pub path: Option<PathBuf>,
    /// Messages per kind of channel.
    pub counts: ChannelCounts,
    /// Zenoh messages dropped because the writing thread fell behind.
    pub dropped: u64,
}

enum Input {
    Sample {
        key: String,
        payload: Vec<u8>,
        log_time_ns: u64,
    },
    Stop,
}

/// A running recording; see the module documentation.
pub struct Recorder {
    context: Arc<Context>,
    file: Option<file::RecordFile>,
    server: Option<foxglove::WebSocketServerHandle>,
    subscriber: Option<interfaces::zenoh::pubsub::Subscriber<()>>,
    input: SyncSender<Input>,
    writer: Option<std::thread::JoinHandle<ChannelCounts>>,
    dropped: Arc<AtomicU64>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("file", &self.file.as_ref().map(|f| f.path().to_path_buf()))
            .field("foxglove_port", &self.foxglove_port())
            .field("dropped", &self.dropped.load(Ordering::Relaxed))
            .finish()
    }
}

fn unix_nanos() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

impl Recorder {
    /// Records every message under `keys.all()` on `session` to a new MCAP file at `path`
    /// (an existing file is an error). Must be called inside a tokio runtime.
    pub async fn start(
        session: &Session,
        keys: &Keys,
        path: &Path,
        options: RecordOptions,
    ) -> Result<Recorder, RecordError> {
        Self::start_with(session, keys, Some(path), options).await
    }

    /// Serves the channels live on a Foxglove WebSocket server on 127.0.0.1 (port
    /// `options.foxglove_port`, 0 for any), without a file.
    pub async fn live(
        session: &Session,
        keys: &Keys,
        options: RecordOptions,
    ) -> Result<Recorder, RecordError> {
        let options = RecordOptions {
            foxglove_port: Some(options.foxglove_port.unwrap_or(0)),
            ..options
        };
        Self::start_with(session, keys, None, options).await
    }

    async fn start_with(
        session: &Session,
        keys: &Keys,
        path: Option<&Path>,
        options: RecordOptions,
    ) -> Result<Recorder, RecordError> {
        let context = Context::new();
        let file = match path {
            Some(p) => Some(file::RecordFile::create(&context, p, &options)?),
            None => None,
        };
        let server = match options.foxglove_port {
            Some(port) => Some(start_live(&context, port).await?),
            None => None,
        };
        let (input, inputs) = std::sync::mpsc::sync_channel(options.queue_capacity.max(1));
        let channels = channels::Channels::new(&context, keys);
        let flusher = file.as_ref().map(file::RecordFile::flusher);
        let interval = options.flush_interval;
        let writer = std::thread::Builder::new()
            .name("mantis-recorder".to_owned())
            .spawn(move || write_loop(inputs, channels, flusher, interval))
            .map_err(|e| RecordError::File {
                path: path.map(Path::to_path_buf).unwrap_or_default(),
                message: format!("cannot start the writing thread: {e}"),
            })?;
        let dropped = Arc::new(AtomicU64::new(0));
        let subscriber = subscribe(session, keys, input.clone(), Arc::clone(&dropped)).await?;
        Ok(Recorder {
            context,
            file,
            server,
            subscriber: Some(subscriber),
            input,
            writer: Some(writer),
            dropped,
        })
    }

    /// The port of the Foxglove WebSocket server, when serving.
    pub fn foxglove_port(&self) -> Option<u16> {
        self.server
            .as_ref()
            .map(foxglove::WebSocketServerHandle::port)
    }

    /// Zenoh messages dropped so far because the writing thread fell behind.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Stops recording: records what already arrived, writes the last chunk and the summary,
    /// closes the file and stops the live server.
    pub async fn finish(mut self) -> Result<RecordSummary, RecordError> {
        if let Some(s) = self.subscriber.take()
            && let Err(e) = s.undeclare().await
        {
            tracing::debug!(error = %e, "cannot undeclare the recorder's subscriber");
        }
        let _ = self.input.send(Input::Stop);
        let counts = match self.writer.take() {
            Some(w) => tokio::task::spawn_blocking(move || w.join())
                .await
                .ok()
                .and_then(Result::ok)
                .unwrap_or_default(),
            None => ChannelCounts::default(),
        };
        let path = match self.file.take() {
            Some(f) => Some(f.close()?),
            None => None,
        };
        if let Some(server) = self.server.take() {
            server.stop().wait().await;
        }
        drop(self.context);
        Ok(RecordSummary {
            path,
            counts,
            dropped: self.dropped.load(Ordering::Relaxed),
        })
    }
}

async fn start_live(
    context: &Arc<Context>,
    port: u16,
) -> Result<foxglove::WebSocketServerHandle, RecordError> {
    context
        .websocket_server()
        .name("mantis")
        .bind("127.0.0.1", port)
        .start()
        .await
        .map_err(|e| RecordError::Live {
            port,
            message: e.to_string(),
        })
}

async fn subscribe(
    session: &Session,
    keys: &Keys,
    input: SyncSender<Input>,
    dropped: Arc<AtomicU64>,
) -> Result<interfaces::zenoh::pubsub::Subscriber<()>, RecordError> {
    let key = keys.all();
    session
        .declare_subscriber(key.clone())
        .callback(move |sample| {
            let message = Input::Sample {
                key: sample.key_expr().as_str().to_owned(),
                payload: sample.payload().to_bytes().into_owned(),
                log_time_ns: unix_nanos(),
            };
            if let Err(TrySendError::Full(_)) = input.try_send(message) {
                dropped.fetch_add(1, Ordering::Relaxed);
            }
        })
        .await
        .map_err(|e| RecordError::Subscribe {
            key,
            message: e.to_string(),
        })
}

/// The writing thread: records each message, writes a chunk at least every `interval`.
fn write_loop(
    inputs: Receiver<Input>,
    mut channels: channels::Channels,
    flusher: Option<file::Flusher>,
    interval: Duration,
) -> ChannelCounts {
    let mut last_flush = Instant::now();
    loop {
        let wait = interval.saturating_sub(last_flush.elapsed());
        match inputs.recv_timeout(wait) {
            Ok(Input::Sample {
                key,
                payload,
                log_time_ns,
            }) => channels.record(&key, &payload, log_time_ns),
            Ok(Input::Stop) | Err(RecvTimeoutError::Disconnected) => break,
            Err(RecvTimeoutError::Timeout) => {}
        }
        if last_flush.elapsed() >= interval {
            if let Some(f) = &flusher {
                f.flush();
            }
            last_flush = Instant::now();
        }
    }
    channels.counts
}
