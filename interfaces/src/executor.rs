//! The execution server's messages (`mantis exec --serve`): load, start, halt, status and
//! swap a tree over Zenoh queries on `mantis/<robot>/executor/<command>`.
//!
//! Every request and reply is a CBOR map with `v`, the protocol version
//! ([`EXECUTOR_PROTOCOL_VERSION`]). A request that cannot be used (not CBOR, another version,
//! an unknown command or field, more than [`MAX_EXECUTOR_REQUEST_BYTES`]) gets an error reply
//! with a [`ServiceFault`](crate::service::ServiceFault) (`bad_request: true`); a command the
//! server refuses (a tree that does not load, a start while a run is going on) gets an
//! [`ExecutorReply`] with `ok: false` and the reason. docs/execution-server.md describes the
//! protocol for other languages.
//!
//! ```
//! use interfaces::executor::{ExecutorRequest, LoadRequest, EXECUTOR_PROTOCOL_VERSION};
//!
//! let load = LoadRequest {
//!     xml: Some("<root BTCPP_format=\"4\"/>".into()),
//!     ..LoadRequest::default()
//! };
//! let bytes = interfaces::codec::encode(&load).unwrap();
//! let back = ExecutorRequest::decode("load", &bytes).unwrap();
//! assert_eq!(back, ExecutorRequest::Load(load));
//! assert!(ExecutorRequest::decode("launch", &bytes).unwrap_err().contains("valid: load, start"));
//! # let _ = EXECUTOR_PROTOCOL_VERSION;
//! ```

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The protocol version every request and reply carries in `v`.
pub const EXECUTOR_PROTOCOL_VERSION: u32 = 1;

/// The largest request payload, bytes (a tree's XML text travels in it).
pub const MAX_EXECUTOR_REQUEST_BYTES: usize = 4 * 1024 * 1024;

/// At most this many diagnostics (or warnings) in one reply; the last says how many more.
pub const MAX_REPLY_DIAGNOSTICS: usize = 100;

/// The commands, each the last part of its key `executor/<command>`.
pub const EXECUTOR_COMMANDS: [&str; 5] = ["load", "start", "halt", "status", "swap"];

fn version() -> u32 {
    EXECUTOR_PROTOCOL_VERSION
}

/// `load` and `swap`: the tree (XML text or a path on the server), its main tree, its initial
/// blackboard; `start` to start it once loaded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadRequest {
    /// Protocol version.
    #[serde(default = "version")]
    pub v: u32,
    /// The tree file's XML text (BehaviorTree.CPP v4); `<include>` paths are relative to the
    /// server's working directory.
    #[serde(default)]
    pub xml: Option<String>,
    /// The name errors give the XML text (`name:line:column`), `<request>` by default.
    #[serde(default)]
    pub name: Option<String>,
    /// Instead of `xml`: a tree file on the server's machine (relative to its working
    /// directory).
    #[serde(default)]
    pub path: Option<String>,
    /// The ID of the tree to run, instead of the file's `main_tree_to_execute`.
    #[serde(default)]
    pub main_tree: Option<String>,
    /// Initial root blackboard entries, key to value, as `--blackboard-in FILE.json` has them
    /// (an int, a float, a bool, a text, a list; a map is kept as its JSON text).
    #[serde(default)]
    pub blackboard: BTreeMap<String, serde_json::Value>,
    /// `KEY=VALUE` entries written after `blackboard`, as `--set` types them.
    #[serde(default)]
    pub set: Vec<String>,
    /// Start the tree as soon as it is loaded.
    #[serde(default)]
    pub start: bool,
}

impl Default for LoadRequest {
    fn default() -> Self {
        Self {
            v: EXECUTOR_PROTOCOL_VERSION,
            xml: None,
            name: None,
            path: None,
            main_tree: None,
            blackboard: BTreeMap::new(),
            set: Vec::new(),
            start: false,
        }
    }
}

/// `start`, `halt` and `status`: no arguments but the version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlainRequest {
    /// Protocol version.
    #[serde(default = "version")]
    pub v: u32,
}

impl Default for PlainRequest {
    fn default() -> Self {
        Self {
            v: EXECUTOR_PROTOCOL_VERSION,
        }
    }
}

/// A decoded request with its command.
#[derive(Debug, Clone, PartialEq)]
pub enum ExecutorRequest {
    /// Load a tree (refused while a run is going on).
    Load(LoadRequest),
    /// Start the loaded tree; replied to at once with the run id.
    Start,
    /// Halt the running tree; replied to once it is halted, with its final status.
    Halt,
    /// Where the server stands.
    Status,
    /// Halt the running tree (if any), then load (and start when asked).
    Swap(LoadRequest),
}

impl ExecutorRequest {
    /// The command's name (the last part of its key).
    pub fn command(&self) -> &'static str {
        match self {
            Self::Load(_) => "load",
            Self::Start => "start",
            Self::Halt => "halt",
            Self::Status => "status",
            Self::Swap(_) => "swap",
        }
    }

    /// Decodes the payload of a query on `executor/<command>`. An empty payload is a request
    /// without arguments (`{}`).
    ///
    /// # Errors
    /// What was wrong and what would be valid: an unknown command, too many bytes, not CBOR,
    /// an unknown field, another version, a load with neither or both of `xml` and `path`.
    pub fn decode(command: &str, payload: &[u8]) -> Result<Self, String> {
        if payload.len() > MAX_EXECUTOR_REQUEST_BYTES {
            return Err(format!(
                "a {} byte request; at most {MAX_EXECUTOR_REQUEST_BYTES} (send a large tree as a `path` on the server)",
                payload.len()
            ));
        }
        let payload: &[u8] = if payload.is_empty() { &[0xa0] } else { payload };
        // The version first, ignoring the other fields: a request of another version may
        // carry fields this one does not know, and should hear about the version.
        if EXECUTOR_COMMANDS.contains(&command)
            && let Ok(Versioned { v }) = crate::codec::decode::<Versioned>(payload)
        {
            check_version(v)?;
        }
        let expected = |shape: &str| format!("expected a CBOR map {shape}");
        let request = match command {
            "load" | "swap" => {
                let load: LoadRequest = crate::codec::decode(payload).map_err(|e| {
                    format!(
                        "{e}; {}",
                        expected(
                            "{v: 1, xml or path, name, main_tree, blackboard, set, start} (all optional but one of xml and path)"
                        )
                    )
                })?;
                check_version(load.v)?;
                match (&load.xml, &load.path) {
                    (Some(_), Some(_)) => {
                        return Err("give `xml` (the tree's text) or `path` (a file on the server), not both".into());
                    }
                    (None, None) => {
                        return Err(
                            "give the tree as `xml` (its text) or `path` (a file on the server)"
                                .into(),
                        );
                    }
                    _ => {}
                }
                if command == "load" {
                    Self::Load(load)
                } else {
                    Self::Swap(load)
                }
            }
            "start" | "halt" | "status" => {
                let plain: PlainRequest = crate::codec::decode(payload)
                    .map_err(|e| format!("{e}; {}", expected("{v: 1}")))?;
                check_version(plain.v)?;
                match command {
                    "start" => Self::Start,
                    "halt" => Self::Halt,
                    _ => Self::Status,
                }
            }
            other => {
                return Err(format!(
                    "unknown command `{other}` (valid: {})",
                    EXECUTOR_COMMANDS.join(", ")
                ));
            }
        };
        Ok(request)
    }
}

/// Any request's version, whatever else it holds.
#[derive(Deserialize)]
struct Versioned {
    #[serde(default = "version")]
    v: u32,
}

fn check_version(v: u32) -> Result<(), String> {
    if v == EXECUTOR_PROTOCOL_VERSION {
        Ok(())
    } else {
        Err(format!(
            "protocol version {v}; this server speaks version {EXECUTOR_PROTOCOL_VERSION}"
        ))
    }
}

/// Where the server stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ServerState {
    /// Nothing loaded.
    Idle,
    /// A tree is loaded and not started.
    Loaded,
    /// A tree is running.
    Running,
    /// The last run ended (the tree stays loaded: `start` runs it again, from a fresh load).
    Finished,
}

impl ServerState {
    /// The state's wire name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Loaded => "loaded",
            Self::Running => "running",
            Self::Finished => "finished",
        }
    }
}

/// The server's state as every reply carries it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServerStatus {
    /// idle, loaded, running or finished.
    pub state: ServerState,
    /// The loaded tree's main tree ID.
    pub tree_id: Option<String>,
    /// Where the loaded tree came from: its path, or the name of its XML text.
    pub source: Option<String>,
    /// The current or last run, counted from 1 by this server.
    pub run_id: Option<u64>,
    /// The root's status: `RUNNING` while running, the final status when finished.
    pub status: Option<String>,
    /// Why the last run failed (the root-cause reason chain).
    pub reason: Option<String>,
    /// Whether the last run was halted by a `halt` or `swap`.
    pub halted: bool,
    /// Ticks of the current or last run.
    pub ticks: Option<u64>,
    /// Wall seconds the current or last run has taken.
    pub elapsed_s: Option<f64>,
    /// The MCAP file of the current or last run (`--record`).
    pub recording: Option<String>,
}

impl ServerStatus {
    /// Nothing loaded.
    pub fn idle() -> Self {
        Self {
            state: ServerState::Idle,
            tree_id: None,
            source: None,
            run_id: None,
            status: None,
            reason: None,
            halted: false,
            ticks: None,
            elapsed_s: None,
            recording: None,
        }
    }
}

/// The reply to every command the server could decode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExecutorReply {
    /// Protocol version.
    pub v: u32,
    /// The command replied to.
    pub command: String,
    /// Whether the command was carried out.
    pub ok: bool,
    /// Why not, when `ok` is false.
    pub error: Option<String>,
    /// A tree that did not load: every problem as `file:line:column: message`.
    pub diagnostics: Vec<String>,
    /// What loaded but is probably a mistake, as `file:line:column: warning: message`.
    pub warnings: Vec<String>,
    /// The server's state after the command.
    pub server: ServerStatus,
}

/// `lines`, at most [`MAX_REPLY_DIAGNOSTICS`] of them, the last saying how many were left out.
pub fn bounded_lines(mut lines: Vec<String>) -> Vec<String> {
    if lines.len() > MAX_REPLY_DIAGNOSTICS {
        let more = lines.len() - (MAX_REPLY_DIAGNOSTICS - 1);
        lines.truncate(MAX_REPLY_DIAGNOSTICS - 1);
        lines.push(format!("… and {more} more"));
    }
    lines
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn bad_requests_say_what_was_wrong_and_what_is_valid() {
        let ok = crate::codec::encode(&PlainRequest::default()).unwrap();
        assert_eq!(
            ExecutorRequest::decode("status", &ok).unwrap(),
            ExecutorRequest::Status
        );
        assert_eq!(
            ExecutorRequest::decode("halt", &[]).unwrap(),
            ExecutorRequest::Halt
        );
        let err = ExecutorRequest::decode("stop", &ok).unwrap_err();
        assert!(
            err.contains("unknown command `stop` (valid: load, start, halt, status, swap)"),
            "{err}"
        );
        let err = ExecutorRequest::decode("start", b"\xa1\x61v").unwrap_err();
        assert!(err.contains("expected a CBOR map {v: 1}"), "{err}");
        let v2 = crate::codec::encode(&PlainRequest { v: 2 }).unwrap();
        let err = ExecutorRequest::decode("start", &v2).unwrap_err();
        assert!(
            err.contains("protocol version 2; this server speaks version 1"),
            "{err}"
        );
        // A request of another version with a field this version does not know: the version
        // is what is wrong.
        let mut v2_load = std::collections::BTreeMap::new();
        v2_load.insert("v", ciborium::Value::Integer(2.into()));
        v2_load.insert("xml", ciborium::Value::Text("<root/>".into()));
        v2_load.insert("priority", ciborium::Value::Integer(3.into()));
        let err =
            ExecutorRequest::decode("load", &crate::codec::encode(&v2_load).unwrap()).unwrap_err();
        assert!(
            err.contains("protocol version 2; this server speaks version 1"),
            "{err}"
        );
        let both = LoadRequest {
            xml: Some("<root/>".into()),
            path: Some("a.xml".into()),
            ..LoadRequest::default()
        };
        let err =
            ExecutorRequest::decode("load", &crate::codec::encode(&both).unwrap()).unwrap_err();
        assert!(err.contains("not both"), "{err}");
        let neither = crate::codec::encode(&LoadRequest::default()).unwrap();
        let err = ExecutorRequest::decode("swap", &neither).unwrap_err();
        assert!(err.contains("give the tree as `xml`"), "{err}");
        let mut typo = BTreeMap::new();
        typo.insert("xml", "<root/>");
        typo.insert("blackbord", "x");
        let err =
            ExecutorRequest::decode("load", &crate::codec::encode(&typo).unwrap()).unwrap_err();
        assert!(err.contains("blackbord"), "{err}");
        let huge = vec![0u8; MAX_EXECUTOR_REQUEST_BYTES + 1];
        let err = ExecutorRequest::decode("load", &huge).unwrap_err();
        assert!(err.contains("at most 4194304"), "{err}");
    }

    #[test]
    fn long_diagnostic_lists_are_cut_with_a_count() {
        let lines: Vec<String> = (0..250).map(|k| k.to_string()).collect();
        let cut = bounded_lines(lines);
        assert_eq!(cut.len(), MAX_REPLY_DIAGNOSTICS);
        assert_eq!(cut.last().unwrap(), "… and 151 more");
    }
}
