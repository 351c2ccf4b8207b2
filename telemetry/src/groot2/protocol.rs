//! The byte layouts of BehaviorTree.CPP's `groot2_protocol.h` (protocol 2).
//!
//! Every request and reply is a multipart ZeroMQ message. The first frame of a request is a
//! [`RequestHeader`] of 6 bytes; the first frame of a reply is a [`ReplyHeader`] of 22 bytes
//! that repeats the request's type and id. Integers are little-endian (the header copies
//! them with `memcpy` on the little-endian machines BehaviorTree.CPP runs on).

use interfaces::NodeStatus;

/// `kProtocolID`.
pub const PROTOCOL_ID: u8 = 2;

/// Bytes of a request header: `protocol` (u8), `type` (u8), `unique_id` (u32).
pub const REQUEST_HEADER_LEN: usize = 6;

/// Bytes of a reply header: the request header and the 16-byte tree UUID.
pub const REPLY_HEADER_LEN: usize = REQUEST_HEADER_LEN + 16;

/// Bytes of one node in the status buffer: `uid` (u16), `status` (u8).
pub const STATUS_ENTRY_LEN: usize = 3;

/// Bytes of one recorded transition: microseconds since recording started (the low 6 bytes
/// of a u64), `uid` (u16), `status` (u8).
pub const TRANSITION_LEN: usize = 9;

/// `RequestType`: the first byte after the protocol id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RequestType {
    /// `FULLTREE` (`T`): the tree as XML.
    FullTree,
    /// `STATUS` (`S`): every node's status.
    Status,
    /// `BLACKBOARD` (`B`): the entries of the blackboards named in the second frame.
    Blackboard,
    /// `HOOK_INSERT` (`I`).
    HookInsert,
    /// `HOOK_REMOVE` (`R`).
    HookRemove,
    /// `BREAKPOINT_REACHED` (`N`), only ever published by the executor.
    BreakpointReached,
    /// `BREAKPOINT_UNLOCK` (`U`).
    BreakpointUnlock,
    /// `HOOKS_DUMP` (`D`).
    HooksDump,
    /// `REMOVE_ALL_HOOKS` (`A`).
    RemoveAllHooks,
    /// `DISABLE_ALL_HOOKS` (`X`).
    DisableAllHooks,
    /// `TOGGLE_RECORDING` (`r`).
    ToggleRecording,
    /// `GET_TRANSITIONS` (`t`).
    GetTransitions,
    /// Any other byte.
    Other(u8),
}

impl RequestType {
    /// The type of byte `b`.
    pub fn from_byte(b: u8) -> Self {
        match b {
            b'T' => Self::FullTree,
            b'S' => Self::Status,
            b'B' => Self::Blackboard,
            b'I' => Self::HookInsert,
            b'R' => Self::HookRemove,
            b'N' => Self::BreakpointReached,
            b'U' => Self::BreakpointUnlock,
            b'D' => Self::HooksDump,
            b'A' => Self::RemoveAllHooks,
            b'X' => Self::DisableAllHooks,
            b'r' => Self::ToggleRecording,
            b't' => Self::GetTransitions,
            other => Self::Other(other),
        }
    }
}

/// `RequestHeader`: protocol, type (kept as its byte, echoed in the reply) and id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RequestHeader {
    /// `protocol`.
    pub protocol: u8,
    /// `type`, as sent.
    pub type_byte: u8,
    /// `unique_id`: the client's, repeated in the reply.
    pub unique_id: u32,
}

impl RequestHeader {
    /// Reads the 6-byte first frame of a request; `None` for any other length.
    pub fn parse(frame: &[u8]) -> Option<Self> {
        let [protocol, type_byte, a, b, c, d] = *frame else {
            return None;
        };
        Some(Self {
            protocol,
            type_byte,
            unique_id: u32::from_le_bytes([a, b, c, d]),
        })
    }

    /// The request's type.
    pub fn request_type(&self) -> RequestType {
        RequestType::from_byte(self.type_byte)
    }

    /// The reply header for this request: protocol [`PROTOCOL_ID`], the same type and id,
    /// then the tree's UUID (`SerializeHeader(ReplyHeader)`).
    pub fn reply(&self, tree_uuid: &[u8; 16]) -> [u8; REPLY_HEADER_LEN] {
        let mut out = [0u8; REPLY_HEADER_LEN];
        out[0] = PROTOCOL_ID;
        out[1] = self.type_byte;
        out[2..6].copy_from_slice(&self.unique_id.to_le_bytes());
        out[6..].copy_from_slice(tree_uuid);
        out
    }
}

/// A node's status as the status buffer holds it (`NodeStatus`'s values: IDLE 0, RUNNING 1,
/// SUCCESS 2, FAILURE 3, SKIPPED 4); a node back to IDLE is `10 +` the status it left, as
/// `Groot2Publisher::callback` writes it, so that Groot2 can still colour it.
pub fn status_code(previous: NodeStatus, status: NodeStatus) -> u8 {
    fn code(s: NodeStatus) -> u8 {
        match s {
            NodeStatus::Idle => 0,
            NodeStatus::Running => 1,
            NodeStatus::Success => 2,
            NodeStatus::Failure => 3,
            NodeStatus::Skipped => 4,
        }
    }
    if status == NodeStatus::Idle {
        10 + code(previous)
    } else {
        code(status)
    }
}

/// Appends one status-buffer entry.
pub fn push_status_entry(buffer: &mut Vec<u8>, uid: u16, code: u8) {
    buffer.extend_from_slice(&uid.to_le_bytes());
    buffer.push(code);
}

/// Appends one recorded transition (`GET_TRANSITIONS`).
pub fn push_transition(buffer: &mut Vec<u8>, micros: u64, uid: u16, code: u8) {
    buffer.extend_from_slice(&micros.to_le_bytes()[..6]);
    buffer.extend_from_slice(&uid.to_le_bytes());
    buffer.push(code);
}

/// A random version-4 UUID, as `CreateRandomUUID` makes one per server: from the wall
/// clock, the process and a counter, hashed with a random key (Groot2 only compares it with
/// the UUID it saw last, to notice a new tree).
pub fn random_uuid() -> [u8; 16] {
    use std::hash::{BuildHasher, Hasher};
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let count = COUNTER.fetch_add(1, Ordering::Relaxed);
    let state = std::collections::hash_map::RandomState::new();
    let mut out = [0u8; 16];
    for (k, half) in out.chunks_exact_mut(8).enumerate() {
        let mut h = state.build_hasher();
        h.write_u64(now);
        h.write_u32(std::process::id());
        h.write_u64(count);
        h.write_usize(k);
        half.copy_from_slice(&h.finish().to_le_bytes());
    }
    out[8] = (out[8] & 0xBF) | 0x80;
    out[6] = (out[6] & 0x4F) | 0x40;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_and_reply_headers_follow_serialize_header() {
        // protocol 2, type 'S', unique_id 0x04030201 little-endian
        let request = RequestHeader::parse(&[2, b'S', 1, 2, 3, 4]);
        let Some(request) = request else {
            panic!("a 6-byte header parses");
        };
        assert_eq!(request.unique_id, 0x0403_0201);
        assert_eq!(request.request_type(), RequestType::Status);
        let uuid = [7u8; 16];
        let reply = request.reply(&uuid);
        assert_eq!(&reply[..6], &[2, b'S', 1, 2, 3, 4]);
        assert_eq!(&reply[6..], &uuid);
        assert!(RequestHeader::parse(&[2, b'S', 1, 2, 3]).is_none());
        assert!(RequestHeader::parse(&[2, b'S', 1, 2, 3, 4, 5]).is_none());
    }

    #[test]
    fn idle_is_ten_plus_the_status_left() {
        assert_eq!(status_code(NodeStatus::Idle, NodeStatus::Running), 1);
        assert_eq!(status_code(NodeStatus::Running, NodeStatus::Success), 2);
        assert_eq!(status_code(NodeStatus::Running, NodeStatus::Failure), 3);
        assert_eq!(status_code(NodeStatus::Idle, NodeStatus::Skipped), 4);
        assert_eq!(status_code(NodeStatus::Success, NodeStatus::Idle), 12);
        assert_eq!(status_code(NodeStatus::Running, NodeStatus::Idle), 11);
    }

    #[test]
    fn entries_and_transitions_have_the_header_sizes() {
        let mut status = Vec::new();
        push_status_entry(&mut status, 0x0102, 3);
        assert_eq!(status, [0x02, 0x01, 3]);
        assert_eq!(status.len(), STATUS_ENTRY_LEN);
        let mut t = Vec::new();
        push_transition(&mut t, 0x0000_0605_0403_0201, 0x0807, 2);
        assert_eq!(t, [1, 2, 3, 4, 5, 6, 7, 8, 2]);
        assert_eq!(t.len(), TRANSITION_LEN);
    }

    #[test]
    fn uuids_are_version_4_and_differ() {
        let (a, b) = (random_uuid(), random_uuid());
        assert_ne!(a, b);
        assert_eq!(a[6] & 0xF0, 0x40);
        assert_eq!(a[8] & 0xC0, 0x80);
    }
}
