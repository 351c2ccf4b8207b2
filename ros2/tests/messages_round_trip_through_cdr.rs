//! Every message encodes to CDR and decodes back to itself; the byte layout of a small
//! message is the one the CDR rules give (4-byte header, alignment from the header's end).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ros2::msg::builtin_interfaces::{Duration, Time};
use ros2::msg::geometry_msgs::{
    Point, Pose, PoseStamped, PoseWithCovariance, Quaternion, Transform, TransformStamped, Twist,
    Vector3,
};
use ros2::msg::sensor_msgs::{CameraInfo, Image, PointCloud2, PointField, RegionOfInterest};
use ros2::msg::std_msgs::{ColorRGBA, Header, StringMessage};
use ros2::msg::tf2_msgs::TFMessage;
use ros2::msg::vision_msgs::{
    BoundingBox3D, Detection3D, Detection3DArray, ObjectHypothesis, ObjectHypothesisWithPose,
};
use ros2::msg::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use ros2::{ByteSequence, CdrError, LongArray, Message, decode, encode};

fn round_trip<'a, M>(message: &M, payload: &'a mut Vec<u8>) -> M
where
    M: serde::Serialize + serde::Deserialize<'a> + Message + PartialEq + std::fmt::Debug,
{
    *payload = encode(message).unwrap();
    assert_eq!(&payload[..4], &[0, 1, 0, 0], "{}", M::TYPE_NAME);
    decode::<M>(payload).unwrap()
}

macro_rules! assert_round_trip {
    ($($m:expr),* $(,)?) => {$({
        let message = $m;
        let mut payload = Vec::new();
        let back = round_trip(&message, &mut payload);
        assert_eq!(back, message);
    })*};
}

fn header(frame: &str) -> Header {
    Header {
        stamp: Time {
            sec: 1_700_000_000,
            nanosec: 250_000_000,
        },
        frame_id: frame.into(),
    }
}

fn pose() -> Pose {
    Pose {
        position: Point {
            x: 0.5,
            y: -0.25,
            z: 0.75,
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: std::f64::consts::FRAC_1_SQRT_2,
            w: std::f64::consts::FRAC_1_SQRT_2,
        },
    }
}

#[test]
fn a_string_has_the_cdr_layout() {
    let payload = encode(&StringMessage { data: "hi".into() }).unwrap();
    // header, u32 length 3 (with the terminating NUL), 'h', 'i', NUL
    assert_eq!(payload, [0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0]);
}

#[test]
fn a_stamped_pose_has_the_cdr_layout() {
    let payload = encode(&PoseStamped {
        header: Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "a".into(),
        },
        pose: pose(),
    })
    .unwrap();
    // sec, nanosec, "a" (length 2 + 'a' + NUL = 6 bytes), then padding to 8 (from the
    // header's end) before the first float64.
    assert_eq!(
        &payload[4..18],
        &[1, 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, b'a', 0]
    );
    assert_eq!(&payload[18..20], &[0, 0]);
    assert_eq!(&payload[20..28], &0.5f64.to_le_bytes());
    assert_eq!(payload.len(), 4 + 16 + 7 * 8);
}

#[test]
fn every_message_round_trips() {
    assert_round_trip!(
        StringMessage {
            data: "pick up the cup".into()
        },
        Duration { sec: 3, nanosec: 5 },
        ColorRGBA {
            r: 1.0,
            g: 0.5,
            b: 0.25,
            a: 1.0
        },
        PoseStamped {
            header: header("base_link"),
            pose: pose()
        },
        Twist {
            linear: Vector3 {
                x: 0.2,
                y: 0.0,
                z: 0.0
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: -0.4
            },
        },
        TFMessage {
            transforms: vec![
                TransformStamped {
                    header: header("base_link"),
                    child_frame_id: "camera_depth_optical_frame".into(),
                    transform: Transform {
                        translation: Vector3 {
                            x: 0.1,
                            y: 0.0,
                            z: 1.2
                        },
                        rotation: Quaternion {
                            x: -0.5,
                            y: 0.5,
                            z: -0.5,
                            w: 0.5
                        },
                    },
                },
                TransformStamped {
                    header: header("map"),
                    child_frame_id: "base_link".into(),
                    transform: Transform {
                        translation: Vector3::default(),
                        rotation: Quaternion::IDENTITY
                    },
                },
            ],
        },
        Image {
            header: header("camera"),
            height: 2,
            width: 3,
            encoding: "16UC1".into(),
            is_bigendian: 0,
            step: 6,
            data: ByteSequence::from((0u8..12).collect::<Vec<_>>()),
        },
        CameraInfo {
            header: header("camera"),
            height: 480,
            width: 640,
            distortion_model: "plumb_bob".into(),
            d: vec![0.1, -0.2, 0.0, 0.0, 0.01],
            k: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [
                525.0, 0.0, 319.5, 0.0, 0.0, 525.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0
            ],
            binning_x: 0,
            binning_y: 0,
            roi: RegionOfInterest {
                x_offset: 1,
                y_offset: 2,
                height: 3,
                width: 4,
                do_rectify: true
            },
        },
        PointCloud2 {
            header: header("camera"),
            height: 1,
            width: 2,
            fields: vec![PointField {
                name: "x".into(),
                offset: 0,
                datatype: 7,
                count: 1
            }],
            is_bigendian: false,
            point_step: 4,
            row_step: 8,
            data: ByteSequence::from(vec![0u8; 8]),
            is_dense: true,
        },
        MarkerArray {
            markers: vec![Marker {
                header: header("base_link"),
                ns: "objects".into(),
                id: 7,
                r#type: Marker::CUBE,
                action: Marker::ADD,
                pose: pose(),
                scale: Vector3 {
                    x: 0.06,
                    y: 0.06,
                    z: 0.12
                },
                color: ColorRGBA {
                    r: 0.9,
                    g: 0.1,
                    b: 0.1,
                    a: 0.8
                },
                lifetime: Duration { sec: 1, nanosec: 0 },
                frame_locked: true,
                points: vec![Point {
                    x: 1.0,
                    y: 2.0,
                    z: 3.0
                }],
                colors: vec![ColorRGBA::default()],
                texture_resource: String::new(),
                uv_coordinates: vec![UVCoordinate { u: 0.5, v: 0.25 }],
                text: "cup".into(),
                mesh_resource: String::new(),
                mesh_file: MeshFile {
                    filename: "m.stl".into(),
                    data: ByteSequence::from(vec![1, 2, 3])
                },
                mesh_use_embedded_materials: false,
                ..Marker::default()
            }],
        },
        Detection3DArray {
            header: header("base_link"),
            detections: vec![Detection3D {
                header: header("base_link"),
                results: vec![ObjectHypothesisWithPose {
                    hypothesis: ObjectHypothesis {
                        class_id: "object".into(),
                        score: 1.0
                    },
                    pose: PoseWithCovariance {
                        pose: pose(),
                        covariance: LongArray([0.5; 36])
                    },
                }],
                bbox: BoundingBox3D {
                    center: pose(),
                    size: Vector3 {
                        x: 0.1,
                        y: 0.2,
                        z: 0.3
                    }
                },
                id: "3".into(),
            }],
        },
    );
}

#[test]
fn decoded_byte_sequences_borrow_from_the_payload() {
    let image = Image {
        encoding: "16UC1".into(),
        data: ByteSequence::from(vec![7u8; 64]),
        ..Image::default()
    };
    let payload = encode(&image).unwrap();
    let decoded: Image<'_> = decode(&payload).unwrap();
    let data = decoded.data.as_slice();
    assert!(payload.as_ptr_range().contains(&data.as_ptr()));
}

#[test]
fn bad_payloads_are_errors_that_say_why() {
    let short = decode::<StringMessage>(&[0, 1]).unwrap_err();
    assert!(matches!(short, CdrError::NoHeader { len: 2 }), "{short}");
    let xcdr2 = decode::<StringMessage>(&[0, 7, 0, 0, 1, 0, 0, 0, 0]).unwrap_err();
    assert!(xcdr2.to_string().contains("not plain CDR"), "{xcdr2}");
    let mut payload = encode(&TFMessage {
        transforms: vec![TransformStamped::default()],
    })
    .unwrap();
    payload.truncate(payload.len() - 3);
    let truncated = decode::<TFMessage>(&payload).unwrap_err();
    assert!(
        truncated.to_string().contains("tf2_msgs/msg/TFMessage"),
        "{truncated}"
    );
    // A sequence length far beyond the payload is an error, not an allocation.
    let huge = decode::<TFMessage>(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0x7f]).unwrap_err();
    assert!(matches!(huge, CdrError::Body { .. }), "{huge}");
}
