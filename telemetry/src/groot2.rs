//! Groot2 live monitoring: BehaviorTree.CPP's `Groot2Publisher` protocol, so that Groot2
//! attaches to a running mantis tree as it attaches to a BehaviorTree.CPP executor.
//!
//! [`Groot2Server::start`] binds a ZeroMQ REP socket on the server port (Groot2's default
//! is [`DEFAULT_PORT`], 1667) and a PUB socket on the next port, as `Groot2Publisher` does,
//! and answers on a task:
//!
//! | request (`groot2_protocol.h`) | reply after the 22-byte header |
//! | --- | --- |
//! | `FULLTREE` `T` | the tree as XML with `_uid` and `_fullpath` and its `<TreeNodesModel>` |
//! | `STATUS` `S` | 3 bytes per node: `_uid` (u16), status (u8; 10 + the status left for IDLE) |
//! | `BLACKBOARD` `B` + `name;name` | MessagePack of `{blackboard: {key: value}}` |
//! | `TOGGLE_RECORDING` `r` + `start`/`stop` | on start, the wall clock in µs |
//! | `GET_TRANSITIONS` `t` | 9 bytes per transition since the last request (µs, uid, status) |
//! | `HOOKS_DUMP` `D`, `REMOVE_ALL_HOOKS` `A`, `DISABLE_ALL_HOOKS` `X` | `[]`, nothing: no hooks |
//! | `HOOK_INSERT` `I`, `HOOK_REMOVE` `R`, `BREAKPOINT_UNLOCK` `U` | the error reply: a breakpoint would stop the tick |
//!
//! An error is the two frames `error` and a message, as `sendErrorReply` sends them. The
//! blackboards are named as BehaviorTree.CPP names them: the main tree's ID for the root, the
//! subtree instance's path (its `_fullpath`) for a subtree.
//!
//! The tree feeds the server through a [`Groot2Observer`] that takes each tick's journal,
//! the same one the Zenoh monitor takes: it writes the tick's transitions (one status byte
//! per transition) and blackboard writes into the shared state under `try_lock`, and keeps
//! them for a later tick when the server is copying that state, so ticking never waits for
//! Groot2.

mod protocol;
mod tree_xml;

use std::collections::{BTreeMap, VecDeque};
use std::net::IpAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError, TryLockError};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use bytes::Bytes;
use zeromq::{Socket, SocketRecv, SocketSend, ZmqMessage};

pub use protocol::{
    PROTOCOL_ID, REPLY_HEADER_LEN, REQUEST_HEADER_LEN, STATUS_ENTRY_LEN, TRANSITION_LEN,
};
use protocol::{RequestHeader, RequestType};

use executive::{BlackboardWrite, JournalEntry, Observer, Registry, TickJournal, Tree, Value};

/// Groot2's default server port (the publisher is on the next one).
pub const DEFAULT_PORT: u16 = 1667;

/// The most transitions kept for `GET_TRANSITIONS` between two requests (as
/// `Groot2Publisher`, the oldest go first).
const MAX_RECORDED_TRANSITIONS: usize = 1000;

/// Where to serve.
#[derive(Debug, Clone)]
pub struct Groot2Options {
    /// The address to bind: `127.0.0.1` for a Groot2 on this machine, `0.0.0.0` for any.
    pub address: IpAddr,
    /// The server port; the publisher binds `port + 1`.
    pub port: u16,
}

impl Default for Groot2Options {
    fn default() -> Self {
        Self {
            address: IpAddr::from([127, 0, 0, 1]),
            port: DEFAULT_PORT,
        }
    }
}

/// The server could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Groot2Error {
    /// A socket could not bind.
    #[error(
        "groot2: cannot bind the {socket} socket to tcp://{address}:{port}: {message} (is another executor serving Groot2 there? choose another port)"
    )]
    Bind {
        /// `server` or `publisher`.
        socket: &'static str,
        /// The address.
        address: IpAddr,
        /// The port.
        port: u16,
        /// ZeroMQ's message.
        message: String,
    },
    /// The port is the last one: the publisher needs the next.
    #[error("groot2: port {0} leaves no port for the publisher (port + 1); choose one below 65535")]
    NoPublisherPort(u16),
    /// The tree has more nodes than Groot2's 16-bit uids can number.
    #[error("groot2: the tree has {0} nodes; Groot2 numbers at most 65534")]
    TooManyNodes(usize),
}

/// What the observer writes and the server reads.
#[derive(Debug, Default)]
struct State {
    /// Each node's status code, by uid: the observer's one write per transition.
    codes: Vec<u8>,
    /// The node uids in the order of the status buffer `STATUS` sends, built on request.
    order: Vec<u32>,
    /// `blackboard name → key → value`.
    blackboards: BTreeMap<String, BTreeMap<String, Value>>,
    /// Scope path (`/` for the root) → blackboard name.
    scope_names: BTreeMap<String, String>,
    /// Recorded transitions (µs since recording started, uid, status code).
    transitions: VecDeque<(u64, u16, u8)>,
    recording_since: Option<SystemTime>,
}

impl State {
    /// Writes a tick's transitions into the status codes; while recording, into the record
    /// too, stamped `micros` (the wall clock when the observer took them).
    fn apply(&mut self, entries: &[JournalEntry], micros: Option<u64>) {
        let transitions = entries
            .iter()
            .map(|e| (e.uid, protocol::status_code(e.previous, e.status)));
        match (self.recording_since, micros) {
            (Some(_), Some(micros)) => {
                self.apply_pending(transitions.map(|(uid, code)| (uid, code, Some(micros))));
            }
            // The common case: one byte written per transition.
            _ => transitions.for_each(|(uid, code)| self.set_status(uid, code)),
        }
    }

    /// Writes transitions `(uid, status code, wall clock µs when recording)` into the status
    /// codes, and into the record while recording.
    fn apply_pending(&mut self, transitions: impl Iterator<Item = (u32, u8, Option<u64>)>) {
        let since = self.recording_since.map(wall_micros);
        for (uid, code, micros) in transitions {
            self.set_status(uid, code);
            if let (Some(since), Some(micros)) = (since, micros) {
                self.transitions.push_back((
                    micros.saturating_sub(since),
                    tree_xml::groot_uid(uid),
                    code,
                ));
                if self.transitions.len() > MAX_RECORDED_TRANSITIONS {
                    self.transitions.pop_front();
                }
            }
        }
    }

    /// Writes node `uid`'s status code.
    #[inline]
    fn set_status(&mut self, uid: u32, code: u8) {
        if let Some(byte) = self.codes.get_mut(uid as usize) {
            *byte = code;
        }
    }

    /// The status buffer as `STATUS` sends it: 3 bytes per node, in Groot2's order.
    fn status_buffer(&self) -> Vec<u8> {
        let mut buffer = Vec::with_capacity(self.order.len() * protocol::STATUS_ENTRY_LEN);
        for &uid in &self.order {
            let code = self.codes.get(uid as usize).copied().unwrap_or(0);
            protocol::push_status_entry(&mut buffer, tree_xml::groot_uid(uid), code);
        }
        buffer
    }
}

#[derive(Debug)]
struct Shared {
    state: Mutex<State>,
    recording: AtomicBool,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The state if nobody holds it now (the tick's side: it never waits).
    fn try_lock(&self) -> Option<MutexGuard<'_, State>> {
        match self.state.try_lock() {
            Ok(guard) => Some(guard),
            Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
            Err(TryLockError::WouldBlock) => None,
        }
    }
}

/// The tree's side: takes each tick's journal and blackboard writes into the server's state
/// without waiting for it. Attach it with [`Tree::attach_observer`].
#[derive(Debug)]
pub struct Groot2Observer {
    shared: Arc<Shared>,
    /// Transitions not yet applied: `(uid, status code, wall clock µs when recording)`.
    pending: Vec<(u32, u8, Option<u64>)>,
    pending_writes: Vec<(String, String, Option<Value>)>,
}

impl Observer for Groot2Observer {
    fn takes_journal(&self) -> bool {
        true
    }

    fn on_tick_journal(&mut self, journal: &TickJournal) {
        let micros = if self.shared.recording.load(Ordering::Relaxed) {
            Some(wall_micros(SystemTime::now()))
        } else {
            None
        };
        // The common case writes the status codes at once; while the server copies the
        // state, the tick's transitions wait here for a later tick.
        match self.shared.try_lock() {
            Some(mut state) => {
                state.apply_pending(self.pending.drain(..));
                state.apply(journal.entries(), micros);
            }
            None => self.pending.extend(
                journal
                    .entries()
                    .iter()
                    .map(|e| (e.uid, protocol::status_code(e.previous, e.status), micros)),
            ),
        }
    }

    fn on_blackboard_write(&mut self, write: &BlackboardWrite<'_>) {
        self.pending_writes.push((
            write.scope.to_string(),
            write.key.to_string(),
            write.value.cloned(),
        ));
    }

    fn on_tick_end(&mut self) {
        if self.pending.is_empty() && self.pending_writes.is_empty() {
            return;
        }
        let Some(mut state) = self.shared.try_lock() else {
            return;
        };
        state.apply_pending(self.pending.drain(..));
        for (scope, key, value) in self.pending_writes.drain(..) {
            let Some(name) = state.scope_names.get(&scope).cloned() else {
                continue;
            };
            let board = state.blackboards.entry(name).or_default();
            match value {
                Some(v) => board.insert(key, v),
                None => board.remove(&key),
            };
        }
    }
}

fn wall_micros(t: SystemTime) -> u64 {
    t.duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX))
}

/// A running Groot2 server; [`Groot2Server::stop`] closes its sockets.
pub struct Groot2Server {
    shared: Arc<Shared>,
    stop: Arc<tokio::sync::Notify>,
    task: tokio::task::JoinHandle<()>,
    port: u16,
}

impl std::fmt::Debug for Groot2Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Groot2Server")
            .field("port", &self.port)
            .finish_non_exhaustive()
    }
}

impl Groot2Server {
    /// Binds the server and publisher sockets and starts answering Groot2 for `tree`, whose
    /// node models come from `registry`; attach [`Groot2Server::observer`] to the tree.
    pub async fn start(
        tree: &Tree,
        registry: &Registry,
        options: &Groot2Options,
    ) -> Result<Self, Groot2Error> {
        if tree.len() >= usize::from(u16::MAX) {
            return Err(Groot2Error::TooManyNodes(tree.len()));
        }
        let publisher_port = options
            .port
            .checked_add(1)
            .ok_or(Groot2Error::NoPublisherPort(options.port))?;
        let groot = tree_xml::groot_tree(tree, registry);
        let state = initial_state(tree, &groot.status_order);
        let shared = Arc::new(Shared {
            state: Mutex::new(state),
            recording: AtomicBool::new(false),
        });
        let mut server = zeromq::RepSocket::new();
        bind(&mut server, "server", options.address, options.port).await?;
        let mut publisher = zeromq::PubSocket::new();
        bind(&mut publisher, "publisher", options.address, publisher_port).await?;
        let stop = Arc::new(tokio::sync::Notify::new());
        let task = tokio::spawn(serve(
            server,
            publisher,
            Arc::clone(&shared),
            Arc::new(groot.xml),
            Arc::clone(&stop),
        ));
        Ok(Self {
            shared,
            stop,
            task,
            port: options.port,
        })
    }

    /// The observer to attach to the tree.
    pub fn observer(&self) -> Groot2Observer {
        Groot2Observer {
            shared: Arc::clone(&self.shared),
            pending: Vec::new(),
            pending_writes: Vec::new(),
        }
    }

    /// The server port.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Stops answering and closes the sockets.
    pub async fn stop(self) {
        self.stop.notify_one();
        let _ = tokio::time::timeout(Duration::from_secs(2), self.task).await;
    }
}

async fn bind(
    socket: &mut impl Socket,
    name: &'static str,
    address: IpAddr,
    port: u16,
) -> Result<(), Groot2Error> {
    let endpoint = match address {
        IpAddr::V4(a) => format!("tcp://{a}:{port}"),
        IpAddr::V6(a) => format!("tcp://[{a}]:{port}"),
    };
    socket
        .bind(&endpoint)
        .await
        .map(|_| ())
        .map_err(|e| Groot2Error::Bind {
            socket: name,
            address,
            port,
            message: e.to_string(),
        })
}

/// The status buffer with every node IDLE, in `order`, and the blackboards as they are now.
fn initial_state(tree: &Tree, order: &[u32]) -> State {
    let mut state = State {
        codes: vec![0; tree.len()],
        order: order.to_vec(),
        ..State::default()
    };
    for uid in 0..tree.len() as u32 {
        if let Some(status) = tree.node_status(uid)
            && status != interfaces::NodeStatus::Idle
        {
            let code = protocol::status_code(interfaces::NodeStatus::Idle, status);
            state.set_status(uid, code);
        }
    }
    for (scope, entries) in tree.blackboard_scopes() {
        let name = if scope == "/" {
            tree.tree_id().to_string()
        } else {
            scope.clone()
        };
        state.scope_names.insert(scope, name.clone());
        state.blackboards.insert(name, entries);
    }
    state
}

/// Answers requests until told to stop.
async fn serve(
    mut server: zeromq::RepSocket,
    publisher: zeromq::PubSocket,
    shared: Arc<Shared>,
    xml: Arc<String>,
    stop: Arc<tokio::sync::Notify>,
) {
    let uuid = protocol::random_uuid();
    loop {
        let request = tokio::select! {
            () = stop.notified() => break,
            r = server.recv() => r,
        };
        let Ok(request) = request else {
            continue;
        };
        let reply = answer(&request, &shared, &xml, &uuid);
        if let Err(e) = server.send(reply).await {
            tracing::debug!("groot2: cannot send a reply: {e}");
        }
    }
    // Groot2 subscribes to the publisher for breakpoint notifications; with no hooks there
    // is nothing to publish, but the socket is there for it to connect to.
    let _ = publisher.close().await;
    let _ = server.close().await;
}

/// The reply to one request.
fn answer(request: &ZmqMessage, shared: &Shared, xml: &str, uuid: &[u8; 16]) -> ZmqMessage {
    let Some(header) = request.get(0).and_then(|f| RequestHeader::parse(f)) else {
        return error_reply("wrong request header");
    };
    if header.protocol != protocol::PROTOCOL_ID {
        return error_reply("wrong protocol");
    }
    let mut frames = vec![Bytes::copy_from_slice(&header.reply(uuid))];
    let second = request.get(1);
    match header.request_type() {
        RequestType::FullTree => frames.push(Bytes::copy_from_slice(xml.as_bytes())),
        RequestType::Status => frames.push(Bytes::from(shared.lock().status_buffer())),
        RequestType::Blackboard => {
            let (Some(names), 2) = (second, request.len()) else {
                return error_reply("must be 2 parts message");
            };
            match blackboards_dump(&shared.lock(), &String::from_utf8_lossy(names)) {
                Ok(bytes) => frames.push(Bytes::from(bytes)),
                Err(e) => return error_reply(&e),
            }
        }
        RequestType::ToggleRecording => {
            let (Some(command), 2) = (second, request.len()) else {
                return error_reply("must be 2 parts message");
            };
            let mut state = shared.lock();
            match &command[..] {
                b"start" => {
                    let now = SystemTime::now();
                    state.recording_since = Some(now);
                    state.transitions.clear();
                    shared.recording.store(true, Ordering::Relaxed);
                    frames.push(Bytes::from(wall_micros(now).to_string()));
                }
                b"stop" => {
                    state.recording_since = None;
                    shared.recording.store(false, Ordering::Relaxed);
                }
                other => {
                    return error_reply(&format!(
                        "TOGGLE_RECORDING takes `start` or `stop`, not `{}`",
                        String::from_utf8_lossy(other)
                    ));
                }
            }
        }
        RequestType::GetTransitions => {
            let mut state = shared.lock();
            let mut out = Vec::with_capacity(state.transitions.len() * TRANSITION_LEN);
            for (micros, uid, code) in state.transitions.drain(..) {
                protocol::push_transition(&mut out, micros, uid, code);
            }
            frames.push(Bytes::from(out));
        }
        RequestType::HooksDump => frames.push(Bytes::from_static(b"[]")),
        RequestType::RemoveAllHooks | RequestType::DisableAllHooks => {}
        RequestType::HookInsert | RequestType::HookRemove | RequestType::BreakpointUnlock => {
            return error_reply(
                "mantis does not support breakpoints: a blocked tick would stop every running skill's supervision",
            );
        }
        RequestType::BreakpointReached | RequestType::Other(_) => {
            return error_reply("Request not recognized");
        }
    }
    multipart(frames)
}

/// `generateBlackboardsDump`: MessagePack of `{name: {key: value}}` for the names known.
fn blackboards_dump(state: &State, names: &str) -> Result<Vec<u8>, String> {
    let mut dump = serde_json::Map::new();
    for name in names.split(';') {
        if let Some(entries) = state.blackboards.get(name) {
            let object = entries
                .iter()
                .map(|(k, v)| (k.clone(), v.to_json()))
                .collect::<serde_json::Map<_, _>>();
            dump.insert(name.to_string(), serde_json::Value::Object(object));
        }
    }
    rmp_serde::to_vec(&serde_json::Value::Object(dump))
        .map_err(|e| format!("cannot encode the blackboards as MessagePack: {e}"))
}

fn error_reply(message: &str) -> ZmqMessage {
    multipart(vec![
        Bytes::from_static(b"error"),
        Bytes::copy_from_slice(message.as_bytes()),
    ])
}

fn multipart(frames: Vec<Bytes>) -> ZmqMessage {
    let mut frames = frames.into_iter();
    let mut message = ZmqMessage::from(frames.next().unwrap_or_default());
    for f in frames {
        message.push_back(f);
    }
    message
}
