//! rmw_zenoh's wire conventions (ros2/rmw_zenoh, `docs/design.md`): the key expression a
//! topic's samples are put on, the liveliness tokens that announce nodes and endpoints to
//! the ROS 2 graph (`ros2 node list`, `ros2 topic list`), and the attachment every sample
//! carries.
//!
//! - Topic key expression: `<domain id>/<topic without its leading slash>/<DDS type
//!   name>/<type hash>`, e.g. `0/camera/depth/image_raw/sensor_msgs::msg::dds_::Image_/RIHS01_…`.
//! - Liveliness token: `@ros2_lv/<domain id>/<session id>/<node id>/<entity id>/<kind>/
//!   <enclave>/<namespace>/<node name>` for a node (`NN`), followed by `/<topic>/<DDS type
//!   name>/<type hash>/<QoS>` for a publisher (`MP`) or subscription (`MS`); in each
//!   name `/` is written `%` (the root namespace `/` is `%`). The QoS is
//!   `reliability:durability:history,depth:deadline s,ns:lifespan s,ns:liveliness,lease s,ns`
//!   with every value rmw_zenoh's default has (reliable, volatile, keep last 42, infinite
//!   durations, automatic liveliness) left empty.
//! - Attachment: the sample's sequence number (`int64`), its source timestamp (`int64`,
//!   nanoseconds since the epoch) and the source's 16-byte GID, serialized as Zenoh's
//!   serializer writes them: two little-endian 8-byte integers, then the GID as a sequence
//!   (its length 16 as a LEB128 varint, one byte, then the bytes) — 33 bytes.

use sha2::{Digest, Sha256};

/// The admin space rmw_zenoh's liveliness tokens live under.
pub const LIVELINESS_ADMIN_SPACE: &str = "@ros2_lv";

/// rmw_zenoh's default history depth (left out of a token's QoS when equal).
const DEFAULT_DEPTH: u32 = 42;

/// A name that is not a valid ROS 2 name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum NameError {
    /// A node name, namespace or topic name with characters ROS 2 does not allow.
    #[error(
        "{what} `{name}` is not a ROS 2 name: {problem}; use letters, digits and `_`, tokens \
         separated by `/`, none starting with a digit (e.g. /camera/depth/image_raw)"
    )]
    Invalid {
        /// Node name, namespace or topic.
        what: &'static str,
        /// The name given.
        name: String,
        /// What is wrong.
        problem: &'static str,
    },
}

fn check_tokens(what: &'static str, name: &str, tokens: &str) -> Result<(), NameError> {
    let invalid = |problem| NameError::Invalid {
        what,
        name: name.to_owned(),
        problem,
    };
    for token in tokens.split('/') {
        if token.is_empty() {
            return Err(invalid("it has an empty token (`//` or a trailing `/`)"));
        }
        if token.starts_with(|c: char| c.is_ascii_digit()) {
            return Err(invalid("a token starts with a digit"));
        }
        if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(invalid(
                "it has a character other than a letter, digit, `_` or `/`",
            ));
        }
    }
    Ok(())
}

/// A ROS 2 node's identity on the graph: its domain, namespace and name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeName {
    domain_id: u32,
    namespace: String,
    name: String,
}

impl NodeName {
    /// The node `name` in `namespace` (`/` or `/a/b`) on ROS domain `domain_id`.
    pub fn new(domain_id: u32, namespace: &str, name: &str) -> Result<Self, NameError> {
        check_tokens("node name", name, name)?;
        if name.contains('/') {
            return Err(NameError::Invalid {
                what: "node name",
                name: name.to_owned(),
                problem: "a node name has no `/`",
            });
        }
        if namespace != "/" {
            let Some(tokens) = namespace.strip_prefix('/') else {
                return Err(NameError::Invalid {
                    what: "namespace",
                    name: namespace.to_owned(),
                    problem: "a namespace starts with `/`",
                });
            };
            check_tokens("namespace", namespace, tokens)?;
        }
        Ok(NodeName {
            domain_id,
            namespace: namespace.to_owned(),
            name: name.to_owned(),
        })
    }

    /// The ROS domain id.
    pub fn domain_id(&self) -> u32 {
        self.domain_id
    }

    /// The namespace, `/` or `/a/b`.
    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The fully qualified name of `topic`: itself when absolute (`/tf`), else in the node's
    /// namespace (`depth` in `/robot` is `/robot/depth`).
    pub fn resolve_topic(&self, topic: &str) -> Result<String, NameError> {
        let absolute = if topic.starts_with('/') {
            topic.to_owned()
        } else if self.namespace == "/" {
            format!("/{topic}")
        } else {
            format!("{}/{topic}", self.namespace)
        };
        check_tokens("topic", topic, &absolute[1..])?;
        Ok(absolute)
    }
}

/// Delivery guarantee of an endpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reliability {
    /// Retried until delivered (rmw_zenoh's default).
    Reliable,
    /// May drop samples (the sensor-data profile).
    BestEffort,
}

/// Whether late subscribers get earlier samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Only samples published after they joined (rmw_zenoh's default).
    Volatile,
    /// The last `depth` samples too (`/tf_static`, maps).
    TransientLocal,
}

/// The QoS of an endpoint as its liveliness token states it (history keep-last, infinite
/// deadline, lifespan and lease, automatic liveliness).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// Keep-last history depth.
    pub depth: u32,
}

impl Qos {
    /// ROS 2's default profile: reliable, volatile, keep last 10.
    pub const DEFAULT: Qos = Qos {
        reliability: Reliability::Reliable,
        durability: Durability::Volatile,
        depth: 10,
    };
    /// ROS 2's sensor-data profile: best effort, volatile, keep last 5.
    pub const SENSOR_DATA: Qos = Qos {
        reliability: Reliability::BestEffort,
        durability: Durability::Volatile,
        depth: 5,
    };

    /// The QoS part of a liveliness token (module docs).
    pub fn token_part(&self) -> String {
        // rmw_qos_reliability_policy_e: RELIABLE 1, BEST_EFFORT 2; durability: TRANSIENT_LOCAL
        // 1, VOLATILE 2; rmw_zenoh's defaults (reliable, volatile) are left empty.
        let reliability = match self.reliability {
            Reliability::Reliable => "",
            Reliability::BestEffort => "2",
        };
        let durability = match self.durability {
            Durability::Volatile => "",
            Durability::TransientLocal => "1",
        };
        let depth = if self.depth == DEFAULT_DEPTH {
            String::new()
        } else {
            self.depth.to_string()
        };
        format!("{reliability}:{durability}:,{depth}:,:,:,,")
    }
}

/// The key expression rmw_zenoh puts a topic's samples on.
pub fn topic_key_expr(domain_id: u32, topic: &str, dds_type_name: &str, type_hash: &str) -> String {
    let topic = topic.trim_matches('/');
    format!("{domain_id}/{topic}/{dds_type_name}/{type_hash}")
}

/// `/` written as `%`, as liveliness tokens write names.
fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// What an entity's liveliness token announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntityKind {
    /// A node (`NN`).
    Node,
    /// A publisher (`MP`).
    Publisher,
    /// A subscription (`MS`).
    Subscription,
}

impl EntityKind {
    fn code(self) -> &'static str {
        match self {
            EntityKind::Node => "NN",
            EntityKind::Publisher => "MP",
            EntityKind::Subscription => "MS",
        }
    }
}

/// A publisher's or subscription's topic as its token names it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// Fully qualified topic name (`/camera/depth/image_raw`).
    pub topic: String,
    /// DDS type name (`sensor_msgs::msg::dds_::Image_`).
    pub dds_type_name: String,
    /// Type hash (`RIHS01_…`).
    pub type_hash: String,
    /// QoS.
    pub qos: Qos,
}

/// One entity's place on the graph: the Zenoh session it lives in (`session_id`, the session's
/// Zenoh id in hex), the node and the entity's ids within that session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EntityIds<'a> {
    /// The Zenoh session id, lowercase hex.
    pub session_id: &'a str,
    /// The node's id within the session.
    pub node_id: u32,
    /// The entity's id within the session (a node's own token uses its node id).
    pub entity_id: u32,
}

/// The liveliness token of a node (`endpoint` None, `kind` [`EntityKind::Node`]) or of one
/// of its endpoints.
pub fn liveliness_token(
    node: &NodeName,
    ids: EntityIds<'_>,
    kind: EntityKind,
    endpoint: Option<&Endpoint>,
) -> String {
    let mut token = format!(
        "{LIVELINESS_ADMIN_SPACE}/{}/{}/{}/{}/{}/%/{}/{}",
        node.domain_id,
        ids.session_id,
        ids.node_id,
        ids.entity_id,
        kind.code(),
        mangle(&node.namespace),
        mangle(&node.name)
    );
    if let Some(e) = endpoint {
        token.push_str(&format!(
            "/{}/{}/{}/{}",
            mangle(&e.topic),
            mangle(&e.dds_type_name),
            mangle(&e.type_hash),
            e.qos.token_part()
        ));
    }
    token
}

/// A 16-byte GID for the entity whose liveliness token is `token`: the first 16 bytes of
/// its SHA-256 (rmw_zenoh hashes the token too, with XXH3-128; receivers only compare GIDs).
pub fn gid(token: &str) -> [u8; 16] {
    let digest = Sha256::digest(token.as_bytes());
    let mut out = [0u8; 16];
    out.copy_from_slice(&digest[..16]);
    out
}

/// The attachment of an rmw_zenoh sample (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Attachment {
    /// The publisher's count of samples, from 1.
    pub sequence_number: i64,
    /// When the sample was published, nanoseconds since the epoch.
    pub source_timestamp_ns: i64,
    /// The publisher's GID.
    pub source_gid: [u8; 16],
}

/// Bytes that are not an rmw_zenoh attachment.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "an rmw_zenoh attachment is 33 bytes (sequence number, timestamp, GID length 16, GID); got {len} bytes{detail}"
)]
pub struct AttachmentError {
    len: usize,
    detail: String,
}

impl Attachment {
    /// The attachment's 33 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(33);
        out.extend_from_slice(&self.sequence_number.to_le_bytes());
        out.extend_from_slice(&self.source_timestamp_ns.to_le_bytes());
        out.push(16);
        out.extend_from_slice(&self.source_gid);
        out
    }

    /// Reads an attachment.
    pub fn decode(bytes: &[u8]) -> Result<Self, AttachmentError> {
        let error = |detail: String| AttachmentError {
            len: bytes.len(),
            detail,
        };
        let ([seq, stamp], rest) = match bytes.split_first_chunk::<16>() {
            Some((head, rest)) => {
                let (a, b) = head.split_at(8);
                ([a, b], rest)
            }
            None => return Err(error(String::new())),
        };
        let Some((&16, gid)) = rest.split_first() else {
            return Err(error(format!(
                ", the GID length is {:?}",
                rest.first().copied()
            )));
        };
        let Ok(source_gid) = <[u8; 16]>::try_from(gid) else {
            return Err(error(format!(", with {} GID bytes", gid.len())));
        };
        let int = |b: &[u8]| {
            let mut a = [0u8; 8];
            a.copy_from_slice(b);
            i64::from_le_bytes(a)
        };
        Ok(Attachment {
            sequence_number: int(seq),
            source_timestamp_ns: int(stamp),
            source_gid,
        })
    }
}
