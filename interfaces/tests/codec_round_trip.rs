//! Every message type survives a CBOR round trip unchanged; and every decoder, fed mutated
//! encodings of them (bytes overwritten, cut, or huge declared lengths inserted), returns a
//! value or an error without panicking or allocating what a length claims (issue 19).
//! `MANTIS_FUZZ_CASES` sets the fuzz case count (default 256).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

use std::collections::BTreeMap;

use interfaces::*;
use proptest::collection::vec;
use proptest::option;
use proptest::prelude::*;

fn f() -> impl Strategy<Value = f64> {
    -1.0e6..1.0e6f64
}
fn f3() -> impl Strategy<Value = [f64; 3]> {
    [f(), f(), f()]
}
fn f2() -> impl Strategy<Value = [f64; 2]> {
    [f(), f()]
}
fn text() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9 _/.-]{0,24}"
}
fn pose() -> impl Strategy<Value = Pose> {
    (f3(), [f(), f(), f(), f()]).prop_map(|(position, orientation)| Pose {
        position,
        orientation,
    })
}
fn pose2() -> impl Strategy<Value = Pose2> {
    (f(), f(), f()).prop_map(|(x, y, yaw)| Pose2::new(x, y, yaw))
}
fn points() -> impl Strategy<Value = PointSet> {
    vec(
        [-1.0e4..1.0e4f32, -1.0e4..1.0e4f32, -1.0e4..1.0e4f32],
        0..40,
    )
    .prop_map(|p| PointSet::from_points(&p))
}
fn packed() -> impl Strategy<Value = PackedU32> {
    vec(any::<u32>(), 0..40).prop_map(|v| PackedU32::from_values(&v))
}
fn intrinsics() -> impl Strategy<Value = Intrinsics> {
    (f(), f(), f(), f()).prop_map(|(fx, fy, cx, cy)| Intrinsics { fx, fy, cx, cy })
}
fn arm() -> impl Strategy<Value = Arm> {
    prop_oneof![Just(Arm::Right), Just(Arm::Left)]
}
fn kind() -> impl Strategy<Value = GraspKind> {
    prop_oneof![Just(GraspKind::Side), Just(GraspKind::Top)]
}
fn sensor() -> impl Strategy<Value = IrSensor> {
    prop_oneof![
        Just(IrSensor::TipDown),
        Just(IrSensor::TipForward),
        Just(IrSensor::Palm)
    ]
}
fn status() -> impl Strategy<Value = NodeStatus> {
    prop_oneof![
        Just(NodeStatus::Idle),
        Just(NodeStatus::Running),
        Just(NodeStatus::Success),
        Just(NodeStatus::Failure),
        Just(NodeStatus::Skipped)
    ]
}
fn change() -> impl Strategy<Value = OrientationChange> {
    prop_oneof![
        Just(OrientationChange::AlongLine),
        Just(OrientationChange::AtStart),
        Just(OrientationChange::AtEnd)
    ]
}
fn reason() -> impl Strategy<Value = RejectReason> {
    prop_oneof![
        Just(RejectReason::GraspWidth),
        Just(RejectReason::ContactAngle),
        Just(RejectReason::ObjectHeight),
        Just(RejectReason::Reachability),
        Just(RejectReason::ShoulderCollision),
        Just(RejectReason::ForearmCollision),
        Just(RejectReason::GripperCollision),
        Just(RejectReason::Excluded)
    ]
}

fn depth_frame() -> impl Strategy<Value = DepthFrame> {
    (
        1u32..8,
        1u32..8,
        intrinsics(),
        pose(),
        pose2(),
        f(),
        any::<u64>(),
    )
        .prop_flat_map(|(w, h, i, tc, tb, stamp, seq)| {
            let n = (w * h) as usize;
            (vec(any::<u16>(), n), option::of(vec(any::<u8>(), 3 * n))).prop_map(move |(d, rgb)| {
                let mut fr = DepthFrame::from_depth_mm(w, h, &d, i, tc);
                fr.t_map_base = tb;
                fr.stamp_s = stamp;
                fr.sequence = seq;
                fr.rgb = rgb.map(Into::into);
                fr
            })
        })
}

fn plane() -> impl Strategy<Value = SupportPlane> {
    (f3(), f(), any::<u32>(), vec(f2(), 0..8)).prop_map(|(normal, height_m, inliers, hull)| {
        SupportPlane {
            normal,
            height_m,
            inliers,
            hull,
        }
    })
}

fn object() -> impl Strategy<Value = PerceivedObject> {
    (
        (any::<u32>(), f3(), f3(), f3(), [f2(), f2()], f()),
        (
            any::<u32>(),
            option::of(any::<[u8; 3]>()),
            any::<u32>(),
            points(),
            packed(),
        ),
    )
        .prop_map(
            |(
                (id, centroid_m, box_center_m, extents_m, axes, height_m),
                (point_count, mean_rgb, age_frames, points, pixels),
            )| PerceivedObject {
                id,
                centroid_m,
                box_center_m,
                extents_m,
                axes,
                height_m,
                point_count,
                mean_rgb,
                age_frames,
                points,
                pixels,
            },
        )
}

fn timings() -> impl Strategy<Value = StageTimings> {
    (f(), f(), f(), f()).prop_map(|(a, b, c, d)| StageTimings {
        normals_ms: a,
        plane_ms: b,
        objects_ms: c,
        total_ms: d,
    })
}

fn scene() -> impl Strategy<Value = SceneObjects> {
    (
        (any::<u64>(), f(), pose2(), option::of(plane())),
        (
            vec(object(), 0..3),
            points(),
            option::of(text()),
            timings(),
            any::<u64>(),
        ),
    )
        .prop_map(
            |(
                (frame_sequence, stamp_s, t_map_base, plane),
                (objects, other_points, note, timings, dropped_frames),
            )| {
                SceneObjects {
                    frame_sequence,
                    stamp_s,
                    t_map_base,
                    plane,
                    objects,
                    other_points,
                    note,
                    timings,
                    dropped_frames,
                }
            },
        )
}

fn geometry() -> impl Strategy<Value = RobotGeometry> {
    (f(), f(), f3(), f()).prop_map(|(a, b, s, w)| {
        let mut g = RobotGeometry::cosero();
        g.right.upper_arm_m = a;
        g.left.forearm_m = b;
        g.right.shoulder_base_m = s;
        g.weights.width = w;
        g
    })
}

fn grasp() -> impl Strategy<Value = Grasp> {
    (kind(), arm(), pose(), pose(), f(), f(), any::<bool>()).prop_map(
        |(kind, arm, grasp_pose, pregrasp_pose, width_m, score, yaw_clamped)| Grasp {
            kind,
            arm,
            grasp_pose,
            pregrasp_pose,
            width_m,
            score,
            yaw_clamped,
        },
    )
}

fn grasp_request() -> impl Strategy<Value = GraspRequest> {
    (
        points(),
        points(),
        f(),
        option::of(geometry()),
        vec(kind(), 0..3),
        vec(arm(), 0..3),
        any::<bool>(),
    )
        .prop_map(
            |(object, obstacles, support_height_m, geometry, kinds, arms, with_candidates)| {
                GraspRequest {
                    object,
                    obstacles,
                    support_height_m,
                    geometry,
                    kinds,
                    arms,
                    with_candidates,
                }
            },
        )
}

fn grasp_plan() -> impl Strategy<Value = GraspPlan> {
    (
        option::of(grasp()),
        any::<u32>(),
        proptest::collection::btree_map(text(), any::<u32>(), 0..4),
        vec((grasp(), option::of(reason())), 0..4),
        (f3(), [f2(), f2()], f3()),
        f(),
    )
        .prop_map(
            |(chosen, candidate_count, rejected, cands, (c, axes, e), planning_ms)| GraspPlan {
                chosen,
                candidate_count,
                rejected: rejected.into_iter().collect::<BTreeMap<_, _>>(),
                candidates: cands
                    .into_iter()
                    .map(|(grasp, rejected)| GraspCandidate { grasp, rejected })
                    .collect(),
                object: ObjectProperties {
                    center_m: c,
                    axes,
                    extents_m: e,
                },
                planning_ms,
            },
        )
}

fn arm_state() -> impl Strategy<Value = ArmState> {
    (
        pose(),
        f3(),
        f(),
        any::<bool>(),
        (f(), f(), f()),
        any::<[bool; 3]>(),
        f3(),
    )
        .prop_map(
            |(ee_pose, shoulder_base_m, gripper_width_m, holding, (a, b, c), compliant, d)| {
                ArmState {
                    ee_pose,
                    shoulder_base_m,
                    gripper_width_m,
                    holding,
                    ir: IrReadings {
                        tip_down_m: a,
                        tip_forward_m: b,
                        palm_m: c,
                    },
                    compliant,
                    compliance_displacement_m: d,
                }
            },
        )
}

fn robot_state() -> impl Strategy<Value = RobotState> {
    ((f(), pose2(), f(), f(), f(), f()), arm_state(), arm_state()).prop_map(
        |(
            (stamp_s, t_map_base, torso_lift_m, torso_yaw_rad, head_pan_rad, head_tilt_rad),
            right,
            left,
        )| {
            RobotState {
                stamp_s,
                t_map_base,
                torso_lift_m,
                torso_yaw_rad,
                head_pan_rad,
                head_tilt_rad,
                right,
                left,
            }
        },
    )
}

fn outcome() -> impl Strategy<Value = CommandOutcome> {
    prop_oneof![
        Just(CommandOutcome::Reached),
        (sensor(), f())
            .prop_map(|(sensor, reading_m)| CommandOutcome::Guarded { sensor, reading_m }),
        text().prop_map(|limit| CommandOutcome::Refused { limit }),
        text().prop_map(|with| CommandOutcome::Collided { with }),
        prop_oneof![
            Just(StopCause::StopCommand),
            Just(StopCause::NewerCommand),
            Just(StopCause::ExecutiveGone),
            Just(StopCause::HeartbeatLost),
        ]
        .prop_map(|by| CommandOutcome::Stopped { by }),
    ]
}

fn round_trip<T>(value: &T)
where
    T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug,
{
    let bytes = codec::encode(value).unwrap();
    let back: T = codec::decode(&bytes).unwrap();
    assert_eq!(&back, value);
    // Both decoders behind `codec::decode` read it: the fast one without falling back.
    let fast: T = cbor4ii::serde::from_slice(&bytes).expect("cbor4ii decodes it directly");
    assert_eq!(&fast, value);
    let slow: T = ciborium::from_reader(bytes.as_slice()).unwrap();
    assert_eq!(&slow, value);
    // The payload the services send is the same bytes.
    let payload = codec::encode_zbytes(value).unwrap();
    assert_eq!(payload.to_bytes().as_ref(), bytes.as_slice());
}

#[test]
fn half_floats_from_other_encoders_decode() {
    // ciborium (like Python's cbor2) writes a float in the shortest form that keeps it: 0.5
    // as a half float, which the fast decoder refuses for an `f64`; `decode` falls back.
    let pose = Pose {
        position: [0.5, 1.0, -2.25],
        orientation: [0.0, 0.0, 65504.0, 1.0e-7],
    };
    round_trip(&pose);
    let mut short = Vec::new();
    ciborium::into_writer(&pose, &mut short).unwrap();
    assert!(
        short.len() < 60,
        "{} bytes: half floats expected",
        short.len()
    );
    assert!(cbor4ii::serde::from_slice::<Pose>(&short).is_err());
    let back: Pose = codec::decode(&short).unwrap();
    assert_eq!(back, pose);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn camera_messages(frame in depth_frame(), t in any::<Option<(u32, u32)>>()) {
        round_trip(&frame);
        round_trip(&CameraTrigger { resolution: t });
    }

    #[test]
    fn perception_messages(s in scene(), with_points in any::<bool>(), fresh in any::<bool>()) {
        round_trip(&s);
        round_trip(&PerceptionQuery {
            with_points,
            fresh,
            support: fresh.then_some(interfaces::SupportBand {
                min_height_m: -0.05,
                max_height_m: 0.1,
            }),
            exclude: if with_points {
                vec![interfaces::BaseBox {
                    min_m: [0.1, -0.3, 0.6],
                    max_m: [0.3, -0.1, 0.9],
                }]
            } else {
                Vec::new()
            },
            region: (!fresh).then_some(interfaces::BaseBox {
                min_m: [0.3, -0.5, 0.7],
                max_m: [1.2, 0.5, 1.5],
            }),
        });
    }

    #[test]
    fn grasp_messages(req in grasp_request(), plan in grasp_plan(), g in geometry()) {
        round_trip(&req);
        round_trip(&plan);
        round_trip(&g);
    }

    #[test]
    fn robot_messages(
        state in robot_state(),
        out in outcome(),
        d in f(),
        p in pose(),
        p2 in pose2(),
        a in arm(),
        s in sensor(),
        yaw in change(),
        pitch in change(),
        speed in option::of(f()),
        lift in option::of(f()),
        axes in any::<[bool; 3]>(),
    ) {
        round_trip(&state);
        round_trip(&CommandResult { outcome: out, duration_s: d, state });
        round_trip(&BaseCommand { target: BaseTarget::Absolute(p2), max_speed_mps: speed });
        round_trip(&BaseCommand { target: BaseTarget::Relative(p2), max_speed_mps: None });
        round_trip(&TorsoCommand { lift_m: lift, yaw_rad: speed });
        round_trip(&HeadCommand { pan_rad: d, tilt_rad: -d });
        round_trip(&ArmCommand {
            arm: a,
            target: p,
            speed_mps: d,
            yaw,
            pitch,
            guards: vec![Guard::below(s, d)],
        });
        round_trip(&GripperCommand { arm: a, action: GripperAction::Open { width_m: d } });
        round_trip(&GripperCommand { arm: a, action: GripperAction::Close });
        round_trip(&ComplianceCommand { arm: a, axes });
        round_trip(&StopCommand {});
    }

    #[test]
    fn monitoring_messages(
        run_id in any::<u64>(),
        seq in any::<u64>(),
        stamp in f(),
        uid in any::<u32>(),
        parent in option::of(any::<u32>()),
        a in status(),
        b in status(),
        t in text(),
        r in option::of(text()),
    ) {
        round_trip(&TreeStructure {
            run_id,
            tree_id: t.clone(),
            nodes: vec![TreeNodeInfo {
                uid,
                parent,
                name: t.clone(),
                registration_id: t.clone(),
                kind: "action".into(),
                path: t.clone(),
                ports: vec![(t.clone(), t.clone())],
            }],
        });
        round_trip(&NodeTransition {
            run_id,
            sequence: seq,
            stamp_s: stamp,
            uid,
            path: t.clone(),
            previous: a,
            status: b,
            reason: r.clone(),
        });
        round_trip(&BlackboardChange {
            run_id,
            sequence: seq,
            stamp_s: stamp,
            scope: "/".into(),
            key: t.clone(),
            value_json: "1.5".into(),
        });
        round_trip(&RunOutcome { run_id, status: b, reason: r, stamp_s: stamp, dropped_messages: seq });
        round_trip(&OperatorMessage { from: t.clone(), text: t.clone() });
        round_trip(&WorldEvent { stamp_s: stamp, kind: t.clone(), subject: t.clone(), detail: t });
    }
}

#[test]
fn bulk_arrays_are_byte_strings() {
    // A Python client relies on bulk arrays arriving as CBOR byte strings (major type 2),
    // not as arrays of numbers.
    let ps = PointSet::from_points(&[[1.0, 2.0, 3.0]]);
    let bytes = codec::encode(&ps).unwrap();
    let value: ciborium::Value = ciborium::from_reader(&bytes[..]).unwrap();
    let map = value.as_map().unwrap();
    assert!(map[0].1.is_bytes(), "{value:?}");
}

/// Decodes `bytes` as every message type; a decoded depth frame or point set is validated.
fn decode_as_every_message(bytes: &[u8]) {
    macro_rules! each {
        ($($t:ty),* $(,)?) => {
            $( let _ = codec::decode::<$t>(bytes); )*
        };
    }
    each!(
        CameraTrigger,
        SceneObjects,
        PerceptionQuery,
        PerceivedObject,
        GraspRequest,
        GraspPlan,
        Grasp,
        RobotGeometry,
        RobotState,
        CommandResult,
        BaseCommand,
        TorsoCommand,
        HeadCommand,
        ArmCommand,
        GripperCommand,
        ComplianceCommand,
        StopCommand,
        TreeStructure,
        NodeTransition,
        BlackboardChange,
        RunOutcome,
        OperatorMessage,
        WorldEvent,
        Pose,
        Pose2,
        PackedU32,
    );
    if let Ok(frame) = codec::decode::<DepthFrame>(bytes) {
        let _ = frame.validate();
        let _ = frame.depth_mm();
    }
    if let Ok(points) = codec::decode::<PointSet>(bytes) {
        let _ = points.to_points();
    }
}

/// One change to an encoding.
#[derive(Debug, Clone)]
enum Mutation {
    /// Overwrite the byte at (the index modulo the length) with this one.
    Overwrite(usize, u8),
    /// Cut the bytes at (the index modulo the length).
    Truncate(usize),
    /// Insert a CBOR head declaring a huge length (array, map, byte or text string).
    HugeLength(usize, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Overwrite(i, b)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        2 => (any::<usize>(), prop::sample::select(vec![0x5bu8, 0x7b, 0x9b, 0xbb, 0x5a, 0x9a]))
            .prop_map(|(i, h)| Mutation::HugeLength(i, h)),
    ]
}

fn mutate(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for m in mutations {
        if bytes.is_empty() {
            break;
        }
        match *m {
            Mutation::Overwrite(i, b) => {
                let at = i % bytes.len();
                bytes[at] = b;
            }
            Mutation::Truncate(i) => bytes.truncate(i % bytes.len()),
            Mutation::HugeLength(i, head) => {
                let at = i % bytes.len();
                let width = if head & 0x1f == 0x1b { 8 } else { 4 };
                let mut inserted = vec![head];
                inserted.extend(std::iter::repeat_n(0xff, width));
                bytes.splice(at..at, inserted);
            }
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(interfaces::fuzz::cases(256)))]

    #[test]
    fn fuzz_decoders_with_random_bytes(bytes in vec(any::<u8>(), 0..256)) {
        decode_as_every_message(&bytes);
    }

    #[test]
    fn fuzz_decoders_with_mutated_messages(
        frame in depth_frame(),
        scene in scene(),
        plan in grasp_plan(),
        request in grasp_request(),
        state in robot_state(),
        which in 0usize..5,
        mutations in vec(mutation(), 1..5),
    ) {
        let bytes = match which {
            0 => codec::encode(&frame),
            1 => codec::encode(&scene),
            2 => codec::encode(&plan),
            3 => codec::encode(&request),
            _ => codec::encode(&state),
        }
        .unwrap();
        decode_as_every_message(&mutate(bytes, &mutations));
    }
}

/// A message declaring a 2^64-byte depth buffer or a billion-element array is an error,
/// decided before anything of that size is allocated.
#[test]
fn huge_declared_lengths_are_errors_not_allocations() {
    let frame = DepthFrame::from_depth_mm(2, 1, &[1, 2], Intrinsics::kinect(2, 1), Pose::IDENTITY);
    let bytes = codec::encode(&frame).unwrap();
    // The depth buffer's head: a byte string of 4 bytes (0x44).
    let at = bytes
        .windows(5)
        .position(|w| w == [0x44, 1, 0, 2, 0])
        .unwrap();
    let mut huge = bytes[..at].to_vec();
    huge.extend_from_slice(&[0x5b, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]);
    huge.extend_from_slice(&bytes[at + 1..]);
    assert!(codec::decode::<DepthFrame>(&huge).is_err());
    let mut array = vec![0x9b, 0, 0, 0, 0, 0x40, 0, 0, 0];
    array.extend_from_slice(&[0; 16]);
    assert!(codec::decode::<SceneObjects>(&array).is_err());
    assert!(codec::decode::<Vec<u64>>(&array).is_err());
    // A declared 4e9 × 4e9 frame is refused by its size, not by an overflowing product.
    let mut wide = frame.clone();
    wide.width = u32::MAX;
    wide.height = u32::MAX;
    let e = wide.validate().unwrap_err().to_string();
    assert!(e.contains("each side must be 1 to 65535"), "{e}");
}
