//! Conversions from mantis messages to the Foxglove schemas the Foxglove app shows natively.
//!
//! Frames: `map` (the world), `base` (the robot base, z up), `camera` (the depth camera's
//! optical frame: x right, y down, z forward), `gripper_right` and `gripper_left` (the grasp
//! frames of the two grippers). Scene entities of perception and the planner are in `base`.

use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, FrameTransform, FrameTransforms, KeyValuePair,
    LinePrimitive, Log, Point3, Pose, Quaternion, RawImage, SceneEntity, SceneEntityDeletion,
    SceneUpdate, TextPrimitive, Timestamp, TriangleListPrimitive, Vector3, line_primitive, log,
    scene_entity_deletion,
};
use interfaces::{
    DepthFrame, Grasp, GraspPlan, NodeStatus, NodeTransition, PerceivedObject, Pose2, RobotState,
    RunOutcome, SceneObjects, SupportPlane,
};

/// Frame ids of the robot's transform tree.
pub const MAP_FRAME: &str = "map";
/// The robot base.
pub const BASE_FRAME: &str = "base";
/// The depth camera's optical frame.
pub const CAMERA_FRAME: &str = "camera";

fn timestamp(log_time_ns: u64) -> Option<Timestamp> {
    let sec = u32::try_from(log_time_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Some(Timestamp::new(sec, (log_time_ns % 1_000_000_000) as u32))
}

fn fox_pose(p: &interfaces::Pose) -> Pose {
    let [x, y, z] = p.position;
    let [qx, qy, qz, qw] = p.orientation;
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: qx,
            y: qy,
            z: qz,
            w: qw,
        }),
    }
}

fn yaw_quaternion(yaw_rad: f64) -> Quaternion {
    let (s, c) = (yaw_rad / 2.0).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn transform(parent: &str, child: &str, pose: &interfaces::Pose, ns: u64) -> FrameTransform {
    let p = fox_pose(pose);
    FrameTransform {
        timestamp: timestamp(ns),
        parent_frame_id: parent.to_owned(),
        child_frame_id: child.to_owned(),
        translation: p.position,
        rotation: p.orientation,
    }
}

fn map_to_base(t_map_base: &Pose2, ns: u64) -> FrameTransform {
    FrameTransform {
        timestamp: timestamp(ns),
        parent_frame_id: MAP_FRAME.to_owned(),
        child_frame_id: BASE_FRAME.to_owned(),
        translation: Some(Vector3 {
            x: t_map_base.x_m,
            y: t_map_base.y_m,
            z: 0.0,
        }),
        rotation: Some(yaw_quaternion(t_map_base.yaw_rad)),
    }
}

/// The depth image as `16UC1` (millimetres, little-endian), or `None` when the frame is invalid.
pub fn depth_image(frame: &DepthFrame, ns: u64) -> Option<RawImage> {
    frame.validate().ok()?;
    Some(RawImage {
        timestamp: timestamp(ns),
        frame_id: CAMERA_FRAME.to_owned(),
        width: frame.width,
        height: frame.height,
        encoding: "16UC1".to_owned(),
        step: frame.width.checked_mul(2)?,
        data: frame.depth_mm_le.clone(),
    })
}

/// `map → base` and `base → camera` at the time of a depth frame.
pub fn camera_transforms(frame: &DepthFrame, ns: u64) -> FrameTransforms {
    FrameTransforms {
        transforms: vec![
            map_to_base(&frame.t_map_base, ns),
            transform(BASE_FRAME, CAMERA_FRAME, &frame.t_base_camera, ns),
        ],
    }
}

/// `map → base` and `base → gripper_right`, `base → gripper_left` of a robot state.
pub fn robot_transforms(state: &RobotState, ns: u64) -> FrameTransforms {
    FrameTransforms {
        transforms: vec![
            map_to_base(&state.t_map_base, ns),
            transform(BASE_FRAME, "gripper_right", &state.right.ee_pose, ns),
            transform(BASE_FRAME, "gripper_left", &state.left.ee_pose, ns),
        ],
    }
}

fn delete_all(ns: u64) -> Vec<SceneEntityDeletion> {
    vec![SceneEntityDeletion {
        timestamp: timestamp(ns),
        r#type: scene_entity_deletion::Type::All as i32,
        id: String::new(),
    }]
}

fn entity(id: String, ns: u64) -> SceneEntity {
    SceneEntity {
        timestamp: timestamp(ns),
        frame_id: BASE_FRAME.to_owned(),
        id,
        frame_locked: true,
        ..SceneEntity::default()
    }
}

fn plane_entity(plane: &SupportPlane, ns: u64) -> SceneEntity {
    let z = plane.height_m;
    let points: Vec<Point3> = plane
        .hull
        .iter()
        .map(|[x, y]| Point3 { x: *x, y: *y, z })
        .collect();
    let mut e = entity("support_plane".to_owned(), ns);
    if let Some((first, rest)) = points.split_first() {
        let triangles = rest.windows(2).flat_map(|w| [*first, w[0], w[1]]).collect();
        e.triangles.push(TriangleListPrimitive {
            points: triangles,
            color: rgba(0.3, 0.5, 0.9, 0.35),
            ..TriangleListPrimitive::default()
        });
    }
    e.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineLoop as i32,
        thickness: 0.005,
        points,
        color: rgba(0.3, 0.5, 0.9, 1.0),
        ..LinePrimitive::default()
    });
    e.metadata.push(KeyValuePair {
        key: "inliers".to_owned(),
        value: plane.inliers.to_string(),
    });
    e
}

fn object_entity(o: &PerceivedObject, ns: u64) -> SceneEntity {
    let [cx, cy, cz] = o.box_center_m;
    let yaw_rad = o.axes[0][1].atan2(o.axes[0][0]);
    let [l, w, h] = o.extents_m;
    let centre = Pose {
        position: Some(Vector3 {
            x: cx,
            y: cy,
            z: cz,
        }),
        orientation: Some(yaw_quaternion(yaw_rad)),
    };
    let colour = o.mean_rgb.map_or(rgba(0.9, 0.6, 0.1, 0.8), |[r, g, b]| {
        rgba(
            f64::from(r) / 255.0,
            f64::from(g) / 255.0,
            f64::from(b) / 255.0,
            0.8,
        )
    });
    let mut e = entity(format!("object/{}", o.id), ns);
    e.cubes.push(CubePrimitive {
        pose: Some(centre),
        size: Some(Vector3 { x: l, y: w, z: h }),
        color: colour,
    });
    e.texts.push(TextPrimitive {
        pose: Some(Pose {
            position: Some(Vector3 {
                x: cx,
                y: cy,
                z: cz + h / 2.0 + 0.03,
            }),
            orientation: Some(yaw_quaternion(0.0)),
        }),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: rgba(1.0, 1.0, 1.0, 1.0),
        text: format!(
            "object {} ({:.0}×{:.0}×{:.0} mm)",
            o.id,
            l * 1e3,
            w * 1e3,
            h * 1e3
        ),
    });
    e
}

/// The support plane and the objects of a scene, replacing the previous scene.
pub fn scene_update(scene: &SceneObjects, ns: u64) -> SceneUpdate {
    let mut entities: Vec<SceneEntity> = scene.plane.iter().map(|p| plane_entity(p, ns)).collect();
    entities.extend(scene.objects.iter().map(|o| object_entity(o, ns)));
    SceneUpdate {
        deletions: delete_all(ns),
        entities,
    }
}

fn grasp_arrow(grasp: &Grasp, length_m: f64, color: Option<Color>) -> ArrowPrimitive {
    ArrowPrimitive {
        pose: Some(fox_pose(&grasp.grasp_pose)),
        shaft_length: length_m,
        shaft_diameter: 0.008,
        head_length: 0.03,
        head_diameter: 0.02,
        color,
    }
}

fn grasp_entity(
    id: String,
    grasp: &Grasp,
    note: &str,
    color: Option<Color>,
    ns: u64,
) -> SceneEntity {
    let mut e = entity(id, ns);
    e.arrows.push(grasp_arrow(grasp, 0.08, color));
    e.metadata = vec![
        KeyValuePair {
            key: "kind".to_owned(),
            value: grasp.kind.as_str().to_owned(),
        },
        KeyValuePair {
            key: "arm".to_owned(),
            value: grasp.arm.as_str().to_owned(),
        },
        KeyValuePair {
            key: "note".to_owned(),
            value: note.to_owned(),
        },
    ];
    e
}

/// The chosen grasp (green, with its pre-grasp pose in grey) and every returned candidate:
/// rejected ones red with their reason, feasible ones yellow. Replaces the previous plan.
pub fn grasp_update(plan: &GraspPlan, ns: u64) -> SceneUpdate {
    let mut entities = Vec::with_capacity(plan.candidates.len() + 1);
    if let Some(chosen) = &plan.chosen {
        let mut e = grasp_entity(
            "grasp/chosen".to_owned(),
            chosen,
            &format!("score {:.3}", chosen.score),
            rgba(0.1, 0.9, 0.2, 1.0),
            ns,
        );
        e.arrows.push(ArrowPrimitive {
            pose: Some(fox_pose(&chosen.pregrasp_pose)),
            color: rgba(0.6, 0.6, 0.6, 0.8),
            ..grasp_arrow(chosen, 0.05, None)
        });
        entities.push(e);
    }
    for (i, c) in plan.candidates.iter().enumerate() {
        let (note, color) = match c.rejected {
            Some(reason) => (reason.as_str().to_owned(), rgba(0.9, 0.1, 0.1, 0.6)),
            None => (
                format!("score {:.3}", c.grasp.score),
                rgba(0.9, 0.8, 0.1, 0.6),
            ),
        };
        entities.push(grasp_entity(
            format!("grasp/candidate/{i}"),
            &c.grasp,
            &note,
            color,
            ns,
        ));
    }
    SceneUpdate {
        deletions: delete_all(ns),
        entities,
    }
}

/// A node transition as a log line: `path: IDLE -> RUNNING`, with the reason on failures.
pub fn transition_log(t: &NodeTransition, ns: u64) -> Log {
    let level = match t.status {
        NodeStatus::Failure => log::Level::Error,
        _ => log::Level::Info,
    };
    let mut message = format!("{}: {} -> {}", t.path, t.previous, t.status);
    if let Some(reason) = &t.reason {
        message.push_str(" (");
        message.push_str(reason);
        message.push(')');
    }
    Log {
        timestamp: timestamp(ns),
        level: level as i32,
        message,
        name: "executive".to_owned(),
        file: String::new(),
        line: t.uid,
    }
}

/// The run's outcome as a log line.
pub fn outcome_log(o: &RunOutcome, ns: u64) -> Log {
    let level = match o.status {
        NodeStatus::Failure => log::Level::Error,
        _ => log::Level::Info,
    };
    let message = match &o.reason {
        Some(r) => format!("run ended {}: {r}", o.status),
        None => format!("run ended {}", o.status),
    };
    Log {
        timestamp: timestamp(ns),
        level: level as i32,
        message,
        name: "executive".to_owned(),
        file: String::new(),
        line: 0,
    }
}
