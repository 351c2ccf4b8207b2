//! `mantis perception --ros2`: the perception service as a ROS 2 node on rmw_zenoh.
//!
//! The node `mantis_perception` (in `--namespace`, on `--domain-id`) declares rmw_zenoh
//! liveliness tokens for itself, its subscriptions (the depth image, its camera info, `/tf`,
//! `/tf_static`) and its publication (the objects as a `visualization_msgs/MarkerArray`).
//! Each depth image becomes a mantis depth frame whose camera pose is the chain of transforms
//! from `--base-frame` to the image's frame; the frame goes to the perception service on the
//! same session as a camera frame would (its query service is unchanged on mantis keys); while
//! that chain is missing, `/tf_static`'s publication caches are asked for it. A fresh query's
//! camera trigger is answered with the next such frame. And
//! every scene it publishes goes out as markers (a DELETEALL, then one CUBE per object, its
//! box in the base frame, and the support's hull as a LINE_STRIP) and as a
//! `vision_msgs/Detection3DArray`.

use std::collections::HashMap;

use anyhow::Context as _;
use bytes::Bytes;
use interfaces::{CameraTrigger, DepthFrame, Keys, Pose, SceneObjects, codec};
use ros2::msg::builtin_interfaces::{Duration, Time};
use ros2::msg::geometry_msgs::{
    Point, Pose as RosPose, PoseWithCovariance, Quaternion, TransformStamped, Vector3,
};
use ros2::msg::sensor_msgs::{CameraInfo, Image};
use ros2::msg::std_msgs::{ColorRGBA, Header};
use ros2::msg::tf2_msgs::TFMessage;
use ros2::msg::vision_msgs::{
    BoundingBox3D, Detection3D, Detection3DArray, ObjectHypothesis, ObjectHypothesisWithPose,
};
use ros2::msg::visualization_msgs::{Marker, MarkerArray};
use ros2::rmw_zenoh::{
    Attachment, Durability, Endpoint, EntityIds, EntityKind, NodeName, Qos, Reliability,
    liveliness_token, topic_key_expr,
};

/// How long a camera trigger waits for the next ROS 2 depth image.
const TRIGGER_WAIT: std::time::Duration = std::time::Duration::from_secs(2);

/// The node's name on the ROS 2 graph.
pub const NODE_NAME: &str = "mantis_perception";

/// What `--ros2` needs.
#[derive(Debug, Clone)]
pub struct Ros2Options {
    /// ROS domain id.
    pub domain_id: u32,
    /// The node's namespace.
    pub namespace: String,
    /// The depth image topic.
    pub depth: String,
    /// Its camera info topic.
    pub camera_info: String,
    /// The frame objects are reported in (the camera pose's parent).
    pub base_frame: String,
    /// Where the markers go.
    pub objects_topic: String,
    /// Where the detections go.
    pub detections_topic: String,
}

/// Transforms from `/tf` and `/tf_static`: child frame → (parent frame, pose of the child in
/// the parent).
#[derive(Debug, Default)]
struct TfTree {
    parents: HashMap<String, (String, Pose)>,
}

impl TfTree {
    fn add(&mut self, t: &TransformStamped) {
        let tr = &t.transform;
        let pose = Pose {
            position: [tr.translation.x, tr.translation.y, tr.translation.z],
            orientation: [tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w],
        };
        self.parents.insert(
            t.child_frame_id.trim_start_matches('/').to_owned(),
            (t.header.frame_id.trim_start_matches('/').to_owned(), pose),
        );
    }

    /// The pose of `frame` in `base`, when `base` is an ancestor of `frame`.
    fn pose_in(&self, base: &str, frame: &str) -> Result<Pose, String> {
        let base = base.trim_start_matches('/');
        let mut iso = nalgebra::Isometry3::identity();
        let mut at = frame.trim_start_matches('/').to_owned();
        let mut chain = vec![at.clone()];
        while at != base {
            let Some((parent, pose)) = self.parents.get(&at) else {
                return Err(format!(
                    "no transform from {base} to {frame} on /tf or /tf_static (the chain \
                     {} ends without reaching {base})",
                    chain.join(" <- ")
                ));
            };
            iso = pose.to_isometry() * iso;
            at = parent.clone();
            if chain.len() > 64 || chain.contains(&at) {
                return Err(format!("the transforms above {frame} form a loop"));
            }
            chain.push(at.clone());
        }
        Ok(Pose::from_isometry(&iso))
    }
}

/// A publication or subscription declared on the graph.
struct Declared {
    key: String,
    _token: zenoh::liveliness::LivelinessToken,
}

async fn declare(
    session: &zenoh::Session,
    node: &NodeName,
    ids: EntityIds<'_>,
    kind: EntityKind,
    endpoint: Endpoint,
) -> anyhow::Result<Declared> {
    let token_key = liveliness_token(node, ids, kind, Some(&endpoint));
    let token = session
        .liveliness()
        .declare_token(token_key.clone())
        .await
        .map_err(|e| anyhow::anyhow!("cannot declare the liveliness token {token_key}: {e}"))?;
    let key = topic_key_expr(
        node.domain_id(),
        &endpoint.topic,
        &endpoint.dds_type_name,
        &endpoint.type_hash,
    );
    Ok(Declared { key, _token: token })
}

fn endpoint<M: ros2::Message>(node: &NodeName, topic: &str, qos: Qos) -> anyhow::Result<Endpoint> {
    Ok(Endpoint {
        topic: node.resolve_topic(topic)?,
        dds_type_name: M::dds_type_name(),
        type_hash: M::type_hash(),
        qos,
    })
}

/// The subscription key of a topic: any type hash (a Humble robot sends `TypeHashNotSupported`).
fn any_hash(key: &str) -> String {
    match key.rsplit_once('/') {
        Some((head, _)) => format!("{head}/*"),
        None => key.to_owned(),
    }
}

/// Runs the ROS 2 side until the session closes: images in, markers out.
pub async fn run(
    session: &zenoh::Session,
    keys: &Keys,
    options: Ros2Options,
) -> anyhow::Result<()> {
    let node = NodeName::new(options.domain_id, &options.namespace, NODE_NAME)?;
    let zid = session.zid().to_string();
    let ids = |entity_id| EntityIds {
        session_id: &zid,
        node_id: 0,
        entity_id,
    };
    let node_key = liveliness_token(&node, ids(0), EntityKind::Node, None);
    let _node_token = session
        .liveliness()
        .declare_token(node_key.clone())
        .await
        .map_err(|e| anyhow::anyhow!("cannot declare the liveliness token {node_key}: {e}"))?;
    let tf_static_qos = Qos {
        reliability: Reliability::Reliable,
        durability: Durability::TransientLocal,
        depth: 1,
    };
    let depth = declare(
        session,
        &node,
        ids(1),
        EntityKind::Subscription,
        endpoint::<Image<'_>>(&node, &options.depth, Qos::SENSOR_DATA)?,
    )
    .await?;
    let info = declare(
        session,
        &node,
        ids(2),
        EntityKind::Subscription,
        endpoint::<CameraInfo>(&node, &options.camera_info, Qos::SENSOR_DATA)?,
    )
    .await?;
    let tf = declare(
        session,
        &node,
        ids(3),
        EntityKind::Subscription,
        endpoint::<TFMessage>(
            &node,
            "/tf",
            Qos {
                depth: 100,
                ..Qos::DEFAULT
            },
        )?,
    )
    .await?;
    let tf_static = declare(
        session,
        &node,
        ids(4),
        EntityKind::Subscription,
        endpoint::<TFMessage>(&node, "/tf_static", tf_static_qos)?,
    )
    .await?;
    let markers_endpoint =
        endpoint::<MarkerArray<'_>>(&node, &options.objects_topic, Qos::DEFAULT)?;
    let markers_token = liveliness_token(
        &node,
        ids(5),
        EntityKind::Publisher,
        Some(&markers_endpoint),
    );
    let gid = ros2::rmw_zenoh::gid(&markers_token);
    let markers = declare(
        session,
        &node,
        ids(5),
        EntityKind::Publisher,
        markers_endpoint,
    )
    .await?;
    let detections_endpoint =
        endpoint::<Detection3DArray>(&node, &options.detections_topic, Qos::DEFAULT)?;
    let detections_gid = ros2::rmw_zenoh::gid(&liveliness_token(
        &node,
        ids(6),
        EntityKind::Publisher,
        Some(&detections_endpoint),
    ));
    let detections = declare(
        session,
        &node,
        ids(6),
        EntityKind::Publisher,
        detections_endpoint,
    )
    .await?;

    let subscribe = |key: String| async move {
        session
            .declare_subscriber(any_hash(&key))
            .await
            .map_err(|e| anyhow::anyhow!("cannot subscribe to {key}: {e}"))
    };
    let depth_sub = subscribe(depth.key.clone()).await?;
    let info_sub = subscribe(info.key.clone()).await?;
    let tf_sub = subscribe(tf.key.clone()).await?;
    let tf_static_sub = subscribe(tf_static.key.clone()).await?;
    let scenes = session
        .declare_subscriber(keys.perception_objects())
        .await
        .map_err(|e| anyhow::anyhow!("cannot subscribe to {}: {e}", keys.perception_objects()))?;
    let publisher = session
        .declare_publisher(markers.key.clone())
        .await
        .map_err(|e| anyhow::anyhow!("cannot publish on {}: {e}", markers.key))?;
    let detections_publisher = session
        .declare_publisher(detections.key.clone())
        .await
        .map_err(|e| anyhow::anyhow!("cannot publish on {}: {e}", detections.key))?;
    eprintln!(
        "perception: ROS 2 node {}{}{NODE_NAME} on domain {}: depth {}, camera info {}, markers {}",
        node.namespace(),
        if node.namespace() == "/" { "" } else { "/" },
        node.domain_id(),
        depth.key,
        info.key,
        markers.key
    );

    // Fresh perception queries trigger the camera: the trigger is answered with the next
    // depth image that arrives from ROS 2 (a ROS 2 camera cannot be triggered or resized).
    let (frames, next_frame) = tokio::sync::watch::channel::<Option<DepthFrame>>(None);
    let trigger_key = keys.camera_trigger();
    let depth_topic = options.depth.clone();
    let _trigger = interfaces::serve(session, &trigger_key, move |t: CameraTrigger| {
        let mut next = next_frame.clone();
        let topic = depth_topic.clone();
        async move {
            if let Some((w, h)) = t.resolution {
                return Err(format!(
                    "a ROS 2 camera ({topic}) captures at its own resolution; {w}x{h} cannot be asked for"
                ));
            }
            next.borrow_and_update();
            match tokio::time::timeout(TRIGGER_WAIT, next.changed()).await {
                Ok(Ok(())) => next
                    .borrow()
                    .clone()
                    .ok_or_else(|| format!("no depth image on {topic} yet")),
                _ => Err(format!(
                    "no depth image on {topic} with its camera info and transforms within {} s",
                    TRIGGER_WAIT.as_secs_f64()
                )),
            }
        }
    })
    .await?;
    let mut tree = TfTree::default();
    let mut last_static_query: Option<std::time::Instant> = None;
    let mut camera_info: Option<CameraInfo> = None;
    let mut sequence = 0u64;
    let mut published = 0i64;
    let mut last_problem = String::new();
    let mut warn = |problem: String| {
        if problem != last_problem {
            eprintln!("perception: {problem}");
            last_problem = problem;
        }
    };
    loop {
        tokio::select! {
            sample = info_sub.recv_async() => {
                let Ok(sample) = sample else { break };
                match ros2::decode::<CameraInfo>(&sample.payload().to_bytes()) {
                    Ok(i) => camera_info = Some(i),
                    Err(e) => warn(format!("{}: {e}", info.key)),
                }
            }
            sample = tf_sub.recv_async() => {
                let Ok(sample) = sample else { break };
                add_transforms(&mut tree, &sample.payload().to_bytes(), &tf.key, &mut warn);
            }
            sample = tf_static_sub.recv_async() => {
                let Ok(sample) = sample else { break };
                add_transforms(&mut tree, &sample.payload().to_bytes(), &tf_static.key, &mut warn);
            }
            sample = depth_sub.recv_async() => {
                let Ok(sample) = sample else { break };
                let Some(info) = &camera_info else {
                    warn(format!("waiting for camera info on {}", options.camera_info));
                    continue;
                };
                let payload = Bytes::from(sample.payload().to_bytes().into_owned());
                let frame_id = match ros2::decode::<Image<'_>>(&payload) {
                    Ok(image) => image.header.frame_id,
                    Err(e) => { warn(format!("{}: {e}", depth.key)); continue; }
                };
                let mut frame = match ros2::depth_frame(&payload, info) {
                    Ok(f) => f,
                    Err(e) => { warn(format!("{}: {e}", depth.key)); continue; }
                };
                if tree.pose_in(&options.base_frame, &frame_id).is_err()
                    && last_static_query.is_none_or(|t| t.elapsed().as_secs_f64() > 2.0)
                {
                    last_static_query = Some(std::time::Instant::now());
                    query_static_transforms(session, &tf_static.key, &mut tree, &mut warn).await;
                }
                match tree.pose_in(&options.base_frame, &frame_id) {
                    Ok(pose) => frame.t_base_camera = pose,
                    Err(e) => { warn(e); continue; }
                }
                sequence += 1;
                frame.sequence = sequence;
                frames.send_replace(Some(frame.clone()));
                match codec::encode_zbytes(&frame) {
                    Ok(bytes) => {
                        if let Err(e) = session.put(keys.camera_depth(), bytes).await {
                            warn(format!("cannot hand the frame to perception: {e}"));
                        }
                    }
                    Err(e) => warn(format!("cannot encode the frame: {e}")),
                }
            }
            sample = scenes.recv_async() => {
                let Ok(sample) = sample else { break };
                let Ok(scene) = codec::decode_zbytes::<SceneObjects>(sample.payload()) else {
                    continue;
                };
                published += 1;
                let now_ns = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX));
                let attachment = |source_gid| Attachment {
                    sequence_number: published,
                    source_timestamp_ns: now_ns,
                    source_gid,
                }
                .encode();
                match ros2::encode(&marker_array(&scene, &options.base_frame)) {
                    Ok(payload) => {
                        if let Err(e) = publisher.put(payload).attachment(attachment(gid)).await {
                            warn(format!("cannot publish on {}: {e}", markers.key));
                        }
                    }
                    Err(e) => warn(format!("cannot encode the markers: {e}")),
                }
                match ros2::encode(&detection_array(&scene, &options.base_frame)) {
                    Ok(payload) => {
                        let put = detections_publisher.put(payload).attachment(attachment(detections_gid));
                        if let Err(e) = put.await {
                            warn(format!("cannot publish on {}: {e}", detections.key));
                        }
                    }
                    Err(e) => warn(format!("cannot encode the detections: {e}")),
                }
            }
        }
    }
    Ok(())
}

/// Asks the publication caches of `/tf_static` for the transforms published before this node
/// started (rmw_zenoh serves transient-local topics from a cache that answers queries on the
/// topic's key expression and below it).
async fn query_static_transforms(
    session: &zenoh::Session,
    key: &str,
    tree: &mut TfTree,
    warn: &mut impl FnMut(String),
) {
    let selector = format!("{}/**", any_hash(key));
    let Ok(replies) = session
        .get(selector)
        .timeout(std::time::Duration::from_millis(500))
        .await
    else {
        return;
    };
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            add_transforms(tree, &sample.payload().to_bytes(), key, warn);
        }
    }
}

fn add_transforms(tree: &mut TfTree, payload: &[u8], key: &str, warn: &mut impl FnMut(String)) {
    match ros2::decode::<TFMessage>(payload) {
        Ok(message) => message.transforms.iter().for_each(|t| tree.add(t)),
        Err(e) => warn(format!("{key}: {e}")),
    }
}

/// An object's box as a ROS pose: its centre, turned about z to its first axis.
fn box_pose(o: &interfaces::PerceivedObject) -> RosPose {
    let yaw = o.axes[0][1].atan2(o.axes[0][0]);
    RosPose {
        position: Point {
            x: o.box_center_m[0],
            y: o.box_center_m[1],
            z: o.box_center_m[2],
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: (yaw / 2.0).sin(),
            w: (yaw / 2.0).cos(),
        },
    }
}

/// The scene as markers in `base_frame`: a DELETEALL, a CUBE per object, the hull.
pub fn marker_array(scene: &SceneObjects, base_frame: &str) -> MarkerArray<'static> {
    let header = Header {
        stamp: Time::from_secs_f64(scene.stamp_s),
        frame_id: base_frame.to_owned(),
    };
    let mut markers = vec![Marker {
        header: header.clone(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    for o in &scene.objects {
        markers.push(Marker {
            header: header.clone(),
            ns: "mantis_objects".into(),
            id: i32::try_from(o.id).unwrap_or(i32::MAX),
            r#type: Marker::CUBE,
            action: Marker::ADD,
            pose: box_pose(o),
            scale: Vector3 {
                x: o.extents_m[0],
                y: o.extents_m[1],
                z: o.extents_m[2],
            },
            color: ColorRGBA {
                r: 0.9,
                g: 0.3,
                b: 0.1,
                a: 0.8,
            },
            lifetime: Duration::default(),
            text: format!("object {}", o.id),
            ..Marker::default()
        });
    }
    if let Some(plane) = &scene.plane {
        let mut points: Vec<Point> = plane
            .hull
            .iter()
            .map(|[x, y]| Point {
                x: *x,
                y: *y,
                z: plane.height_m,
            })
            .collect();
        if let Some(first) = points.first().cloned() {
            points.push(first);
        }
        markers.push(Marker {
            header,
            ns: "mantis_support".into(),
            id: 0,
            r#type: Marker::LINE_STRIP,
            action: Marker::ADD,
            pose: RosPose {
                orientation: Quaternion::IDENTITY,
                ..RosPose::default()
            },
            scale: Vector3 {
                x: 0.01,
                y: 0.0,
                z: 0.0,
            },
            color: ColorRGBA {
                r: 1.0,
                g: 1.0,
                b: 0.0,
                a: 1.0,
            },
            points,
            ..Marker::default()
        });
    }
    MarkerArray { markers }
}

/// The scene as `vision_msgs/Detection3DArray` in `base_frame`: one detection per object,
/// its box, id the object's track id, one hypothesis `object` with score 1.
pub fn detection_array(scene: &SceneObjects, base_frame: &str) -> Detection3DArray {
    let header = Header {
        stamp: Time::from_secs_f64(scene.stamp_s),
        frame_id: base_frame.to_owned(),
    };
    let detections = scene
        .objects
        .iter()
        .map(|o| {
            let center = box_pose(o);
            Detection3D {
                header: header.clone(),
                results: vec![ObjectHypothesisWithPose {
                    hypothesis: ObjectHypothesis {
                        class_id: "object".into(),
                        score: 1.0,
                    },
                    pose: PoseWithCovariance {
                        pose: center.clone(),
                        ..PoseWithCovariance::default()
                    },
                }],
                bbox: BoundingBox3D {
                    center,
                    size: Vector3 {
                        x: o.extents_m[0],
                        y: o.extents_m[1],
                        z: o.extents_m[2],
                    },
                },
                id: o.id.to_string(),
            }
        })
        .collect();
    Detection3DArray { header, detections }
}

/// Checks the node name and topics before anything starts.
pub fn validate(options: &Ros2Options) -> anyhow::Result<()> {
    let node =
        NodeName::new(options.domain_id, &options.namespace, NODE_NAME).context("--namespace")?;
    for (flag, topic) in [
        ("--depth", &options.depth),
        ("--camera-info", &options.camera_info),
        ("--objects-topic", &options.objects_topic),
        ("--detections-topic", &options.detections_topic),
    ] {
        node.resolve_topic(topic).with_context(|| flag.to_owned())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn transform(parent: &str, child: &str, xyz: [f64; 3], xyzw: [f64; 4]) -> TransformStamped {
        TransformStamped {
            header: Header {
                frame_id: parent.into(),
                ..Header::default()
            },
            child_frame_id: child.into(),
            transform: ros2::msg::geometry_msgs::Transform {
                translation: Vector3 {
                    x: xyz[0],
                    y: xyz[1],
                    z: xyz[2],
                },
                rotation: Quaternion {
                    x: xyzw[0],
                    y: xyzw[1],
                    z: xyzw[2],
                    w: xyzw[3],
                },
            },
        }
    }

    #[test]
    fn the_camera_pose_is_the_chain_from_the_base_frame() {
        let mut tree = TfTree::default();
        let half = std::f64::consts::FRAC_1_SQRT_2;
        // camera_link 1 m up, turned 90° about z; the optical frame 0.1 m along its x.
        tree.add(&transform(
            "base_link",
            "camera_link",
            [0.0, 0.0, 1.0],
            [0.0, 0.0, half, half],
        ));
        tree.add(&transform(
            "camera_link",
            "/optical",
            [0.1, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ));
        let pose = tree.pose_in("base_link", "optical").unwrap();
        assert!((pose.position[0]).abs() < 1e-9, "{pose:?}");
        assert!((pose.position[1] - 0.1).abs() < 1e-9, "{pose:?}");
        assert!((pose.position[2] - 1.0).abs() < 1e-9, "{pose:?}");

        let missing = tree.pose_in("odom", "optical").unwrap_err();
        assert!(
            missing.contains("optical <- camera_link <- base_link"),
            "{missing}"
        );
        tree.add(&transform(
            "optical",
            "base_link",
            [0.0; 3],
            [0.0, 0.0, 0.0, 1.0],
        ));
        assert!(
            tree.pose_in("odom", "optical")
                .unwrap_err()
                .contains("loop")
        );
    }
}
