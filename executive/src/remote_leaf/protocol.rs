//! The remote-leaf wire protocol (version [`PROTOCOL_VERSION`]): the announced node model,
//! the tick and halt requests, the replies, their size bounds and their checks.
//!
//! Every payload is CBOR (a map with text keys). docs/remote-leaves.md is the reference for
//! other languages; this module is its Rust side.

use std::collections::BTreeMap;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::model::{NodeKind, NodeModel, PortDirection};
use crate::value::PortValue;

/// The protocol version this executive speaks (`v` of every payload).
pub const PROTOCOL_VERSION: u32 = 1;
/// Largest announced model, bytes.
pub const MAX_MODEL_BYTES: usize = 64 * 1024;
/// Largest tick request or reply, bytes.
pub const MAX_MESSAGE_BYTES: usize = 1024 * 1024;
/// Most ports a remote model may declare.
pub const MAX_PORTS: usize = 64;
/// Longest failure reason kept from a reply, characters (the rest is cut with `…`).
pub const MAX_REASON_CHARS: usize = 2000;
/// Reply timeout when the model gives none, seconds.
pub const DEFAULT_TIMEOUT_S: f64 = 5.0;
/// Pause between two ticks of a running remote leaf when the model gives none, milliseconds.
pub const DEFAULT_POLL_MS: f64 = 20.0;

/// A node model as a remote process announces it under `mantis/<robot>/nodes/<id>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Announcement {
    /// Protocol version.
    pub v: u32,
    /// Registration ID: letters, digits and `_`.
    pub id: String,
    /// `action` or `condition`.
    pub kind: String,
    /// What the node does.
    #[serde(default)]
    pub description: String,
    /// Who serves it (program and process id), named in failure reasons.
    pub process: String,
    /// Longest wait for a reply to one tick or halt, seconds.
    #[serde(default)]
    pub timeout_s: Option<f64>,
    /// Pause between two ticks while the leaf is running, milliseconds.
    #[serde(default)]
    pub poll_ms: Option<f64>,
    /// Ports in declaration order.
    #[serde(default)]
    pub ports: Vec<PortAnnouncement>,
}

/// One port of an [`Announcement`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PortAnnouncement {
    /// Attribute name.
    pub name: String,
    /// `input`, `output` or `inout`.
    pub direction: String,
    /// `bool`, `int`, `double` or `string`.
    #[serde(rename = "type")]
    pub type_name: String,
    /// Default literal of an input port.
    #[serde(default)]
    pub default: Option<String>,
    /// What the port means.
    #[serde(default)]
    pub description: String,
}

/// The value types a remote port may carry, as CBOR has them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WireType {
    /// CBOR `true`/`false`; BehaviorTree.CPP `bool`.
    Bool,
    /// CBOR integer; BehaviorTree.CPP `long` (64 bits).
    Int,
    /// CBOR float (an integer is accepted); `double`.
    Double,
    /// CBOR text; `std::string`.
    String,
}

impl WireType {
    /// The names a model may use for each type.
    pub const VALID: &'static str = "bool, int, double, string";

    /// The name models use for it.
    pub fn name(self) -> &'static str {
        match self {
            WireType::Bool => "bool",
            WireType::Int => "int",
            WireType::Double => "double",
            WireType::String => "string",
        }
    }

    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "bool" => WireType::Bool,
            "int" | "long" => WireType::Int,
            "double" => WireType::Double,
            "string" | "std::string" => WireType::String,
            _ => return None,
        })
    }
}

/// A port value on the wire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum WireValue {
    /// A boolean.
    Bool(bool),
    /// An integer.
    Int(i64),
    /// A float.
    Double(f64),
    /// Text.
    Text(String),
}

impl WireValue {
    fn kind(&self) -> &'static str {
        match self {
            WireValue::Bool(_) => "bool",
            WireValue::Int(_) => "int",
            WireValue::Double(_) => "double",
            WireValue::Text(_) => "string",
        }
    }
}

/// A tick (`op: "tick"`) or halt (`op: "halt"`) request.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TickRequest {
    /// Protocol version.
    pub v: u32,
    /// `tick` or `halt`.
    pub op: String,
    /// The run: one start of the node, unique per executive session.
    pub run: String,
    /// 0 on the tick that starts the run, then 1, 2, …
    pub tick: u64,
    /// Input and inout port values (a tick only).
    #[serde(default)]
    pub inputs: BTreeMap<String, WireValue>,
}

/// What a process answers to a [`TickRequest`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TickReply {
    /// Protocol version.
    pub v: u32,
    /// The run asked about.
    pub run: String,
    /// `running`, `success`, `failure` (tick) or `halted` (halt).
    pub status: String,
    /// Output and inout port values to write.
    #[serde(default)]
    pub outputs: BTreeMap<String, WireValue>,
    /// Why it failed.
    #[serde(default)]
    pub reason: Option<String>,
}

/// Where a run stands after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplyStatus {
    /// Still going: tick again.
    Running,
    /// Done.
    Success,
    /// Done, failed.
    Failure,
    /// Acknowledged a halt.
    Halted,
}

/// A validated remote node model: what the registry registers and the leaf needs to call it.
#[derive(Debug, Clone)]
pub struct RemoteLeafModel {
    /// The node model (typed ports, so loading checks literals and entry types).
    pub model: NodeModel,
    /// Who serves it, as announced.
    pub process: String,
    /// Longest wait for one reply.
    pub timeout: Duration,
    /// Pause between two ticks of a running leaf.
    pub poll: Duration,
    /// The wire type of each port, in model order.
    pub port_types: Vec<(String, PortDirection, WireType)>,
}

/// An announcement that cannot be used, with what would be valid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("remote node model `{id}`: {message}")]
pub struct ModelError {
    /// The announced ID (or the key when there is none).
    pub id: String,
    /// What is wrong.
    pub message: String,
}

fn seconds(field: &str, value: Option<f64>, default: f64, max: f64) -> Result<Duration, String> {
    let v = value.unwrap_or(default);
    if !(v.is_finite() && v > 0.0 && v <= max) {
        return Err(format!("{field} is {v}; give a number > 0 and ≤ {max}"));
    }
    Ok(Duration::from_secs_f64(v))
}

/// A name that can be an XML element or attribute name: letters, digits and `_`, not a digit
/// first.
fn valid_id(id: &str) -> bool {
    id.len() <= 128
        && id.chars().next().is_some_and(|c| !c.is_ascii_digit())
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Adds one port of wire type `ty` to `model`, typed as the matching Rust type.
fn add_port(
    model: NodeModel,
    port: &PortAnnouncement,
    direction: PortDirection,
    ty: WireType,
) -> Result<NodeModel, String> {
    fn typed<T: PortValue>(
        model: NodeModel,
        p: &PortAnnouncement,
        direction: PortDirection,
    ) -> Result<NodeModel, String> {
        let (name, description) = (p.name.as_str(), p.description.as_str());
        Ok(match (direction, &p.default) {
            (PortDirection::Input, Some(default)) => {
                T::parse_port(default)
                    .map_err(|e| format!("port `{name}`: default `{default}`: {e}"))?;
                model.input_default::<T>(name, default, description)
            }
            (PortDirection::Input, None) => model.input::<T>(name, description),
            (_, Some(_)) => {
                return Err(format!("port `{name}`: only input ports take a default"));
            }
            (PortDirection::Output, None) => model.output::<T>(name, description),
            (PortDirection::InOut, None) => model.inout::<T>(name, description),
        })
    }
    match ty {
        WireType::Bool => typed::<bool>(model, port, direction),
        WireType::Int => typed::<i64>(model, port, direction),
        WireType::Double => typed::<f64>(model, port, direction),
        WireType::String => typed::<String>(model, port, direction),
    }
}

impl RemoteLeafModel {
    /// Checks an announcement: version, ID, kind, port names, directions and types, defaults,
    /// timeouts, bounds.
    pub fn from_announcement(a: &Announcement) -> Result<Self, ModelError> {
        let fail = |message: String| ModelError {
            id: a.id.clone(),
            message,
        };
        if a.v != PROTOCOL_VERSION {
            return Err(fail(format!(
                "protocol version {}, this executive speaks {PROTOCOL_VERSION}",
                a.v
            )));
        }
        if !valid_id(&a.id) {
            return Err(fail(
                "the ID must be 1 to 128 letters, digits or `_`, not a digit first".to_string(),
            ));
        }
        let kind = match a.kind.as_str() {
            "action" => NodeKind::Action,
            "condition" => NodeKind::Condition,
            other => {
                return Err(fail(format!(
                    "kind `{other}`; a remote leaf is an `action` or a `condition`"
                )));
            }
        };
        if a.ports.len() > MAX_PORTS {
            return Err(fail(format!(
                "{} ports; at most {MAX_PORTS}",
                a.ports.len()
            )));
        }
        let timeout = seconds("timeout_s", a.timeout_s, DEFAULT_TIMEOUT_S, 3600.0).map_err(fail)?;
        // Checked in the field's own unit, so that the message names it.
        let poll = seconds("poll_ms", a.poll_ms, DEFAULT_POLL_MS, 60_000.0)
            .map_err(fail)?
            .div_f64(1e3);
        let mut model = NodeModel::new(kind, &a.id).describe(&a.description);
        let mut port_types = Vec::with_capacity(a.ports.len());
        for p in &a.ports {
            if !valid_id(&p.name) || p.name.starts_with('_') {
                return Err(fail(format!(
                    "port name `{}`: use letters, digits and `_`, neither `_` nor a digit first",
                    p.name
                )));
            }
            if port_types.iter().any(|(n, _, _)| n == &p.name) {
                return Err(fail(format!("port `{}` is declared twice", p.name)));
            }
            let direction = match p.direction.as_str() {
                "input" => PortDirection::Input,
                "output" => PortDirection::Output,
                "inout" => PortDirection::InOut,
                other => {
                    return Err(fail(format!(
                        "port `{}`: direction `{other}` (valid: input, output, inout)",
                        p.name
                    )));
                }
            };
            let Some(ty) = WireType::parse(&p.type_name) else {
                return Err(fail(format!(
                    "port `{}`: type `{}` (valid: {})",
                    p.name,
                    p.type_name,
                    WireType::VALID
                )));
            };
            model = add_port(model, p, direction, ty).map_err(fail)?;
            port_types.push((p.name.clone(), direction, ty));
        }
        Ok(RemoteLeafModel {
            model,
            process: a.process.chars().take(200).collect(),
            timeout,
            poll,
            port_types,
        })
    }

    /// Decodes and checks an announcement's CBOR payload.
    pub fn from_cbor(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() > MAX_MODEL_BYTES {
            return Err(format!(
                "the model is {} bytes; at most {MAX_MODEL_BYTES}",
                bytes.len()
            ));
        }
        let a: Announcement = interfaces::codec::decode(bytes).map_err(|e| e.to_string())?;
        Self::from_announcement(&a).map_err(|e| e.to_string())
    }

    /// The registration ID.
    pub fn id(&self) -> &str {
        &self.model.id
    }

    /// The wire type of an output or inout port.
    pub(crate) fn output_type(&self, name: &str) -> Option<WireType> {
        self.port_types
            .iter()
            .find(|(n, d, _)| n == name && *d != PortDirection::Input)
            .map(|(_, _, t)| *t)
    }

    /// Checks a reply to `run`: version, run, status, outputs declared with their types.
    pub fn check_reply(&self, reply: &TickReply, run: &str) -> Result<ReplyStatus, String> {
        if reply.v != PROTOCOL_VERSION {
            return Err(format!(
                "the reply speaks protocol version {}, this executive {PROTOCOL_VERSION}",
                reply.v
            ));
        }
        if reply.run != run {
            return Err(format!(
                "the reply is for run `{}`, the request for run `{run}`",
                reply.run
            ));
        }
        let status = match reply.status.as_str() {
            "running" => ReplyStatus::Running,
            "success" => ReplyStatus::Success,
            "failure" => ReplyStatus::Failure,
            "halted" => ReplyStatus::Halted,
            other => {
                return Err(format!(
                    "status `{other}` (valid: running, success, failure; halted after a halt)"
                ));
            }
        };
        for (name, value) in &reply.outputs {
            let Some(ty) = self.output_type(name) else {
                let declared: Vec<&str> = self
                    .port_types
                    .iter()
                    .filter(|(_, d, _)| *d != PortDirection::Input)
                    .map(|(n, _, _)| n.as_str())
                    .collect();
                return Err(format!(
                    "output `{name}` is not an output of the model (outputs: {})",
                    if declared.is_empty() {
                        "none".to_string()
                    } else {
                        declared.join(", ")
                    }
                ));
            };
            let fits = matches!(
                (ty, value),
                (WireType::Bool, WireValue::Bool(_))
                    | (WireType::Int, WireValue::Int(_))
                    | (WireType::Double, WireValue::Double(_) | WireValue::Int(_))
                    | (WireType::String, WireValue::Text(_))
            );
            if !fits {
                return Err(format!(
                    "output `{name}` is a {}, the model declares {}",
                    value.kind(),
                    ty.name()
                ));
            }
        }
        Ok(status)
    }
}

/// `reason` cut to [`MAX_REASON_CHARS`].
pub fn bounded_reason(reason: &str) -> String {
    if reason.chars().count() <= MAX_REASON_CHARS {
        return reason.to_string();
    }
    let mut cut: String = reason.chars().take(MAX_REASON_CHARS).collect();
    cut.push('…');
    cut
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn countdown() -> Announcement {
        Announcement {
            v: 1,
            id: "Countdown".into(),
            kind: "action".into(),
            description: "waits".into(),
            process: "skill.py pid 1".into(),
            timeout_s: Some(2.0),
            poll_ms: None,
            ports: vec![
                PortAnnouncement {
                    name: "seconds".into(),
                    direction: "input".into(),
                    type_name: "double".into(),
                    default: Some("1.5".into()),
                    description: String::new(),
                },
                PortAnnouncement {
                    name: "waited_s".into(),
                    direction: "output".into(),
                    type_name: "double".into(),
                    default: None,
                    description: String::new(),
                },
            ],
        }
    }

    fn reply(status: &str, outputs: &[(&str, WireValue)]) -> TickReply {
        TickReply {
            v: 1,
            run: "r1".into(),
            status: status.into(),
            outputs: outputs
                .iter()
                .map(|(k, v)| ((*k).to_string(), v.clone()))
                .collect(),
            reason: None,
        }
    }

    #[test]
    fn an_announcement_becomes_a_typed_model() {
        let bytes = interfaces::codec::encode(&countdown()).unwrap();
        let m = RemoteLeafModel::from_cbor(&bytes).unwrap();
        assert_eq!(m.id(), "Countdown");
        assert_eq!(m.timeout, Duration::from_secs(2));
        assert_eq!(m.poll, Duration::from_millis(20));
        let port = m.model.port_named("seconds").unwrap();
        assert_eq!(port.type_name, "double");
        assert_eq!(port.default.as_deref(), Some("1.5"));
        assert!(m.model.to_xml().contains("<output_port name=\"waited_s\""));
    }

    #[test]
    fn bad_announcements_say_what_would_be_valid() {
        type Change = fn(&mut Announcement);
        let cases: [(Change, &str); 6] = [
            (|a| a.v = 2, "protocol version 2"),
            (|a| a.id = "a/b".into(), "letters, digits or `_`"),
            (|a| a.kind = "control".into(), "`action` or a `condition`"),
            (
                |a| a.ports[0].type_name = "Pose".into(),
                "valid: bool, int, double, string",
            ),
            (|a| a.ports[0].default = Some("soon".into()), "`soon`"),
            (|a| a.timeout_s = Some(-1.0), "timeout_s is -1"),
        ];
        for (change, expected) in cases {
            let mut a = countdown();
            change(&mut a);
            let e = RemoteLeafModel::from_announcement(&a).unwrap_err();
            assert!(e.to_string().contains(expected), "{e}");
        }
        let e = RemoteLeafModel::from_cbor(&[0xff, 0x00]).unwrap_err();
        assert!(e.contains("Announcement"), "{e}");
    }

    #[test]
    fn replies_are_checked_against_the_model() {
        let m = RemoteLeafModel::from_announcement(&countdown()).unwrap();
        let ok = reply("success", &[("waited_s", WireValue::Int(2))]);
        assert_eq!(m.check_reply(&ok, "r1").unwrap(), ReplyStatus::Success);
        assert!(m.check_reply(&ok, "r2").unwrap_err().contains("run `r2`"));
        let e = m.check_reply(&reply("done", &[]), "r1").unwrap_err();
        assert!(e.contains("valid: running, success, failure"), "{e}");
        let e = m
            .check_reply(&reply("running", &[("seconds", WireValue::Int(1))]), "r1")
            .unwrap_err();
        assert!(e.contains("outputs: waited_s"), "{e}");
        let e = m
            .check_reply(
                &reply("running", &[("waited_s", WireValue::Text("x".into()))]),
                "r1",
            )
            .unwrap_err();
        assert!(e.contains("is a string"), "{e}");
    }

    #[test]
    fn long_reasons_are_cut() {
        let long = "x".repeat(MAX_REASON_CHARS + 10);
        assert_eq!(bounded_reason(&long).chars().count(), MAX_REASON_CHARS + 1);
        assert_eq!(bounded_reason("short"), "short");
    }
}
