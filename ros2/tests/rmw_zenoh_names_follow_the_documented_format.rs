//! The key expressions, liveliness tokens and attachments built for rmw_zenoh follow its
//! documented format (ros2/rmw_zenoh `docs/design.md`, "Topic and Service name mapping to
//! Zenoh key expressions" and "Graph Cache"; `rmw_zenoh_cpp/src/detail/liveliness_utils.cpp`).
//!
//! Two references: tokens that a ROS 2 Jazzy `demo_nodes_cpp` talker and listener on
//! rmw_zenoh declared, as captured from a live graph and quoted in public projects on GitHub
//! that interoperate with rmw_zenoh (the session id is that capture's); and Python's
//! `eclipse-zenoh` serializer (`zenoh.ext.z_serialize`), which rmw_zenoh's attachment
//! serializer (zenoh-cpp's `ext::Serializer`) writes the same as.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

use ros2::Message;
use ros2::msg::sensor_msgs::Image;
use ros2::msg::std_msgs::StringMessage;
use ros2::msg::visualization_msgs::MarkerArray;
use ros2::rmw_zenoh::{
    Attachment, Durability, Endpoint, EntityIds, EntityKind, NodeName, Qos, Reliability,
    liveliness_token, topic_key_expr,
};

const CAPTURED_SESSION: &str = "aac3178e146ba6f1fc6e6a4085e77f21";

#[test]
fn tokens_of_the_ros2_demo_nodes_are_reproduced() {
    let talker = NodeName::new(0, "/", "talker").unwrap();
    let chatter = Endpoint {
        topic: talker.resolve_topic("chatter").unwrap(),
        dds_type_name: StringMessage::dds_type_name(),
        type_hash: StringMessage::type_hash(),
        qos: Qos {
            depth: 7,
            ..Qos::DEFAULT
        },
    };
    let ids = EntityIds {
        session_id: CAPTURED_SESSION,
        node_id: 0,
        entity_id: 11,
    };
    assert_eq!(
        liveliness_token(&talker, ids, EntityKind::Publisher, Some(&chatter)),
        "@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/11/MP/%/%/talker/%chatter/\
         std_msgs::msg::dds_::String_/\
         RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,7:,:,:,,"
    );
    let listener = NodeName::new(0, "/", "listener").unwrap();
    let ids = EntityIds {
        session_id: CAPTURED_SESSION,
        node_id: 0,
        entity_id: 0,
    };
    assert_eq!(
        liveliness_token(&listener, ids, EntityKind::Node, None),
        "@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener"
    );
    assert_eq!(
        topic_key_expr(
            0,
            &chatter.topic,
            &chatter.dds_type_name,
            &chatter.type_hash
        ),
        "0/chatter/std_msgs::msg::dds_::String_/\
         RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
    );
}

/// A token split into the components `liveliness_utils.cpp` reads (`KeyexprIndex`).
struct Parsed {
    domain: u32,
    session: String,
    kind: String,
    enclave: String,
    namespace: String,
    node: String,
    topic: Option<(String, String, String, Vec<String>)>,
}

/// Parses a token as rmw_zenoh's graph cache does: split at `/`, 9 components for a node,
/// 13 for an endpoint, `%` back to `/` in names, the QoS as 6 `:`-separated parts.
fn parse(token: &str) -> Parsed {
    let parts: Vec<&str> = token.split('/').collect();
    assert_eq!(parts[0], "@ros2_lv", "{token}");
    assert!(
        parts.len() == 9 || parts.len() == 13,
        "{token}: {} components",
        parts.len()
    );
    assert!(
        parts[2].len() == 32 && parts[2].chars().all(|c| c.is_ascii_hexdigit()),
        "{token}"
    );
    parts[3].parse::<u32>().unwrap();
    parts[4].parse::<u32>().unwrap();
    let unmangle = |s: &str| s.replace('%', "/");
    let topic = (parts.len() == 13).then(|| {
        let qos: Vec<String> = parts[12].split(':').map(str::to_owned).collect();
        assert_eq!(qos.len(), 6, "{token}: QoS {}", parts[12]);
        (
            unmangle(parts[9]),
            parts[10].to_owned(),
            parts[11].to_owned(),
            qos,
        )
    });
    Parsed {
        domain: parts[1].parse().unwrap(),
        session: parts[2].to_owned(),
        kind: parts[5].to_owned(),
        enclave: unmangle(parts[6]),
        namespace: unmangle(parts[7]),
        node: unmangle(parts[8]),
        topic,
    }
}

#[test]
fn tokens_of_a_namespaced_perception_node_parse_with_their_types_and_hashes() {
    let node = NodeName::new(42, "/robot/head", "mantis_perception").unwrap();
    let session = "0123456789abcdef0123456789abcdef";
    let depth = Endpoint {
        topic: node.resolve_topic("camera/depth/image_raw").unwrap(),
        dds_type_name: Image::dds_type_name(),
        type_hash: Image::type_hash(),
        qos: Qos::SENSOR_DATA,
    };
    let markers = Endpoint {
        topic: node.resolve_topic("/mantis/objects").unwrap(),
        dds_type_name: MarkerArray::dds_type_name(),
        type_hash: MarkerArray::type_hash(),
        qos: Qos {
            durability: Durability::TransientLocal,
            reliability: Reliability::Reliable,
            depth: 1,
        },
    };
    let node_token = parse(&liveliness_token(
        &node,
        EntityIds {
            session_id: session,
            node_id: 3,
            entity_id: 3,
        },
        EntityKind::Node,
        None,
    ));
    assert_eq!(
        (
            node_token.domain,
            node_token.session.as_str(),
            node_token.kind.as_str()
        ),
        (42, session, "NN")
    );
    assert_eq!(
        (
            node_token.enclave.as_str(),
            node_token.namespace.as_str(),
            node_token.node.as_str()
        ),
        ("/", "/robot/head", "mantis_perception")
    );
    assert!(node_token.topic.is_none());

    let sub = parse(&liveliness_token(
        &node,
        EntityIds {
            session_id: session,
            node_id: 3,
            entity_id: 4,
        },
        EntityKind::Subscription,
        Some(&depth),
    ));
    assert_eq!(sub.kind, "MS");
    let (topic, ty, hash, qos) = sub.topic.unwrap();
    assert_eq!(topic, "/robot/head/camera/depth/image_raw");
    assert_eq!(ty, "sensor_msgs::msg::dds_::Image_");
    // The published hash of sensor_msgs/msg/Image (type_hashes_match_ros2.rs).
    assert_eq!(
        hash,
        "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47"
    );
    assert_eq!(qos, ["2", "", ",5", ",", ",", ",,"]);

    let publisher = parse(&liveliness_token(
        &node,
        EntityIds {
            session_id: session,
            node_id: 3,
            entity_id: 5,
        },
        EntityKind::Publisher,
        Some(&markers),
    ));
    assert_eq!(publisher.kind, "MP");
    let (topic, ty, hash, qos) = publisher.topic.unwrap();
    assert_eq!(topic, "/mantis/objects");
    assert_eq!(ty, "visualization_msgs::msg::dds_::MarkerArray_");
    assert_eq!(
        hash,
        "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf"
    );
    assert_eq!(qos, ["", "1", ",1", ",", ",", ",,"]);
    assert_eq!(
        topic_key_expr(42, &depth.topic, &depth.dds_type_name, &depth.type_hash),
        format!(
            "42/robot/head/camera/depth/image_raw/sensor_msgs::msg::dds_::Image_/{}",
            Image::type_hash()
        )
    );
}

#[test]
fn bad_names_are_refused_with_what_is_wrong() {
    for (namespace, name, says) in [
        ("/", "my-node", "character other than"),
        ("/", "9lives", "starts with a digit"),
        ("robot", "n", "starts with `/`"),
        ("/robot/", "n", "empty token"),
        ("/", "a/b", "no `/`"),
    ] {
        let err = NodeName::new(0, namespace, name).unwrap_err().to_string();
        assert!(err.contains(says), "{namespace} {name}: {err}");
    }
    let node = NodeName::new(0, "/", "n").unwrap();
    let err = node.resolve_topic("camera//depth").unwrap_err().to_string();
    assert!(err.contains("empty token"), "{err}");
    assert!(node.resolve_topic("~/private").is_err());
}

/// The Python with eclipse-zenoh: `MANTIS_PYTHON`, else the venv `.ci/run` prepares.
fn python() -> PathBuf {
    std::env::var_os("MANTIS_PYTHON").map_or_else(
        || {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default())
                .join(".cache/mantis/venv/bin/python")
        },
        PathBuf::from,
    )
}

#[test]
fn attachments_are_what_zenohs_serializer_writes() {
    let attachment = Attachment {
        sequence_number: 5,
        source_timestamp_ns: 1_700_000_000_123_456_789,
        source_gid: std::array::from_fn(|i| (i * 17) as u8),
    };
    let bytes = attachment.encode();
    assert_eq!(bytes.len(), 33);
    assert_eq!(Attachment::decode(&bytes).unwrap(), attachment);
    let gid: Vec<String> = attachment.source_gid.iter().map(u8::to_string).collect();
    let script = format!(
        "from zenoh.ext import z_serialize, Int64\n\
         print(bytes(z_serialize((Int64(5), Int64(1700000000123456789), bytes([{}])))).hex())",
        gid.join(",")
    );
    let out = Command::new(python()).args(["-c", &script]).output().expect(
        "no Python with eclipse-zenoh: run .ci/run once (it creates ~/.cache/mantis/venv) or set MANTIS_PYTHON",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), hex);

    let short = Attachment::decode(&bytes[..20]).unwrap_err().to_string();
    assert!(short.contains("33 bytes"), "{short}");
    let mut wrong_len = bytes.clone();
    wrong_len[16] = 8;
    assert!(Attachment::decode(&wrong_len).is_err());
}
