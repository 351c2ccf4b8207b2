//! Objects whose shape is a triangle mesh from a Wavefront OBJ file: a mesh box is the
//! primitive box to the depth camera and to a grasp, a bad or missing mesh file is an error
//! naming the file, its line and the scenario's field, and the convex decomposition keeps a
//! non-convex shape non-convex (a ray through the cup's handle passes).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use interfaces::Arm;
use parry3d::math::Vector;
use parry3d::query::Ray;
use sim::{DepthCamera, Scenario, ScenarioError, Simulation};

/// A fresh directory for this test's files.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mantis-mesh-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository's meshes.
fn meshes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/meshes")
}

/// An OBJ box of `size` centred anywhere (the loader recentres it), its faces as quads.
fn box_obj(size: [f64; 3], offset: [f64; 3]) -> String {
    let mut s = String::from("# a box\no box\n");
    for i in 0..8 {
        let c = |k: usize| offset[k] + if i >> k & 1 == 1 { size[k] } else { 0.0 };
        s.push_str(&format!("v {} {} {}\n", c(0), c(1), c(2)));
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        s.push_str(&format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]));
    }
    s
}

/// One object `thing` of `shape` on the table at (0.6, −0.2).
fn thing(shape: &str, yaw_deg: f64) -> String {
    format!(
        "[[object]]\nname = \"thing\"\nshape = {shape}\nmass_kg = 0.2\ncolour = [200, 100, 0]\n\
         on = \"table\"\nplacement = {{ fixed = {{ x_m = 0.6, y_m = -0.2, yaw_deg = {yaw_deg} }} }}\n"
    )
}

fn mesh_shape(path: &Path, scale: f64) -> String {
    format!(
        "{{ mesh = {{ file = {:?}, scale = {scale} }} }}",
        path.display().to_string()
    )
}

#[test]
fn a_mesh_box_is_the_primitive_box_to_the_camera_and_to_a_grasp() {
    let dir = temp_dir("box");
    let size = [0.06, 0.08, 0.1];
    // In millimetres and off the origin: scaled and recentred on loading.
    let path = dir.join("box.obj");
    std::fs::write(
        &path,
        box_obj(size.map(|v| v * 1000.0), [250.0, -40.0, 7.0]),
    )
    .unwrap();
    let primitive = thing(
        &format!(
            "{{ box = {{ size_m = [{}, {}, {}] }} }}",
            size[0], size[1], size[2]
        ),
        30.0,
    );
    let mesh = thing(&mesh_shape(&path, 0.001), 30.0);
    let camera = DepthCamera::looking_at([0.0, 0.1, 1.45], [0.6, -0.2, 0.8], (320, 240))
        .unwrap()
        .exact();
    let render = |scene: &str| {
        let sim = common::with_table(scene);
        let id = sim.world.body_id("thing").unwrap();
        let r = camera.render(&sim.world, 1);
        let seen: Vec<bool> = r.ids.iter().map(|&i| i == id as u16).collect();
        (r.frame.depth_mm(), seen)
    };
    let (depth_a, seen_a) = render(&primitive);
    let (depth_b, seen_b) = render(&mesh);
    let pixels = seen_a.iter().filter(|s| **s).count();
    assert!(pixels > 500, "the box fills {pixels} pixels");
    let differ = seen_a.iter().zip(&seen_b).filter(|(a, b)| a != b).count();
    assert!(
        differ * 100 <= pixels,
        "{differ} of {pixels} pixels see one box and not the other"
    );
    let worst = depth_a
        .iter()
        .zip(&depth_b)
        .zip(seen_a.iter().zip(&seen_b))
        .filter(|(_, (a, b))| **a && **b)
        .map(|((a, b), _)| a.abs_diff(*b))
        .max()
        .unwrap();
    assert!(worst <= 1, "depth differs by up to {worst} mm");

    // The same side grasp holds both, at the same width, and both lift.
    let grasp = |scene: &str| {
        let mut sim = common::with_table(scene);
        let (approach, closed) = common::side_grasp(&mut sim, Arm::Right, 0.6, -0.2, 0.75);
        assert!(approach.outcome.is_reached(), "{}", approach.outcome);
        let up = common::arm_to(
            &mut sim,
            Arm::Right,
            common::level(0.6, -0.2, 0.95, 0.0),
            vec![],
        );
        (
            closed.state.right.holding,
            closed.state.right.gripper_width_m,
            up.state.right.holding,
        )
    };
    // Turned 90°, the fingers close across the box's 6 cm side, on its 8 cm × 10 cm faces.
    let (a, b) = (
        grasp(&thing(&primitive_box(size), 90.0)),
        grasp(&thing(&mesh_shape(&path, 0.001), 90.0)),
    );
    assert!(a.0 && a.2, "the primitive box is held and lifted: {a:?}");
    assert!(b.0 && b.2, "the mesh box is held and lifted: {b:?}");
    assert!((a.1 - b.1).abs() < 5e-4, "widths {} and {}", a.1, b.1);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn primitive_box(size: [f64; 3]) -> String {
    format!(
        "{{ box = {{ size_m = [{}, {}, {}] }} }}",
        size[0], size[1], size[2]
    )
}

/// Loads `scene` after the common header; the error's text.
fn load_error(scene: &str) -> String {
    let text = format!("{}{}{scene}", common::HEADER, common::TABLE);
    match Scenario::parse(&text) {
        Ok(_) => panic!("loaded:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_bad_or_missing_mesh_file_is_an_error_naming_the_file_the_line_and_the_field() {
    let dir = temp_dir("bad");
    let field = "`object[thing].shape.mesh.file`";
    // The object's `shape` is on this line of the scenario text.
    let line = format!("{}{}{}", common::HEADER, common::TABLE, thing("{}", 0.0))
        .lines()
        .position(|l| l.starts_with("shape = "))
        .unwrap()
        + 1;

    let missing = dir.join("missing.obj");
    let e = load_error(&thing(&mesh_shape(&missing, 1.0), 0.0));
    assert!(
        e.contains(&format!("<string>:{line}: {field}"))
            && e.contains("missing.obj")
            && e.contains("No such file"),
        "{e}"
    );

    let cases = [
        (
            "v 0 0 0\nv 1 0 0\nv 0 zero 1\nf 1 2 3\n",
            "bad.obj:3: vertex 3: coordinate `zero` is not a finite number",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 9\no next\n",
            "bad.obj:6: face vertex `9`: the file has 4 vertices before this line",
        ),
        (
            "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\no three\nf 1 2 3\n",
            "bad.obj:5: part `three` (from this line): 3 distinct vertices",
        ),
        (
            "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\nf 1 3 2\nf 2 3 4\n",
            "expected 0.005 to 1 m along each axis",
        ),
    ];
    for (text, expected) in cases {
        let path = dir.join("bad.obj");
        std::fs::write(&path, text).unwrap();
        let e = load_error(&thing(&mesh_shape(&path, 1.0), 0.0));
        assert!(
            e.contains(expected) && e.contains(field) && e.contains(&format!(":{line}:")),
            "{text:?}: {e}"
        );
    }
    // A box drawn in millimetres is 60 m across at scale 1: the error says what to set.
    let mm = dir.join("mm.obj");
    std::fs::write(&mm, box_obj([60.0, 80.0, 100.0], [0.0; 3])).unwrap();
    let e = load_error(&thing(&mesh_shape(&mm, 1.0), 0.0));
    assert!(e.contains("scale = 0.001"), "{e}");
    // The scenario's own checks: the extension, the scale, no mesh inside a compound.
    let e = load_error(&thing("{ mesh = { file = \"box.stl\" } }", 0.0));
    assert!(
        e.contains("shape.mesh.file") && e.contains("Wavefront OBJ"),
        "{e}"
    );
    let e = load_error(&thing(&mesh_shape(&mm, 0.0), 0.0));
    assert!(e.contains("shape.mesh.scale"), "{e}");
    let nested = format!(
        "{{ compound = {{ parts = [{{ shape = {}, at_m = [0, 0, 0] }}] }} }}",
        mesh_shape(&mm, 0.001)
    );
    let e = load_error(&thing(&nested, 0.0));
    assert!(e.contains("a mesh") && e.contains("parts[0].shape"), "{e}");
    // A directory is not a mesh file.
    let e = load_error(&thing(&mesh_shape(&dir.join("sub.obj"), 1.0), 0.0));
    assert!(e.contains("sub.obj"), "{e}");
    std::fs::create_dir_all(dir.join("sub.obj")).unwrap();
    let e = load_error(&thing(&mesh_shape(&dir.join("sub.obj"), 1.0), 0.0));
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The nearest hit of a map-frame ray on any part of `body`, metres along the ray.
fn ray_hit(sim: &Simulation, body: &str, origin: Vector, dir: Vector) -> Option<f32> {
    let b = &sim.world.bodies[sim.world.body_id(body).unwrap()];
    b.parts
        .iter()
        .filter_map(|p| {
            p.shape
                .cast_ray(&b.part_pose(p), &Ray::new(origin, dir), 1.0, true)
        })
        .reduce(f32::min)
}

#[test]
fn the_cups_handle_is_a_loop_a_ray_passes_through() {
    let cup = meshes_dir().join("cup.obj");
    let sim = common::with_table(&thing(&mesh_shape(&cup, 1.0), 0.0));
    let body = &sim.world.bodies[sim.world.body_id("thing").unwrap()];
    assert!(body.parts.len() > 4, "{} convex parts", body.parts.len());
    // The mesh is recentred on its bounding box: x from −0.04 (the far wall) to 0.0685 (the
    // handle's outside), z from 0 to 0.095 above the table. The cup's axis is 0.01425 m
    // behind the object's origin, the handle's hole 0.04–0.0595 m in front of the axis and
    // 0.0345–0.0655 m above the table.
    let origin = body.pose.translation;
    let axis_x = origin.x - 0.01425;
    let table = 0.75;
    let across = |x: f32, z: f32| {
        ray_hit(
            &sim,
            "thing",
            Vector::new(x, origin.y - 0.3, z),
            Vector::new(0.0, 1.0, 0.0),
        )
    };
    // Through the middle of the hole: nothing.
    assert_eq!(across(axis_x + 0.05, table + 0.05), None);
    // Through the handle's outer bar, its top bar and the cup's body: hits.
    for (dx, z) in [(0.064, 0.05), (0.05, 0.068), (0.0, 0.05)] {
        let hit = across(axis_x + dx, table + z);
        assert!(hit.is_some(), "a ray at dx {dx}, z {z} misses the cup");
    }
    // And the camera sees the table through the hole.
    let camera = DepthCamera::looking_at(
        [
            f64::from(axis_x + 0.05),
            f64::from(origin.y) - 0.6,
            table as f64 + 0.05,
        ],
        [
            f64::from(axis_x + 0.05),
            f64::from(origin.y),
            table as f64 + 0.05,
        ],
        (64, 48),
    )
    .unwrap()
    .exact();
    let r = camera.render(&sim.world, 1);
    let centre = (24 * 64 + 32) as usize;
    let cup_id = sim.world.body_id("thing").unwrap() as u16;
    assert_ne!(
        r.ids[centre], cup_id,
        "the camera's centre ray hits the cup"
    );
    assert!(r.ids.contains(&cup_id), "the camera sees no cup");
}

#[test]
fn the_bowl_is_hollow_inside_its_rim() {
    let bowl = meshes_dir().join("bowl.obj");
    let sim = common::with_table(&thing(&mesh_shape(&bowl, 1.0), 0.0));
    let origin = sim.world.bodies[sim.world.body_id("thing").unwrap()]
        .pose
        .translation;
    let down = |dx: f32| {
        let from = Vector::new(origin.x + dx, origin.y, 0.9);
        ray_hit(&sim, "thing", from, Vector::new(0.0, 0.0, -1.0)).map(|t| 0.9 - t - 0.75)
    };
    // The inner bottom is 5 mm above the table and the rim's top 56 mm. The decomposition's
    // parts (committed in the file) bridge the inner corner between the bottom and the wall:
    // 2–3.5 cm from the axis the cavity is filled up to 3.7 cm above the table, still 1.9 cm
    // below the rim.
    for dx in [0.0, 0.01] {
        let bottom = down(dx).unwrap();
        assert!((bottom - 0.005).abs() < 0.002, "inner bottom at {bottom}");
    }
    for dx in [0.02, 0.025, 0.03, 0.035, -0.02, -0.035] {
        let inside = down(dx).unwrap();
        assert!(
            inside < 0.038,
            "{dx} m from the axis the cavity is filled up to {inside}"
        );
    }
    let rim = down(0.05).unwrap();
    assert!((rim - 0.056).abs() < 0.002, "rim at {rim}");
}

#[test]
fn the_repositorys_meshes_load_with_their_committed_parts() {
    // The parts are in the files (decomposed offline), so every platform loads these counts.
    for (name, parts) in [("cup", 20), ("banana", 22), ("bowl", 30)] {
        let path = meshes_dir().join(format!("{name}.obj"));
        let text = format!(
            "{}{}{}",
            common::HEADER,
            common::TABLE,
            thing(&mesh_shape(&path, 1.0), 0.0)
        );
        let scenario = match Scenario::parse(&text) {
            Ok(s) => s,
            Err(ScenarioError::Mesh { error, .. }) => panic!("{name}: {error}"),
            Err(e) => panic!("{name}: {e}"),
        };
        let mesh = scenario.meshes.get("thing").unwrap();
        assert_eq!(mesh.parts.len(), parts, "{name}: convex parts");
        assert_eq!(mesh.part_points_m.len(), parts, "{name}: named parts");
        Simulation::new(&scenario, 1).unwrap();
    }
}

/// A tetrahedron's four vertices and faces as an OBJ object named `name`, its vertices
/// numbered from `first`.
fn tetra(name: &str, first: usize, at: f64) -> String {
    let mut s = format!("o {name}\n");
    for v in [
        [0.0, 0.0, 0.0],
        [0.02, 0.0, 0.0],
        [0.0, 0.02, 0.0],
        [0.0, 0.0, 0.02],
    ] {
        s.push_str(&format!("v {} {} {}\n", v[0] + at, v[1], v[2]));
    }
    for f in [[1, 3, 2], [1, 2, 4], [1, 4, 3], [2, 3, 4]] {
        s.push_str(&format!(
            "f {} {} {}\n",
            f[0] + first - 1,
            f[1] + first - 1,
            f[2] + first - 1
        ));
    }
    s
}

#[test]
fn hostile_mesh_files_are_refused_with_a_clear_error_and_never_panic() {
    let dir = temp_dir("hostile");
    let big = 0.5;
    let repeated = {
        // After a solid part, 20,000 copies of one large triangle: three distinct
        // vertices, no solid.
        let mut s = tetra("solid", 1, 0.0);
        s.push_str(&format!("o flat\nv 0 0 0\nv {big} 0 0\nv 0 {big} 0\n"));
        s.push_str(&"f 5 6 7\n".repeat(20_000));
        s
    };
    let coplanar = {
        // After a solid part, a flat grid of 81 quads.
        let mut s = tetra("solid", 1, 0.0);
        s.push_str("o sheet\n");
        for i in 0..10 {
            for j in 0..10 {
                s.push_str(&format!(
                    "v {} {} 0.01\n",
                    f64::from(i) * 0.01,
                    f64::from(j) * 0.01
                ));
            }
        }
        for i in 0..9 {
            for j in 0..9 {
                let k = 5 + i * 10 + j;
                s.push_str(&format!("f {} {} {} {}\n", k, k + 10, k + 11, k + 1));
            }
        }
        s
    };
    // After a solid quadrilateral pyramid, a part whose vertices are on one line.
    let degenerate = "v 0 0 0\nv 0.02 0 0\nv 0 0.02 0.02\nv 0 0 0.02\nf 1 2 3 4\no line\n\
                      v 0 0 0\nv 0.01 0 0\nv 0.02 0 0\nv 0.03 0 0\nf 5 6 7\nf 6 7 8\n"
        .to_owned();
    let too_many_vertices = "v 0 0 0\n".repeat(sim::MAX_MESH_VERTICES + 1);
    let too_many_parts: String = (0..=sim::MAX_CONVEX_PARTS)
        .map(|k| {
            tetra(
                &format!("p{k}"),
                4 * k + 1,
                0.03 * k as f64 / sim::MAX_CONVEX_PARTS as f64,
            )
        })
        .collect();
    // Points on a sphere of 5 cm: every one a corner of their hull.
    let sphere = |n: usize| -> String {
        (0..n)
            .map(|k| {
                let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
                let (r, turn) = ((1.0 - z * z).sqrt(), k as f64 * 2.399_963);
                format!(
                    "v {} {} {}\n",
                    0.05 * r * turn.cos(),
                    0.05 * r * turn.sin(),
                    0.05 * z
                )
            })
            .collect()
    };
    let every = |n: usize| -> String {
        let corners: Vec<String> = (1..=n).map(|i| i.to_string()).collect();
        format!("f {}\n", corners.join(" "))
    };
    // Two parts, each of all 12,000 vertices of the file.
    let shared = format!(
        "{}o a\n{}o b\n{}",
        sphere(12_000),
        every(12_000),
        every(12_000)
    );
    let shared_expected = format!(
        "the parts use 24000 vertices in all (a vertex shared by two parts counts twice); at most {}",
        sim::MAX_MESH_VERTICES
    );
    // One part whose hull has more corners than all parts may have.
    let round = format!("{}o ball\n{}", sphere(5_000), every(5_000));
    let round_expected = format!("corners in all; at most {}", sim::MAX_HULL_POINTS);
    let vertices_expected = format!(
        ":{}: more than {} vertices",
        sim::MAX_MESH_VERTICES + 1,
        sim::MAX_MESH_VERTICES
    );
    let parts_expected = format!("more than {} parts", sim::MAX_CONVEX_PARTS);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "repeated",
            repeated,
            ":10: part `flat` (from this line): 3 distinct vertices",
        ),
        (
            "coplanar",
            coplanar,
            "part `sheet` (from this line): its vertices lie in one plane",
        ),
        (
            "degenerate",
            degenerate,
            "part `line` (from this line): its vertices lie in one plane",
        ),
        (
            "nan",
            "v 0 0 0\nv 0.1 0 0\nv 0 NaN 0\nv 0 0 0.1\nf 1 2 3\n".to_owned(),
            ":3: vertex 3: coordinate `NaN` is not a finite number",
        ),
        (
            "inf",
            "v 0 0 0\nv 1e39 0 0\n".to_owned(),
            ":2: vertex 2: coordinate `1e39` is not a finite number",
        ),
        ("vertices", too_many_vertices, &vertices_expected),
        ("shared", shared, &shared_expected),
        ("round", round, &round_expected),
        ("parts", too_many_parts, &parts_expected),
        (
            "three",
            format!(
                "{}o few\nv 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nf 5 6 7\n",
                tetra("ok", 1, 0.0)
            ),
            ":10: part `few` (from this line): 3 distinct vertices",
        ),
        (
            "negative",
            format!("{}f 1/-9 2/-9 -9\n", tetra("ok", 1, 0.0)),
            ":10: face vertex `-9`: the file has 4 vertices before this line",
        ),
        (
            "zero",
            format!("{}f 0 1 2\n", tetra("ok", 1, 0.0)),
            ":10: face vertex `0`",
        ),
        (
            "short face",
            format!("{}f 1 2\n", tetra("ok", 1, 0.0)),
            ":10: a face with 2 vertices",
        ),
        ("no faces", "v 0 0 0\nv 1 0 0\n".to_owned(), "no faces"),
        ("binary", "v 0 0 0\n\u{0}\u{ff}".to_owned(), "no faces"),
    ];
    for (what, text, expected) in &cases {
        let path = dir.join(format!("{}.obj", what.replace(' ', "_")));
        std::fs::write(&path, text).unwrap();
        let e = load_error(&thing(&mesh_shape(&path, 1.0), 0.0));
        assert!(
            e.contains(expected) && e.contains("object[thing].shape.mesh.file"),
            "{what}: {e}"
        );
    }
    // Invalid UTF-8 names its line.
    let path = dir.join("latin1.obj");
    std::fs::write(&path, b"# ok\nv 0 0 0 # caf\xe9\n").unwrap();
    let e = load_error(&thing(&mesh_shape(&path, 1.0), 0.0));
    assert!(e.contains("latin1.obj:2: not UTF-8 text"), "{e}");
    // A file over the size limit is refused before it is read; a sparse file costs no disk.
    let path = dir.join("huge.obj");
    std::fs::File::create(&path)
        .unwrap()
        .set_len(sim::MAX_MESH_FILE_BYTES + 1)
        .unwrap();
    let e = load_error(&thing(&mesh_shape(&path, 1.0), 0.0));
    assert!(e.contains("bytes; a mesh file may have at most"), "{e}");
    // A special file that claims no size is read no further than the limit.
    #[cfg(unix)]
    {
        let link = dir.join("zero.obj");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let e = load_error(&thing(&mesh_shape(&link, 1.0), 0.0));
        assert!(e.contains("not a regular file"), "{e}");
    }
    // Texture and normal indices (even out-of-range ones) are ignored, and a part's
    // polygons may repeat vertices: a valid tetrahedron with `i/t/n` faces loads.
    let mut text = String::from("v 0 0 0\nv 0.02 0 0\nv 0 0.02 0\nv 0 0 0.02\nvt 0 0\nvn 0 0 1\n");
    text.push_str("f 1/-9/-9 3/-9/-9 2/-9/-9\nf 1//-9 2//-9 4//-9\nf -4/1 -1/1 -2/1\nf 2 3 4 4\n");
    let path = dir.join("indices.obj");
    std::fs::write(&path, text).unwrap();
    let scene = format!(
        "{}{}{}",
        common::HEADER,
        common::TABLE,
        thing(&mesh_shape(&path, 1.0), 0.0)
    );
    let scenario = Scenario::parse(&scene).unwrap();
    assert_eq!(scenario.meshes.get("thing").unwrap().parts.len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
