//! Remote leaves: leaf types served by another process (any language) over Zenoh.
//!
//! A process announces a leaf type's model on `mantis/<robot>/nodes/<id>` (a queryable that
//! answers with the CBOR [`Announcement`], and a liveliness token on the same key) and
//! serves its ticks on `mantis/<robot>/nodes/<id>/tick`. [`discover_remote_leaves`] collects
//! the announced models; [`Registry::register_remote`] registers one as an async leaf. Each
//! start of the node is a run with its own id: tick 0 sends the inputs and starts it, the
//! leaf ticks again every `poll` while the reply says `running`, writes the outputs of every
//! reply, and ends with the reply's `success` or `failure` (with its reason). Halting the
//! node sends `halt` for the run and awaits the acknowledgement (the halt's cleanup). The
//! leaf fails, naming the node and the process, when the process's liveliness token ends, a
//! reply does not come within the model's timeout, or a reply is malformed.
//! docs/remote-leaves.md describes the protocol for other languages.

mod protocol;

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use interfaces::Keys;
use interfaces::zenoh::Session;
use interfaces::zenoh::sample::SampleKind;

pub use protocol::{
    Announcement, MAX_MESSAGE_BYTES, MAX_MODEL_BYTES, ModelError, PROTOCOL_VERSION,
    PortAnnouncement, RemoteLeafModel, ReplyStatus, TickReply, TickRequest, WireType, WireValue,
};

use crate::NodeStatus;
use crate::leaf::LeafContext;
use crate::model::PortDirection;
use crate::registry::{Registry, RegistryError};

/// What [`discover_remote_leaves`] found: the usable models (sorted by ID) and the
/// announcements it could not use, each naming its key and what was wrong.
#[derive(Debug, Clone, Default)]
pub struct Discovered {
    /// Valid models, sorted by ID, one per ID.
    pub leaves: Vec<RemoteLeafModel>,
    /// Announcements left out, one message each.
    pub problems: Vec<String>,
}

/// Asks every process that announces a remote leaf of `keys`' robot for its model, waiting at
/// most `wait` for the answers.
///
/// # Errors
/// The query cannot be sent on `session`.
pub async fn discover_remote_leaves(
    session: &Session,
    keys: &Keys,
    wait: Duration,
) -> Result<Discovered, interfaces::CallError> {
    let key = keys.node_models();
    let replies =
        session
            .get(&key)
            .timeout(wait)
            .await
            .map_err(|e| interfaces::CallError::Send {
                key: key.clone(),
                message: e.to_string(),
            })?;
    let mut found = Discovered::default();
    let mut by_id: BTreeMap<String, RemoteLeafModel> = BTreeMap::new();
    let mut contested: std::collections::BTreeSet<String> = std::collections::BTreeSet::new();
    let deadline = tokio::time::Instant::now() + wait;
    while let Ok(Ok(reply)) = tokio::time::timeout_at(deadline, replies.recv_async()).await {
        let sample = match reply.into_result() {
            Ok(sample) => sample,
            Err(e) => {
                let text = String::from_utf8_lossy(&e.payload().to_bytes()).into_owned();
                found
                    .problems
                    .push(format!("`{key}`: an error reply: {text}"));
                continue;
            }
        };
        let at = sample.key_expr().to_string();
        match RemoteLeafModel::from_cbor(&sample.payload().to_bytes()) {
            Ok(leaf) if at != keys.node_model(leaf.id()) => found.problems.push(format!(
                "`{at}`: announces `{}`, which belongs on `{}`",
                leaf.id(),
                keys.node_model(leaf.id())
            )),
            Ok(leaf) => {
                if contested.contains(leaf.id()) {
                    continue;
                }
                match by_id.get(leaf.id()) {
                    // The same process reached twice.
                    Some(first) if first.process == leaf.process => {}
                    // Ticks and the liveliness watch go to the ID's keys, which both processes
                    // serve: neither can be used alone.
                    Some(first) => {
                        found.problems.push(format!(
                            "`{at}`: `{}` is announced by `{}` and by `{}`; a leaf type needs \
                             one process, so it is not used (stop one of them)",
                            leaf.id(),
                            first.process,
                            leaf.process
                        ));
                        contested.insert(leaf.id().to_string());
                        by_id.remove(leaf.id());
                    }
                    None => {
                        by_id.insert(leaf.id().to_string(), leaf);
                    }
                }
            }
            Err(e) => found.problems.push(format!("`{at}`: {e}")),
        }
    }
    found.leaves = by_id.into_values().collect();
    Ok(found)
}

/// Reads remote leaf models from a JSON file: one announcement object or an array of them,
/// in the fields of [`Announcement`].
///
/// # Errors
/// The file cannot be read, is not such JSON (with line and column), or a model is invalid.
pub fn remote_leaves_from_json_file(path: &Path) -> Result<Vec<RemoteLeafModel>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let json: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| format!("{}:{}:{}: {e}", path.display(), e.line(), e.column()))?;
    let items = match json {
        serde_json::Value::Array(items) => items,
        one => vec![one],
    };
    items
        .into_iter()
        .enumerate()
        .map(|(k, item)| {
            let a: Announcement = serde_json::from_value(item)
                .map_err(|e| format!("{}: model {k}: {e}", path.display()))?;
            RemoteLeafModel::from_announcement(&a)
                .map_err(|e| format!("{}: model {k}: {e}", path.display()))
        })
        .collect()
}

impl Registry {
    /// Registers a remote leaf type: ticks and halts go over `session` to the process that
    /// serves `keys.node_tick(id)`; `timeout`, when given, replaces the model's reply timeout.
    ///
    /// # Errors
    /// The ID is taken.
    pub fn register_remote(
        &mut self,
        leaf: RemoteLeafModel,
        session: Session,
        keys: &Keys,
        timeout: Option<Duration>,
    ) -> Result<&mut Self, RegistryError> {
        let link = Arc::new(RemoteLink {
            tick_key: keys.node_tick(leaf.id()),
            alive_key: keys.node_model(leaf.id()),
            timeout: timeout.unwrap_or(leaf.timeout),
            leaf: leaf.clone(),
            session,
        });
        self.register_async(leaf.model, move |ctx: LeafContext| {
            let link = Arc::clone(&link);
            async move { link.run(ctx).await }
        })
    }
}

/// Run ids: the session's id and a counter, unique across executives.
static NEXT_RUN: AtomicU64 = AtomicU64::new(1);

/// One remote leaf type as the tree calls it.
struct RemoteLink {
    leaf: RemoteLeafModel,
    session: Session,
    tick_key: String,
    alive_key: String,
    timeout: Duration,
}

impl RemoteLink {
    /// `remote leaf `Id` of process `P``, for reasons.
    fn who(&self) -> String {
        format!(
            "remote leaf `{}` of process `{}`",
            self.leaf.id(),
            self.leaf.process
        )
    }

    /// The reason when the liveliness token ended.
    fn gone(&self) -> String {
        format!(
            "{}: the process is gone (its liveliness token on `{}` ended)",
            self.who(),
            self.alive_key
        )
    }

    /// One run of the node: ticks until success or failure.
    async fn run(self: Arc<Self>, ctx: LeafContext) -> Result<NodeStatus, String> {
        let inputs = self.read_inputs(&ctx)?;
        let run = format!(
            "{}-{}",
            self.session.zid(),
            NEXT_RUN.fetch_add(1, Ordering::Relaxed)
        );
        let alive = self
            .session
            .liveliness()
            .declare_subscriber(&self.alive_key)
            .await
            .map_err(|e| format!("{}: cannot watch `{}`: {e}", self.who(), self.alive_key))?;
        let gone = async {
            loop {
                match alive.recv_async().await {
                    Ok(sample) if sample.kind() == SampleKind::Delete => return,
                    Ok(_) => {}
                    // The session closed: the tree is ending anyway.
                    Err(_) => std::future::pending::<()>().await,
                }
            }
        };
        tokio::pin!(gone);
        // Held by the tick in flight until its reply (or timeout): the halt waits for it, so
        // the process never sees a halt before the tick it cancels.
        let in_flight = Arc::new(tokio::sync::Mutex::new(()));
        {
            let link = Arc::clone(&self);
            let run = run.clone();
            let in_flight = Arc::clone(&in_flight);
            ctx.on_halt(async move {
                let _replied = in_flight.lock().await;
                link.halt(&run).await;
            });
        }
        let mut tick = 0u64;
        loop {
            let request = TickRequest {
                v: PROTOCOL_VERSION,
                op: "tick".into(),
                run: run.clone(),
                tick,
                inputs: if tick == 0 {
                    inputs.clone()
                } else {
                    BTreeMap::new()
                },
            };
            let reply = tokio::select! {
                reply = self.call(&request, Some(Arc::clone(&in_flight))) => reply?,
                () = &mut gone => return Err(self.gone()),
            };
            let status = self
                .leaf
                .check_reply(&reply, &run)
                .map_err(|e| format!("{}: malformed reply to tick {tick}: {e}", self.who()))?;
            self.write_outputs(&ctx, &reply.outputs)
                .map_err(|e| format!("{}: {e}", self.who()))?;
            match status {
                ReplyStatus::Running => {}
                ReplyStatus::Success => return Ok(NodeStatus::Success),
                ReplyStatus::Failure => {
                    let reason = reply.reason.as_deref().unwrap_or("no reason given");
                    return Err(protocol::bounded_reason(reason));
                }
                ReplyStatus::Halted => {
                    return Err(format!(
                        "{}: replied `halted` to tick {tick}, which was not halted",
                        self.who()
                    ));
                }
            }
            tick += 1;
            tokio::select! {
                () = tokio::time::sleep(self.leaf.poll) => {}
                () = &mut gone => return Err(self.gone()),
            }
        }
    }

    /// The input and inout ports' values, typed as the model declares them.
    fn read_inputs(&self, ctx: &LeafContext) -> Result<BTreeMap<String, WireValue>, String> {
        let mut inputs = BTreeMap::new();
        for (name, direction, ty) in &self.leaf.port_types {
            if *direction == PortDirection::Output || !ctx.has_input(name) {
                continue;
            }
            let value = match ty {
                WireType::Bool => ctx.input::<bool>(name).map(WireValue::Bool),
                WireType::Int => ctx.input::<i64>(name).map(WireValue::Int),
                WireType::Double => ctx.input::<f64>(name).map(WireValue::Double),
                WireType::String => ctx.input::<String>(name).map(WireValue::Text),
            }
            .map_err(|e| e.to_string())?;
            inputs.insert(name.clone(), value);
        }
        Ok(inputs)
    }

    /// Sends one request and decodes the reply, bounded in size and time; `in_flight` (a
    /// tick's) is held until the reply came or the timeout passed.
    async fn call(
        &self,
        request: &TickRequest,
        in_flight: Option<Arc<tokio::sync::Mutex<()>>>,
    ) -> Result<TickReply, String> {
        let what = format!("{} {}", request.op, request.tick);
        let bytes = interfaces::codec::encode(request)
            .map_err(|e| format!("{}: cannot encode {what}: {e}", self.who()))?;
        if bytes.len() > MAX_MESSAGE_BYTES {
            return Err(format!(
                "{}: the inputs make a {} byte request; at most {MAX_MESSAGE_BYTES}",
                self.who(),
                bytes.len()
            ));
        }
        // In a task of its own: a halt drops the leaf's future, and the query then still
        // takes its reply (or times out) instead of leaving Zenoh a closed channel to send to.
        let runtime = tokio::runtime::Handle::try_current()
            .map_err(|e| format!("{}: remote leaves run on a tokio runtime: {e}", self.who()))?;
        let (session, key, timeout) = (self.session.clone(), self.tick_key.clone(), self.timeout);
        let held = match in_flight {
            Some(lock) => Some(lock.lock_owned().await),
            None => None,
        };
        let call = runtime.spawn(async move {
            let reply = interfaces::service::call_raw(&session, &key, bytes, timeout).await;
            drop(held);
            reply
        });
        let raw = call
            .await
            .map_err(|e| format!("{}: {what}: the call's task ended: {e}", self.who()))?
            .map_err(|e| match e {
                interfaces::CallError::Timeout { .. } => format!(
                    "{}: no reply to {what} within {} ms",
                    self.who(),
                    self.timeout.as_millis()
                ),
                interfaces::CallError::NoService { key } => format!(
                    "{}: the process is not running (nothing serves `{key}`)",
                    self.who()
                ),
                other => format!("{}: {what}: {other}", self.who()),
            })?;
        if raw.len() > MAX_MESSAGE_BYTES {
            return Err(format!(
                "{}: a {} byte reply to {what}; at most {MAX_MESSAGE_BYTES}",
                self.who(),
                raw.len()
            ));
        }
        interfaces::codec::decode::<TickReply>(&raw).map_err(|e| {
            format!(
                "{}: malformed reply to {what} ({e}); expected a CBOR map {{v: {PROTOCOL_VERSION}, run, status, outputs, reason}}",
                self.who()
            )
        })
    }

    /// Writes a reply's outputs (checked against the model), an integer to a `double` port
    /// as a double.
    fn write_outputs(
        &self,
        ctx: &LeafContext,
        outputs: &BTreeMap<String, WireValue>,
    ) -> Result<(), crate::PortError> {
        for (name, value) in outputs {
            let double = self.leaf.output_type(name) == Some(WireType::Double);
            match value {
                WireValue::Bool(b) => ctx.output(name, *b)?,
                WireValue::Int(i) if double => ctx.output(name, *i as f64)?,
                WireValue::Int(i) => ctx.output(name, *i)?,
                WireValue::Double(d) => ctx.output(name, *d)?,
                WireValue::Text(s) => ctx.output(name, s.clone())?,
            }
        }
        Ok(())
    }

    /// Halts `run` on the process and awaits its acknowledgement (the halt's cleanup).
    async fn halt(&self, run: &str) {
        let request = TickRequest {
            v: PROTOCOL_VERSION,
            op: "halt".into(),
            run: run.to_string(),
            tick: 0,
            inputs: BTreeMap::new(),
        };
        let acknowledged = self.call(&request, None).await.and_then(|reply| {
            match self.leaf.check_reply(&reply, run)? {
                ReplyStatus::Halted => Ok(()),
                other => Err(format!("answered a halt with {other:?}")),
            }
        });
        if let Err(e) = acknowledged {
            tracing::warn!("{}: halt of run {run} not acknowledged: {e}", self.who());
        }
    }
}
