//! The ray-cast renderer against analytic depth: a plane facing the camera at a known
//! distance, and the image column of a box's vertical edge.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use sim::NoiseModel;
use sim::internals::{Draw, render};
use sim::{FLOOR_ID, intrinsics};

/// A wide panel whose front face is at map x = 1.5, filling most of the view of a level camera.
const PANEL: &str = r#"
[[object]]
name = "panel"
shape = { box = { size_m = [0.1, 2.0, 2.0] } }
mass_kg = 50.0
colour = [200, 200, 200]
on = "floor"
placement = { fixed = { x_m = 1.55, y_m = 0.0 } }
"#;

fn level_head(sim: &mut sim::Simulation) {
    let r = sim.head(&interfaces::HeadCommand {
        pan_rad: 0.0,
        tilt_rad: 0.0,
    });
    assert!(r.outcome.is_reached());
}

#[test]
fn plane_at_known_distance_renders_exact_depth() {
    let mut sim = common::sim(PANEL);
    level_head(&mut sim);
    let (size, kinect) = ((640, 480), intrinsics(640, 480, None));
    let r = render(
        &sim.world,
        &NoiseModel::exact(),
        kinect,
        size,
        Draw::numbered(1, 0),
    );
    let cam_x = r.t_map_camera.translation.x as f64;
    let expected_mm = ((1.5 - cam_x) * 1000.0).round() as i32;
    let depth = r.frame.depth_mm();
    let panel_id = (sim.world.body_id("panel").unwrap() + 1) as u16;
    let on_panel: Vec<usize> = (0..depth.len()).filter(|k| r.ids[*k] == panel_id).collect();
    assert!(
        on_panel.len() > 200_000,
        "panel covers most of the image: {}",
        on_panel.len()
    );
    let worst = on_panel
        .iter()
        .map(|k| (i32::from(depth[*k]) - expected_mm).abs())
        .max()
        .unwrap();
    assert!(
        worst <= 1,
        "plane depth off by {worst} mm (expected {expected_mm} mm everywhere)"
    );
}

/// The Kinect's camera and a wider one (848x480, 87°, as a RealSense-class depth camera).
#[test]
fn box_edge_falls_on_the_predicted_column() {
    for (width, height, hfov_deg) in [(640, 480, None), (848, 480, Some(87.0))] {
        box_edge_falls_on_the_predicted_column_of(width, height, hfov_deg);
    }
}

fn box_edge_falls_on_the_predicted_column_of(width: u32, height: u32, hfov_deg: Option<f64>) {
    // A box whose left edge (map +y side) is at y = 0.2, its face at x = 1.5: seen by a level
    // camera, the edge projects to column u = cx - fx * (0.2 - cam_y) / (1.5 - cam_x).
    let text = r#"
[[object]]
name = "block"
shape = { box = { size_m = [0.2, 0.6, 1.8] } }
mass_kg = 20.0
colour = [90, 90, 200]
on = "floor"
placement = { fixed = { x_m = 1.6, y_m = -0.1 } }
"#;
    let mut sim = common::sim(text);
    level_head(&mut sim);
    let camera = intrinsics(width, height, hfov_deg);
    let r = render(
        &sim.world,
        &NoiseModel::exact(),
        camera,
        (width, height),
        Draw::numbered(1, 0),
    );
    let cam = r.t_map_camera.translation;
    let fx = r.frame.intrinsics.fx;
    let cx = r.frame.intrinsics.cx;
    if let Some(hfov_deg) = hfov_deg {
        // The image's edge columns are half the field of view off the axis.
        let half = (cx + 0.5) / fx;
        assert!(((2.0 * half.atan()).to_degrees() - hfov_deg).abs() < 1e-9);
    }
    let (w, v) = (width as usize, height as usize / 2);
    let u_edge = cx - fx * (0.2 - f64::from(cam.y)) / (1.5 - f64::from(cam.x));
    let id = (sim.world.body_id("block").unwrap() + 1) as u16;
    let row = &r.ids[v * w..(v + 1) * w];
    let first = row
        .iter()
        .position(|x| *x == id)
        .expect("the block is in view") as f64;
    assert!(
        (first - u_edge).abs() <= 1.0,
        "edge at column {first}, predicted {u_edge:.2}"
    );
    let depth = r.frame.depth_mm();
    let face_mm = ((1.5 - f64::from(cam.x)) * 1000.0).round() as i32;
    let k = v * w + first as usize + 5;
    assert!(
        (i32::from(depth[k]) - face_mm).abs() <= 1,
        "{} vs {face_mm}",
        depth[k]
    );
}

#[test]
fn floor_and_table_are_where_the_geometry_says() {
    let mut sim = common::sim(common::TABLE);
    let r = sim.head(&interfaces::HeadCommand {
        pan_rad: 0.0,
        tilt_rad: 0.9,
    });
    assert!(r.outcome.is_reached());
    let frame = render(
        &sim.world,
        &NoiseModel::exact(),
        intrinsics(160, 120, None),
        (160, 120),
        Draw::numbered(1, 0),
    );
    let table = (sim.world.body_id("table").unwrap() + 1) as u16;
    let centre = 60 * 160 + 80;
    assert_eq!(frame.ids[centre], table, "the camera looks at the table");
    // Back-project the centre pixel: its point lies on the table top at z = 0.75.
    let z_mm = f64::from(frame.frame.depth_mm()[centre]);
    let cam = frame.t_map_camera;
    let dir = cam.rotation * parry3d::math::Vector::new(0.0, 0.0, 1.0);
    let p = cam.translation + dir * (z_mm as f32 / 1000.0);
    assert!((p.z - 0.75).abs() < 0.002, "point on the top at {p}");
    assert!(frame.ids.contains(&FLOOR_ID) || frame.ids.iter().all(|i| *i != 0));
}
