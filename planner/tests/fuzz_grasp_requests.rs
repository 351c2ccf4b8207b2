//! Fuzzing the planner service's request handling (`planner::service::answer`, what every
//! query on `mantis/<robot>/planner/grasp` reaches): requests decoded from mutated CBOR, and
//! requests whose geometry numbers are hostile (NaN, infinities, ±1e300, zero), get a plan or
//! an error, never a panic (issue 19). `MANTIS_FUZZ_CASES` sets the case count (default 64).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../tests/support/memory_cap.rs"]
mod memory_cap;

use interfaces::{GraspRequest, PointSet, RobotGeometry, codec};
use planner::service::{PlannerConfig, answer};
use proptest::prelude::*;

/// Top and front of a 6 × 6 × 12 cm box in front of the right arm on a 0.75 m table.
fn small_box() -> Vec<[f32; 3]> {
    let mut pts = Vec::new();
    for i in 0..=8 {
        for j in 0..=8 {
            let (u, v) = (i as f32 / 8.0, j as f32 / 8.0);
            pts.push([0.42 + 0.06 * u, -0.23 + 0.06 * v, 0.87]);
            pts.push([0.42, -0.23 + 0.06 * u, 0.75 + 0.12 * v]);
        }
    }
    pts
}

fn request() -> GraspRequest {
    GraspRequest {
        object: PointSet::from_points(&small_box()),
        obstacles: PointSet::from_points(&[[0.6, 0.1, 0.8], [0.6, 0.12, 0.85]]),
        support_height_m: 0.75,
        geometry: Some(RobotGeometry::cosero()),
        kinds: Vec::new(),
        arms: Vec::new(),
        with_candidates: true,
    }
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

/// Offsets of the 8-byte floats (CBOR head 0xfb) in an encoding.
fn float_offsets(bytes: &[u8]) -> Vec<usize> {
    bytes
        .iter()
        .enumerate()
        .filter(|(i, b)| **b == 0xfb && i + 9 <= bytes.len())
        .map(|(i, _)| i + 1)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(interfaces::fuzz::cases(64)))]

    /// Floats of the request (support height, every geometry field) replaced by hostile ones.
    #[test]
    fn fuzz_planner_requests_with_hostile_numbers(
        edits in prop::collection::vec((any::<usize>(), hostile_f64()), 1..6),
    ) {
        let mut bytes = codec::encode(&request()).unwrap();
        let offsets = float_offsets(&bytes);
        for (k, v) in edits {
            let at = offsets[k % offsets.len()];
            bytes[at..at + 8].copy_from_slice(&v.to_be_bytes());
        }
        if let Ok(req) = codec::decode::<GraspRequest>(&bytes) {
            let _ = answer(&req, &PlannerConfig::default());
        }
    }

    /// Bytes of the request overwritten or cut.
    #[test]
    fn fuzz_planner_requests_with_mutated_bytes(
        edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        cut in prop::option::of(any::<usize>()),
    ) {
        let mut bytes = codec::encode(&request()).unwrap();
        for (at, b) in edits {
            let n = bytes.len();
            bytes[at % n] = b;
        }
        if let Some(cut) = cut {
            let n = bytes.len();
            bytes.truncate(cut % n);
        }
        if let Ok(req) = codec::decode::<GraspRequest>(&bytes) {
            let _ = answer(&req, &PlannerConfig::default());
        }
    }
}

/// The unmutated request plans, so the fuzzing starts from a request that reaches the planner.
#[test]
fn the_fuzzed_request_plans() {
    let plan = answer(&request(), &PlannerConfig::default()).unwrap();
    assert!(plan.candidate_count > 0);
}
