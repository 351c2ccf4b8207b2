//! The ROS 2 depth path beside mantis's CBOR path, in one run, at 640x480: decoding a frame
//! (CDR `sensor_msgs/Image` 16UC1 with its `CameraInfo`, or CBOR `DepthFrame`) and the whole
//! per-frame work (decode, back-projection, perception with the estimated "up", one thread).
//!
//! The frame is the real Kinect cloud `testdata/pcl/milk_cartoon_all_small_clorox.pcd` as
//! millimetres with its fitted pinhole.
//!
//! `cargo bench --workspace --bench depth_frame_paths -- --warm-up-time 1 --measurement-time 5`
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use bytes::Bytes;
use criterion::{Criterion, criterion_group, criterion_main};
use interfaces::{DepthFrame, Pose, codec};
use perception::{DepthRange, OrganizedCloud, Orientation, Perception, PerceptionParams};
use ros2::msg::sensor_msgs::{CameraInfo, Image};
use ros2::{ByteSequence, encode};

const SOURCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../testdata/pcl/milk_cartoon_all_small_clorox.pcd"
);

/// The same frame as a CBOR `DepthFrame` and as CDR `Image` + `CameraInfo`.
fn frames() -> (Bytes, Bytes, CameraInfo) {
    let cloud = perception::read_pcd(std::path::Path::new(SOURCE)).unwrap();
    let intrinsics = cloud.intrinsics().unwrap();
    let depth_mm: Vec<u16> = cloud
        .z()
        .iter()
        .map(|z| {
            if z.is_finite() {
                (z * 1000.0).round() as u16
            } else {
                0
            }
        })
        .collect();
    let (w, h) = (cloud.width() as u32, cloud.height() as u32);
    let frame = DepthFrame::from_depth_mm(w, h, &depth_mm, intrinsics, Pose::IDENTITY);
    let cbor = Bytes::from(codec::encode(&frame).unwrap());
    let image = Image {
        height: h,
        width: w,
        encoding: "16UC1".into(),
        step: 2 * w,
        data: ByteSequence::borrowed(&frame.depth_mm_le),
        ..Image::default()
    };
    let cdr = Bytes::from(encode(&image).unwrap());
    let info = CameraInfo {
        height: h,
        width: w,
        k: [
            intrinsics.fx,
            0.0,
            intrinsics.cx,
            0.0,
            intrinsics.fy,
            intrinsics.cy,
            0.0,
            0.0,
            1.0,
        ],
        ..CameraInfo::default()
    };
    (cbor, cdr, info)
}

fn perceive(perception: &mut Perception, frame: &DepthFrame) -> usize {
    let cloud = OrganizedCloud::from_frame(frame, DepthRange::default()).unwrap();
    perception
        .perceive(&cloud, Orientation::Estimate)
        .objects
        .len()
}

fn bench(c: &mut Criterion) {
    let (cbor, cdr, info) = frames();
    let mut decode = c.benchmark_group("decode 640x480");
    decode.bench_function("cbor DepthFrame", |b| {
        b.iter(|| codec::decode::<DepthFrame>(&cbor).unwrap())
    });
    decode.bench_function("ros2 Image 16UC1 + CameraInfo", |b| {
        b.iter(|| ros2::depth_frame(&cdr, &info).unwrap())
    });
    decode.finish();

    let mut perception = Perception::new(PerceptionParams::default());
    let mut frame_group = c.benchmark_group("frame 640x480 decode + perceive");
    frame_group.sample_size(20);
    frame_group.bench_function("cbor DepthFrame", |b| {
        b.iter(|| {
            perceive(
                &mut perception,
                &codec::decode::<DepthFrame>(&cbor).unwrap(),
            )
        })
    });
    frame_group.bench_function("ros2 Image 16UC1 + CameraInfo", |b| {
        b.iter(|| perceive(&mut perception, &ros2::depth_frame(&cdr, &info).unwrap()))
    });
    frame_group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
