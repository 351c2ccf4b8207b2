//! The depth camera and the world's ray casts see a mesh's convex parts where they are.
//!
//! Regression: parry's GJK ray cast against a `ConvexPolyhedron`, in `f32` from a camera
//! 0.8 m away, reported hits off the cup's centimetre-sized parts, the worst 3.8 cm in front
//! of them. Seen from where the robot stands after aligning with the cup of
//! `scenarios/grasp_robustness.toml` (seed 1, trial 38, the cup turned 70°), a streak of
//! about 3 × 1 cm of depth points stood 3–4 cm in front of the cup's near wall, stretched its
//! perceived box to 0.12 m and made the side grasp close short of the cup's widest part.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;

use parry3d::math::Vector;
use parry3d::query::Ray;
use sim::DepthCamera;

/// The cup of `scenarios/meshes/cup.obj` on the table at (0.6, −0.2), turned `yaw_deg`.
fn cup_scene(yaw_deg: f64) -> sim::Simulation {
    let cup = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/meshes/cup.obj");
    common::with_table(&format!(
        "[[object]]\nname = \"cup\"\nshape = {{ mesh = {{ file = {:?} }} }}\nmass_kg = 0.3\n\
         colour = [210, 30, 30]\non = \"table\"\n\
         placement = {{ fixed = {{ x_m = 0.6, y_m = -0.2, yaw_deg = {yaw_deg} }} }}\n",
        cup.display().to_string()
    ))
}

#[test]
fn every_depth_point_of_a_mesh_cup_lies_on_the_cup() {
    for yaw_deg in [0.0, 30.0, 70.0, 90.0] {
        let sim = cup_scene(yaw_deg);
        let id = sim.world.body_id("cup").unwrap();
        let aabb = sim.world.bodies[id].aabb();
        // The head camera's offset from the cup in trial 38 after aligning.
        let camera = [0.185, -0.092, 1.396];
        let cam = DepthCamera::looking_at(camera, [0.6, -0.2, 0.80], (640, 480))
            .unwrap()
            .exact();
        let r = cam.render(&sim.world, 1);
        let depth = r.frame.depth_mm();
        let i = cam.intrinsics;
        let (mut seen, mut outside, mut worst_m) = (0, 0, 0.0_f32);
        let mut cast_off = 0;
        for (k, &tag) in r.ids.iter().enumerate() {
            if usize::from(tag) != id + 1 || depth[k] == 0 {
                continue;
            }
            seen += 1;
            let (u, v) = ((k % 640) as f64, (k / 640) as f64);
            let z = f64::from(depth[k]) / 1000.0;
            let ray_cam = Vector::new(((u - i.cx) / i.fx) as f32, ((v - i.cy) / i.fy) as f32, 1.0);
            let p = r.t_map_camera * (ray_cam * z as f32);
            // Millimetre depth: half a millimetre along the ray, and a margin.
            let off = (aabb.mins - p)
                .max(p - aabb.maxs)
                .max(Vector::ZERO)
                .length();
            if off > 0.002 {
                outside += 1;
                worst_m = worst_m.max(off);
            }
            // The world's ray cast (IR sensors, supports) agrees with the picture.
            let dir = r.t_map_camera.rotation * ray_cam.normalize();
            let ray = Ray::new(r.t_map_camera.translation, dir);
            match sim.world.cast_ray(&ray, 3.0, None) {
                Some((t, Some(b))) if b == id => {
                    let q = ray.point_at(t);
                    if (aabb.mins - q)
                        .max(q - aabb.maxs)
                        .max(Vector::ZERO)
                        .length()
                        > 0.001
                    {
                        cast_off += 1;
                    }
                }
                _ => cast_off += 1,
            }
        }
        assert!(seen > 2000, "yaw {yaw_deg}°: {seen} cup pixels");
        assert_eq!(
            outside,
            0,
            "yaw {yaw_deg}°: {outside} of {seen} cup pixels off the cup's box, the worst by {:.1} mm",
            worst_m * 1000.0
        );
        assert_eq!(
            cast_off, 0,
            "yaw {yaw_deg}°: {cast_off} of {seen} world ray casts do not hit the cup's box"
        );
    }
}
