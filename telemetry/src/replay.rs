//! Reading a recording back: the CBOR channels the [`Recorder`](crate::Recorder) wrote (one
//! per Zenoh key expression), decoded by the topic table of `interfaces::topics` into
//! [`Published`] messages, in recording order.
//!
//! A file whose recording process was killed has no summary section: it is read up to its
//! last complete chunk, and [`Recording::ended_early`] says why reading stopped.

use std::collections::BTreeMap;

use interfaces::topics::{self, Published};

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
    /// `(log time in ns, message)`, in recording order.
    pub entries: Vec<(u64, Published)>,
    /// Messages read, on every channel.
    pub messages: u64,
    /// Messages per channel topic.
    pub channels: BTreeMap<String, u64>,
    /// Messages on published topics that did not decode: `topic at NS ns: why`.
    pub undecodable: Vec<String>,
    /// Why reading stopped before the end of a complete file.
    pub ended_early: Option<String>,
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
            match topics::suffix(topic).and_then(|k| Published::decode(k, &message.data)) {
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
