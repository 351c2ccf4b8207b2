//! Depth noise against the Kinect model: the spread of a flat wall's depth grows with z² as
//! the disparity model predicts, grazing surfaces and range limits give no depth, object edges
//! lose depth, and the same seed gives the same frame.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use sim::NoiseModel;
use sim::internals::{Draw, cast_image, render, t_base_camera_of};
use sim::intrinsics;

fn panel_at(face_x: f64) -> sim::Simulation {
    let text = format!(
        r#"
[[object]]
name = "panel"
shape = {{ box = {{ size_m = [0.1, 2.0, 2.0] }} }}
mass_kg = 50.0
colour = [200, 200, 200]
on = "floor"
placement = {{ fixed = {{ x_m = {}, y_m = 0.0 }} }}
"#,
        face_x + 0.05
    );
    let mut sim = common::sim(&text);
    assert!(
        sim.head(&interfaces::HeadCommand {
            pan_rad: 0.0,
            tilt_rad: 0.0
        })
        .outcome
        .is_reached()
    );
    sim
}

/// Mean and standard deviation of the panel's depth (metres) in the central 100x100 pixels.
fn central_stats(sim: &sim::Simulation, seed: u64) -> (f64, f64, usize) {
    let r = kinect_frame(sim, &NoiseModel::default(), (640, 480), (seed, 0));
    let d = r.frame.depth_mm();
    let vals: Vec<f64> = (190..290)
        .flat_map(|v| (270..370).map(move |u| v * 640 + u))
        .filter(|k| d[*k] > 0)
        .map(|k| f64::from(d[k]) / 1000.0)
        .collect();
    let n = vals.len() as f64;
    let mean = vals.iter().sum::<f64>() / n;
    let var = vals.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt(), vals.len())
}

/// The Kinect camera's frame of `sim` at `size` through `noise`, for `(seed, sequence)`.
fn kinect_frame(
    sim: &sim::Simulation,
    noise: &NoiseModel,
    (width, height): (u32, u32),
    (seed, sequence): (u64, u64),
) -> sim::Rendered {
    render(
        &sim.world,
        noise,
        intrinsics(width, height, None),
        (width, height),
        Draw::numbered(seed, sequence),
    )
}

#[test]
fn depth_spread_grows_with_the_square_of_distance_as_modelled() {
    let model = NoiseModel::default();
    let mut sigmas = Vec::new();
    for face_x in [1.2, 2.4] {
        let sim = panel_at(face_x);
        let cam_x = f64::from(
            (sim.world.t_map_base() * t_base_camera_of(&sim.world))
                .translation
                .x,
        );
        let z = face_x - cam_x;
        let (mean, sigma, n) = central_stats(&sim, 5);
        assert!(n > 9_000, "few valid pixels: {n}");
        // Mean stays within a quarter of a quantisation step of the truth.
        assert!((mean - z).abs() < 0.01 * z, "mean {mean} at z {z}");
        // The measured spread includes mm rounding (σ = 1/√12 mm) on top of the model.
        let predicted =
            (f64::from(model.depth_sigma_m(z as f32)).powi(2) + (0.001f64.powi(2) / 12.0)).sqrt();
        let ratio = sigma / predicted;
        eprintln!(
            "z {z:.3} m: mean {mean:.4} m, σ {:.2} mm, model {:.2} mm",
            sigma * 1000.0,
            predicted * 1000.0
        );
        assert!(
            (0.8..1.25).contains(&ratio),
            "σ {sigma:.5} m at z {z:.2} m, model {predicted:.5} m"
        );
        sigmas.push(sigma);
    }
    let growth = sigmas[1] / sigmas[0];
    assert!(
        (3.0..5.2).contains(&growth),
        "doubling the distance multiplied σ by {growth:.2}, expected about 4"
    );
}

#[test]
fn same_seed_same_frame_and_other_seed_other_noise() {
    let sim = panel_at(1.5);
    let a = kinect_frame(&sim, &NoiseModel::default(), (160, 120), (9, 3))
        .frame
        .depth_mm();
    let b = kinect_frame(&sim, &NoiseModel::default(), (160, 120), (9, 3))
        .frame
        .depth_mm();
    let c = kinect_frame(&sim, &NoiseModel::default(), (160, 120), (10, 3))
        .frame
        .depth_mm();
    assert_eq!(a, b);
    assert_ne!(a, c);
}

/// A watcher of the stream (a recorder, a monitor) makes the simulation render streamed frames
/// between the ones a task triggers, as many as the wall clock allows: the triggered frames
/// are the same with or without them, so recording a run does not change it.
#[test]
fn streamed_frames_leave_the_triggered_frames_noise_alone() {
    let triggered = |streamed_between: usize| {
        let mut sim = panel_at(1.5);
        let mut frames = Vec::new();
        for _ in 0..3 {
            for _ in 0..streamed_between {
                sim.frame();
            }
            frames.push(sim.render(160, 120).frame);
        }
        frames
    };
    let (alone, watched) = (triggered(0), triggered(2));
    for (k, (a, w)) in alone.iter().zip(&watched).enumerate() {
        assert_eq!(a.depth_mm(), w.depth_mm(), "triggered frame {k}");
    }
    assert_ne!(
        alone[0].depth_mm(),
        alone[1].depth_mm(),
        "each triggered frame has its own noise"
    );
    // Sequence numbers count every frame, streamed ones too.
    let sequences: Vec<u64> = watched.iter().map(|f| f.sequence).collect();
    assert_eq!(sequences, [2, 5, 8]);
}

#[test]
fn grazing_floor_and_far_range_give_no_depth() {
    // A level camera sees the floor at grazing angles near the horizon and beyond 4 m.
    let mut sim = common::sim("");
    assert!(
        sim.head(&interfaces::HeadCommand {
            pan_rad: 0.0,
            tilt_rad: 0.0
        })
        .outcome
        .is_reached()
    );
    let t = sim.world.t_map_base() * t_base_camera_of(&sim.world);
    let i = interfaces::Intrinsics::kinect(160, 120);
    let img = cast_image(
        &sim.world,
        &t,
        [i.fx as f32, i.fy as f32, i.cx as f32, i.cy as f32],
        160,
        120,
    );
    let depth = NoiseModel::default().apply(&img, i.fx as f32, 1, 0);
    let mut checked = 0;
    for (k, z) in img.depth_m.iter().enumerate() {
        if z.is_finite() && (*z > 4.0 || img.cos_incidence[k] < 80f32.to_radians().cos()) {
            assert_eq!(
                depth[k], 0,
                "pixel {k} at {z} m, cos {}",
                img.cos_incidence[k]
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn object_edges_lose_depth() {
    let text = format!(
        "{}{}",
        common::TABLE,
        r#"
[[object]]
name = "box"
shape = { box = { size_m = [0.1, 0.1, 0.2] } }
mass_kg = 0.3
colour = [10, 200, 10]
on = "table"
placement = { fixed = { x_m = 0.7, y_m = 0.0 } }
"#
    );
    let mut sim = common::sim(&text);
    assert!(
        sim.head(&interfaces::HeadCommand {
            pan_rad: 0.0,
            tilt_rad: 0.7
        })
        .outcome
        .is_reached()
    );
    let r = kinect_frame(&sim, &NoiseModel::default(), (640, 480), (2, 0));
    let exact = kinect_frame(&sim, &NoiseModel::exact(), (640, 480), (2, 0));
    let d = r.frame.depth_mm();
    let id = (sim.world.body_id("box").unwrap() + 1) as u16;
    // Pixels of the table right next to the box (its shadow band) are mostly missing.
    let (mut band, mut missing) = (0, 0);
    for v in 1..479 {
        for u in 1..639 {
            let k = v * 640 + u;
            if r.ids[k] != id
                && (r.ids[k - 1] == id || r.ids[k + 1] == id)
                && exact.frame.depth_mm()[k] > 0
            {
                band += 1;
                missing += usize::from(d[k] == 0);
            }
        }
    }
    assert!(band > 100, "{band}");
    let frac = missing as f64 / band as f64;
    assert!(frac > 0.3, "only {frac:.2} of edge pixels lost depth");
}
