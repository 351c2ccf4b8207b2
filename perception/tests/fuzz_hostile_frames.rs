//! Fuzzing what the perception service does with a frame and a query (issue 19): a rendered
//! table-top frame with its floats (intrinsics, poses, stamp) replaced by hostile values,
//! its size fields or depth bytes changed, perceived in table-top or free-space mode with
//! hostile exclusion and region boxes, gives a scene or an error, never a panic.
//! `MANTIS_FUZZ_CASES` sets the case count (default 64).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

#[path = "support/table_scene.rs"]
mod table_scene;

use interfaces::{BaseBox, Bytes, DepthFrame, codec};
use perception::{Perception, PerceptionParams};
use proptest::prelude::*;
use table_scene::{Solid, TableScene};

fn frame() -> DepthFrame {
    TableScene::dining_table(vec![
        Solid::Box {
            x: 0.75,
            y: 0.2,
            yaw_rad: 0.3,
            length: 0.16,
            width: 0.08,
            height: 0.12,
        },
        Solid::Cylinder {
            x: 0.8,
            y: -0.15,
            radius: 0.04,
            height: 0.15,
        },
    ])
    .render(160, 120, 1)
}

fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e300),
        Just(-1e300),
        Just(0.0),
        Just(-1.0),
        Just(1e-300),
        any::<f64>(),
    ]
}

fn hostile_box() -> impl Strategy<Value = BaseBox> {
    (
        [hostile_f64(), hostile_f64(), hostile_f64()],
        [hostile_f64(), hostile_f64(), hostile_f64()],
    )
        .prop_map(|(min_m, max_m)| BaseBox { min_m, max_m })
}

/// The frame with the `k`-th 8-byte floats (CBOR head 0xfb) of its encoding replaced; a 0xfb
/// inside the depth bytes may be taken for one, which only changes a few depths.
fn with_floats(frame: &DepthFrame, edits: &[(usize, f64)]) -> Option<DepthFrame> {
    let mut bytes = codec::encode(frame).unwrap();
    let offsets: Vec<usize> = (0..bytes.len().saturating_sub(8))
        .filter(|&i| bytes[i] == 0xfb)
        .map(|i| i + 1)
        .collect();
    for &(k, v) in edits {
        let at = *offsets.get(k % offsets.len().max(1))?;
        bytes[at..at + 8].copy_from_slice(&v.to_be_bytes());
    }
    codec::decode(&bytes).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(interfaces::fuzz::cases(64)))]

    #[test]
    fn fuzz_perception_with_hostile_frames_and_queries(
        floats in prop::collection::vec((any::<usize>(), hostile_f64()), 0..5),
        size in prop::option::of((0u32..400, 0u32..400)),
        depth_edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..8),
        cut in prop::option::of(any::<usize>()),
        exclude in prop::collection::vec(hostile_box(), 0..3),
        region in prop::option::of(hostile_box()),
    ) {
        let Some(mut f) = with_floats(&frame(), &floats) else {
            return Ok(());
        };
        if let Some((w, h)) = size {
            f.width = w;
            f.height = h;
        }
        let mut depth = f.depth_mm_le.to_vec();
        for (at, b) in depth_edits {
            let n = depth.len();
            depth[at % n] = b;
        }
        if let Some(cut) = cut {
            let n = depth.len();
            depth.truncate(cut % n);
        }
        f.depth_mm_le = Bytes::from(depth);
        let mut perception = Perception::new(PerceptionParams::default());
        perception.set_excluded(exclude);
        perception.set_region(region);
        let _ = perception.perceive_frame(&f);
    }
}

/// The unmutated frame is perceived, so the fuzzing starts from a frame that reaches every
/// stage.
#[test]
fn the_fuzzed_frame_is_perceived() {
    let mut perception = Perception::new(PerceptionParams::default());
    let (scene, _) = perception.perceive_frame(&frame()).unwrap();
    assert!(
        scene.support.is_some() || !scene.objects.is_empty(),
        "{scene:?}"
    );
}
