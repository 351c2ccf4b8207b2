//! Accuracy on ray-cast frames with known ground truth: boxes and cylinders on a table, seen
//! by the simulator's depth camera (`sim::DepthCamera`: quantised disparity with Gaussian
//! noise, missing pixels at grazing angles and in the projector's shadow).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/table_scene.rs"]
mod table_scene;

use perception::{Perception, PerceptionParams, SegmentedObject};
use table_scene::{Solid, TableScene};

fn scene(seed: u64) -> TableScene {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut jitter = |v: f64| v + rng.random_range(-0.02..0.02);
    TableScene::dining_table(vec![
        Solid::Box {
            x: jitter(0.75),
            y: jitter(0.25),
            yaw_rad: 0.4,
            length: 0.16,
            width: 0.08,
            height: 0.12,
        },
        Solid::Cylinder {
            x: jitter(0.70),
            y: jitter(-0.05),
            radius: 0.04,
            height: 0.15,
        },
        Solid::Box {
            x: jitter(0.95),
            y: jitter(-0.30),
            yaw_rad: -0.9,
            length: 0.20,
            width: 0.06,
            height: 0.06,
        },
        Solid::Cylinder {
            x: jitter(1.00),
            y: jitter(0.10),
            radius: 0.035,
            height: 0.20,
        },
    ])
}

/// Errors of one frame: plane height, and per object centre and extents (worst of the three).
struct Errors {
    plane_m: f64,
    centre_m: Vec<f64>,
    extents_m: Vec<f64>,
}

fn nearest(objects: &[SegmentedObject], centre: [f64; 3]) -> &SegmentedObject {
    let d =
        |o: &SegmentedObject| (o.box_center_m[0] - centre[0]).hypot(o.box_center_m[1] - centre[1]);
    objects.iter().min_by(|a, b| d(a).total_cmp(&d(b))).unwrap()
}

fn measure(width: u32, height: u32, seed: u64) -> Errors {
    let truth = scene(seed);
    let frame = truth.render(width, height, seed);
    let (scene, _) = Perception::new(PerceptionParams::default())
        .perceive_frame(&frame)
        .unwrap();
    assert_eq!(
        scene.objects.len(),
        truth.solids.len(),
        "{width}x{height} seed {seed}: {:?}",
        scene.note
    );
    let plane = scene.support.as_ref().unwrap();
    let mut errors = Errors {
        plane_m: (plane.fit.offset_m - truth.table_m).abs(),
        centre_m: vec![],
        extents_m: vec![],
    };
    for solid in &truth.solids {
        let centre = solid.centre(truth.table_m);
        let o = nearest(&scene.objects, centre);
        let c = o.box_center_m;
        errors.centre_m.push(
            ((c[0] - centre[0]).powi(2) + (c[1] - centre[1]).powi(2) + (c[2] - centre[2]).powi(2))
                .sqrt(),
        );
        let e = solid.extents();
        let got = [
            o.extents_m[0].max(o.extents_m[1]),
            o.extents_m[0].min(o.extents_m[1]),
            o.extents_m[2],
        ];
        errors
            .extents_m
            .push((0..3).map(|k| (got[k] - e[k]).abs()).fold(0.0, f64::max));
    }
    errors
}

fn check(width: u32, height: u32) {
    for seed in 1..=3 {
        let e = measure(width, height, seed);
        eprintln!(
            "{width}x{height} seed {seed}: plane {:.4} m, centre {:.4?} m, extents {:.4?} m",
            e.plane_m, e.centre_m, e.extents_m
        );
        assert!(e.plane_m < 0.005, "plane height error {}", e.plane_m);
        for (k, (c, x)) in e.centre_m.iter().zip(&e.extents_m).enumerate() {
            assert!(
                *c < 0.01,
                "{width}x{height} seed {seed} object {k}: centre error {c}"
            );
            assert!(
                *x < 0.015,
                "{width}x{height} seed {seed} object {k}: extents error {x}"
            );
        }
    }
}

#[test]
fn boxes_and_cylinders_at_640x480() {
    check(640, 480);
}

#[test]
fn boxes_and_cylinders_at_160x120() {
    check(160, 120);
}
