//! Reading a recording back: the CBOR channels the [`Recorder`](crate::Recorder) wrote (one
//! per Zenoh key expression), decoded into the messages of `interfaces`, in recording order.
//!
//! A file whose recording process was killed has no summary section: it is read up to its
//! last complete chunk, and [`Recording::ended_early`] says why reading stopped.

use std::collections::BTreeMap;

use interfaces::{
    DepthFrame, NodeTransition, PerceptionInput, RunOutcome, SceneObjects, ServiceCall,
    TreeStructure, codec,
};

/// One recorded message of interest.
#[derive(Debug, Clone)]
pub enum Entry {
    /// `executive/structure`.
    Structure(TreeStructure),
    /// `executive/status`.
    Transition(NodeTransition),
    /// `executive/calls`.
    Call(ServiceCall),
    /// `executive/outcome`.
    Outcome(RunOutcome),
    /// `robot/camera/depth`.
    Frame(Box<DepthFrame>),
    /// `perception/input`: a frame perception was triggered on.
    Input(Box<PerceptionInput>),
    /// `perception/objects`.
    Scene(Box<SceneObjects>),
}

/// The bytes every MCAP file starts with (the MCAP specification, "Magic").
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Why a recording cannot be read at all.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The bytes do not start with MCAP's magic.
    #[error(
        "is not an MCAP file (it does not start with MCAP's magic bytes); give a recording \
         written by `mantis run --record` or `mantis exec --record`"
    )]
    NotMcap,
    /// The MCAP reader refused the file before its first message.
    #[error("is not an MCAP file: {0}")]
    Unreadable(String),
}

/// What was read from a recording.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// `(log time in ns, entry)`, in recording order.
    pub entries: Vec<(u64, Entry)>,
    /// Messages read, on every channel.
    pub messages: u64,
    /// Messages per channel topic.
    pub channels: BTreeMap<String, u64>,
    /// Messages on known keys that did not decode: `topic at NS ns: why`.
    pub undecodable: Vec<String>,
    /// Why reading stopped before the end of a complete file.
    pub ended_early: Option<String>,
}

/// The part of a key expression after `mantis/<robot>/`.
fn suffix(topic: &str) -> Option<&str> {
    let rest = topic.strip_prefix("mantis/")?;
    rest.split_once('/').map(|(_, s)| s)
}

fn decode_entry(topic: &str, data: &[u8]) -> Option<Result<Entry, codec::CodecError>> {
    let entry = match suffix(topic)? {
        "executive/structure" => codec::decode(data).map(Entry::Structure),
        "executive/status" => codec::decode(data).map(Entry::Transition),
        "executive/calls" => codec::decode(data).map(Entry::Call),
        "executive/outcome" => codec::decode(data).map(Entry::Outcome),
        "robot/camera/depth" => codec::decode(data).map(|f| Entry::Frame(Box::new(f))),
        "perception/objects" => codec::decode(data).map(|s| Entry::Scene(Box::new(s))),
        "perception/input" => codec::decode(data).map(|i| Entry::Input(Box::new(i))),
        _ => return None,
    };
    Some(entry)
}

impl Recording {
    /// Reads the messages of an MCAP file's bytes, up to the end or its last complete chunk.
    pub fn read(bytes: &[u8]) -> Result<Self, ReplayError> {
        if !bytes.starts_with(MCAP_MAGIC) {
            return Err(ReplayError::NotMcap);
        }
        let stream =
            mcap::MessageStream::new(bytes).map_err(|e| ReplayError::Unreadable(e.to_string()))?;
        let mut r = Recording::default();
        for message in stream {
            let message = match message {
                Ok(m) => m,
                Err(e) => {
                    r.ended_early = Some(e.to_string());
                    break;
                }
            };
            r.messages += 1;
            let topic = &message.channel.topic;
            *r.channels.entry(topic.clone()).or_default() += 1;
            if message.channel.message_encoding != "cbor" {
                continue;
            }
            match decode_entry(topic, &message.data) {
                Some(Ok(entry)) => r.entries.push((message.log_time, entry)),
                Some(Err(e)) => r
                    .undecodable
                    .push(format!("{topic} at {} ns: {e}", message.log_time)),
                None => {}
            }
        }
        Ok(r)
    }
}
