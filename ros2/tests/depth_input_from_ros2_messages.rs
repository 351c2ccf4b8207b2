//! Depth images and point clouds become mantis's depth input: an unpadded little-endian
//! 16UC1 image shares the payload's bytes, padded, big-endian and 32FC1 images are converted
//! in one copy, point clouds organized or not give their points; bad messages are errors
//! that say what was wrong.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use bytes::Bytes;
use ros2::msg::builtin_interfaces::Time;
use ros2::msg::sensor_msgs::{CameraInfo, Image, PointCloud2, PointField};
use ros2::msg::std_msgs::Header;
use ros2::{ByteSequence, DepthError, cloud_points, depth_frame, encode};

const W: u32 = 4;
const H: u32 = 3;

fn info(width: u32, height: u32) -> CameraInfo {
    CameraInfo {
        width,
        height,
        k: [500.0, 0.0, 1.5, 0.0, 510.0, 1.0, 0.0, 0.0, 1.0],
        ..CameraInfo::default()
    }
}

/// Depth of pixel `i` in millimetres: 0 (no reading) at 5, else 1000 + 7·i.
fn mm(i: u32) -> u16 {
    if i == 5 { 0 } else { 1000 + 7 * i as u16 }
}

fn image(encoding: &str, big_endian: bool, pad: u32) -> Bytes {
    let bytes_per_pixel = if encoding == "32FC1" { 4 } else { 2 };
    let mut data = Vec::new();
    for row in 0..H {
        for col in 0..W {
            let d = mm(row * W + col);
            let px: Vec<u8> = match (encoding, big_endian) {
                ("32FC1", false) => (f32::from(d) / 1000.0).to_le_bytes().to_vec(),
                ("32FC1", true) => (f32::from(d) / 1000.0).to_be_bytes().to_vec(),
                (_, false) => d.to_le_bytes().to_vec(),
                (_, true) => d.to_be_bytes().to_vec(),
            };
            data.extend_from_slice(&px);
        }
        data.extend(std::iter::repeat_n(0xee, pad as usize));
    }
    let message = Image {
        header: Header {
            stamp: Time {
                sec: 12,
                nanosec: 500_000_000,
            },
            frame_id: "camera_depth_optical_frame".into(),
        },
        height: H,
        width: W,
        encoding: encoding.into(),
        is_bigendian: u8::from(big_endian),
        step: W * bytes_per_pixel + pad,
        data: ByteSequence::from(data),
    };
    Bytes::from(encode(&message).unwrap())
}

fn expected_mm() -> Vec<u16> {
    (0..W * H).map(mm).collect()
}

#[test]
fn a_16uc1_image_is_the_frame_without_a_copy() {
    let payload = image("16UC1", false, 0);
    let frame = depth_frame(&payload, &info(W, H)).unwrap();
    assert_eq!(frame.depth_mm(), expected_mm());
    assert!(
        payload.as_ptr_range().contains(&frame.depth_mm_le.as_ptr()),
        "shares the payload"
    );
    assert_eq!((frame.width, frame.height), (W, H));
    assert_eq!((frame.intrinsics.fx, frame.intrinsics.fy), (500.0, 510.0));
    assert_eq!((frame.intrinsics.cx, frame.intrinsics.cy), (1.5, 1.0));
    assert!((frame.stamp_s - 12.5).abs() < 1e-9);
}

#[test]
fn padded_big_endian_and_float_images_are_converted() {
    for (encoding, big_endian, pad) in [
        ("16UC1", false, 4),
        ("16UC1", true, 0),
        ("mono16", true, 2),
        ("32FC1", false, 0),
        ("32FC1", true, 8),
    ] {
        let payload = image(encoding, big_endian, pad);
        let frame = depth_frame(&payload, &info(W, H)).unwrap();
        assert_eq!(
            frame.depth_mm(),
            expected_mm(),
            "{encoding} big-endian {big_endian} pad {pad}"
        );
    }
}

#[test]
fn float_depths_without_a_reading_become_zero() {
    let depths = [
        f32::NAN,
        f32::INFINITY,
        -1.0,
        0.0,
        70.0,
        0.0005,
        1.2344,
        2.0,
    ];
    let data: Vec<u8> = depths.iter().flat_map(|d| d.to_le_bytes()).collect();
    let payload = Bytes::from(
        encode(&Image {
            height: 2,
            width: 4,
            encoding: "32FC1".into(),
            step: 16,
            data: ByteSequence::from(data),
            ..Image::default()
        })
        .unwrap(),
    );
    let frame = depth_frame(&payload, &info(4, 2)).unwrap();
    assert_eq!(frame.depth_mm(), [0, 0, 0, 0, 0, 1, 1234, 2000]);
}

#[test]
fn unusable_images_are_errors_that_say_why() {
    let payload = image("16UC1", false, 0);
    let err = depth_frame(&payload, &info(640, 480)).unwrap_err();
    assert!(matches!(err, DepthError::CameraInfoSize { .. }), "{err}");
    assert!(err.to_string().contains("640x480"), "{err}");

    let mut no_pinhole = info(W, H);
    no_pinhole.k = [0.0; 9];
    let err = depth_frame(&payload, &no_pinhole).unwrap_err();
    assert!(err.to_string().contains("fx = k[0]"), "{err}");

    let err = depth_frame(&image("rgb8", false, 0), &info(W, H)).unwrap_err();
    assert!(err.to_string().contains("16UC1"), "{err}");

    let short = Bytes::from(
        encode(&Image {
            height: H,
            width: W,
            encoding: "16UC1".into(),
            step: W * 2,
            data: ByteSequence::from(vec![0u8; 10]),
            ..Image::default()
        })
        .unwrap(),
    );
    let err = depth_frame(&short, &info(W, H)).unwrap_err();
    assert!(
        matches!(
            err,
            DepthError::Size {
                needed: 24,
                len: 10,
                ..
            }
        ),
        "{err}"
    );

    let err = depth_frame(&Bytes::from_static(&[0, 1, 0]), &info(W, H)).unwrap_err();
    assert!(matches!(err, DepthError::Cdr(_)), "{err}");

    // Regression: a 0x0 image (and camera info) that needs converting divided its data into
    // rows of 0 bytes, a panic.
    for (encoding, big_endian) in [("32FC1", false), ("16UC1", true)] {
        let empty = Bytes::from(
            encode(&Image {
                encoding: encoding.into(),
                is_bigendian: u8::from(big_endian),
                ..Image::default()
            })
            .unwrap(),
        );
        let err = depth_frame(&empty, &info(0, 0)).unwrap_err();
        assert!(matches!(err, DepthError::Empty { .. }), "{err}");
    }
}

fn field(name: &str, offset: u32, datatype: u8) -> PointField {
    PointField {
        name: name.into(),
        offset,
        datatype,
        count: 1,
    }
}

/// A cloud of `width × height` points `(i, −i, 1 + i)` with an rgb field between y and z, the
/// last point NaN (no reading).
fn cloud(width: u32, height: u32, row_pad: u32) -> Vec<u8> {
    let point_step = 16;
    let mut data = Vec::new();
    for row in 0..height {
        for col in 0..width {
            let i = (row * width + col) as f32;
            let last = row == height - 1 && col == width - 1;
            let (x, y, z) = if last {
                (f32::NAN, f32::NAN, f32::NAN)
            } else {
                (i, -i, 1.0 + i)
            };
            data.extend_from_slice(&x.to_le_bytes());
            data.extend_from_slice(&y.to_le_bytes());
            data.extend_from_slice(&0x00ff_0000u32.to_le_bytes());
            data.extend_from_slice(&z.to_le_bytes());
        }
        data.extend(std::iter::repeat_n(0u8, row_pad as usize));
    }
    encode(&PointCloud2 {
        height,
        width,
        fields: vec![
            field("x", 0, PointField::FLOAT32),
            field("y", 4, PointField::FLOAT32),
            field("rgb", 8, PointField::FLOAT32),
            field("z", 12, PointField::FLOAT32),
        ],
        point_step,
        row_step: width * point_step + row_pad,
        data: ByteSequence::from(data),
        is_dense: false,
        ..PointCloud2::default()
    })
    .unwrap()
}

#[test]
fn organized_and_unorganized_clouds_give_their_points() {
    for (width, height, pad) in [(4, 3, 0), (4, 3, 12), (12, 1, 0)] {
        let points = cloud_points(&cloud(width, height, pad)).unwrap();
        assert_eq!(points.is_organized(), height > 1);
        assert_eq!(points.x.len(), (width * height) as usize);
        for i in 0..(width * height - 1) as usize {
            let f = i as f32;
            assert_eq!((points.x[i], points.y[i], points.z[i]), (f, -f, 1.0 + f));
        }
        assert!(points.z.last().unwrap().is_nan(), "no reading stays NaN");
    }
}

#[test]
fn float64_fields_are_read_too() {
    let data: Vec<u8> = [1.5f64, -2.5, 3.25]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let payload = encode(&PointCloud2 {
        height: 1,
        width: 1,
        fields: vec![
            field("x", 0, PointField::FLOAT64),
            field("y", 8, PointField::FLOAT64),
            field("z", 16, PointField::FLOAT64),
        ],
        point_step: 24,
        row_step: 24,
        data: ByteSequence::from(data),
        ..PointCloud2::default()
    })
    .unwrap();
    let points = cloud_points(&payload).unwrap();
    assert_eq!((points.x[0], points.y[0], points.z[0]), (1.5, -2.5, 3.25));
}

#[test]
fn unusable_clouds_are_errors_that_say_why() {
    let mut no_z = PointCloud2 {
        height: 1,
        width: 1,
        fields: vec![
            field("x", 0, PointField::FLOAT32),
            field("y", 4, PointField::FLOAT32),
        ],
        point_step: 8,
        row_step: 8,
        data: ByteSequence::from(vec![0u8; 8]),
        ..PointCloud2::default()
    };
    let err = cloud_points(&encode(&no_z).unwrap()).unwrap_err();
    assert!(err.to_string().contains("`z` is missing"), "{err}");

    no_z.fields.push(field("z", 8, PointField::FLOAT32));
    let err = cloud_points(&encode(&no_z).unwrap()).unwrap_err();
    assert!(err.to_string().contains("does not fit"), "{err}");

    no_z.fields[2] = field("z", 4, 2);
    let err = cloud_points(&encode(&no_z).unwrap()).unwrap_err();
    assert!(err.to_string().contains("datatype 2"), "{err}");

    let short = PointCloud2 {
        height: 100,
        width: 100,
        fields: vec![
            field("x", 0, PointField::FLOAT32),
            field("y", 4, PointField::FLOAT32),
            field("z", 8, PointField::FLOAT32),
        ],
        point_step: 12,
        row_step: 1200,
        data: ByteSequence::from(vec![0u8; 12]),
        ..PointCloud2::default()
    };
    let err = cloud_points(&encode(&short).unwrap()).unwrap_err();
    assert!(matches!(err, DepthError::Size { .. }), "{err}");
}
