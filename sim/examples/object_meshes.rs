//! Writes the scenarios' non-convex objects as Wavefront OBJ files of convex parts: a cup
//! with a handle, a curved banana and a bowl with a rim (metres, z up, centred on their
//! bounding box).
//!
//! ```text
//! cargo run --release -p sim --example object_meshes -- scenarios/meshes
//! ```
//!
//! Each shape is first built as one or more closed surfaces with outward-facing triangles:
//! the cup's body is a solid of revolution (wall, open top, bottom) with its handle a tube
//! whose ends sink into the wall; the banana a tapered tube along an arc; the bowl a solid of
//! revolution with a rolled rim. The surface is then decomposed into convex parts with
//! parry's VHACD (64 voxels along the longest extent, concavity 0.001 so the cup's wall and
//! handle hole stay open, at most 32 parts), each part the convex hull of the surface clipped
//! to its voxels (tighter than the hull of the whole triangles it touches). Each part is one
//! `o` object of the file, its hull's vertices and triangles: the form the scenario loader
//! reads, so loading does no decomposition and every platform gets the same parts. The files
//! are committed; rerun this after changing a shape here.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::fmt::Write as _;
use std::path::PathBuf;

use parry3d::math::Vector;
use parry3d::transformation::try_convex_hull;
use parry3d::transformation::vhacd::{VHACD, VHACDParameters};

type V3 = [f64; 3];

/// A convex part: its hull's vertices and triangles.
type Hull = (Vec<Vector>, Vec<[u32; 3]>);

/// Triangles over vertices, built up surface by surface.
#[derive(Default)]
struct Mesh {
    vertices: Vec<V3>,
    triangles: Vec<[usize; 3]>,
}

impl Mesh {
    fn vertex(&mut self, v: V3) -> usize {
        self.vertices.push(v);
        self.vertices.len() - 1
    }

    /// Quads between consecutive rings (each `n` vertices, closed around), and a fan to a
    /// single vertex where a ring has collapsed to one point.
    fn stitch(&mut self, rings: &[Vec<usize>]) {
        for w in rings.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            match (a.len(), b.len()) {
                (1, n) => (0..n).for_each(|i| self.triangles.push([a[0], b[(i + 1) % n], b[i]])),
                (n, 1) => (0..n).for_each(|i| self.triangles.push([a[i], a[(i + 1) % n], b[0]])),
                (n, _) => {
                    for i in 0..n {
                        let j = (i + 1) % n;
                        self.triangles.push([a[i], a[j], b[j]]);
                        self.triangles.push([a[i], b[j], b[i]]);
                    }
                }
            }
        }
    }

    /// Turns every triangle added since `first` outward when they enclose negative volume.
    fn orient_outward(&mut self, first: usize) {
        let volume: f64 = self.triangles[first..]
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum();
        if volume < 0.0 {
            for t in &mut self.triangles[first..] {
                t.swap(1, 2);
            }
        }
    }

    /// A closed solid of revolution about z: `profile` (r, z) runs from the axis back to the
    /// axis; long profile segments are split to at most `max_step_m`.
    fn revolve(&mut self, profile: &[(f64, f64)], segments: usize, max_step_m: f64) {
        let first = self.triangles.len();
        let mut points = vec![profile[0]];
        for w in profile.windows(2) {
            let ((r0, z0), (r1, z1)) = (w[0], w[1]);
            let steps = (((r1 - r0).hypot(z1 - z0)) / max_step_m).ceil().max(1.0) as usize;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                points.push((r0 + (r1 - r0) * t, z0 + (z1 - z0) * t));
            }
        }
        let rings: Vec<Vec<usize>> = points
            .iter()
            .map(|&(r, z)| {
                if r < 1e-9 {
                    vec![self.vertex([0.0, 0.0, z])]
                } else {
                    (0..segments)
                        .map(|i| {
                            let a = TAU * i as f64 / segments as f64;
                            self.vertex([r * a.cos(), r * a.sin(), z])
                        })
                        .collect()
                }
            })
            .collect();
        self.stitch(&rings);
        self.orient_outward(first);
    }

    /// A closed tube along `path` with radius `radius(t)` (t from 0 to 1 along the path), its
    /// rings in the plane across the path, `normal` a unit vector across every tangent (the
    /// path's plane's normal); the ends are closed by fans.
    fn tube(&mut self, path: &[V3], normal: V3, radius: impl Fn(f64) -> f64, segments: usize) {
        let first = self.triangles.len();
        let n = path.len();
        let mut rings = vec![vec![self.vertex(path[0])]];
        for (k, p) in path.iter().enumerate() {
            let ahead = path[(k + 1).min(n - 1)];
            let behind = path[k.saturating_sub(1)];
            let tangent = unit(sub(ahead, behind));
            let side = unit(cross(normal, tangent));
            let r = radius(k as f64 / (n - 1) as f64);
            rings.push(
                (0..segments)
                    .map(|i| {
                        let a = TAU * i as f64 / segments as f64;
                        let off = add(scale(side, r * a.cos()), scale(normal, r * a.sin()));
                        self.vertex(add(*p, off))
                    })
                    .collect(),
            );
        }
        rings.push(vec![self.vertex(path[n - 1])]);
        self.stitch(&rings);
        self.orient_outward(first);
    }

    /// The convex parts of the surface: VHACD's parts, each the convex hull of the surface
    /// clipped to the part's voxels, as hull vertices and triangles.
    fn convex_parts(&self) -> Result<Vec<Hull>, String> {
        // The surface's vertices as a file of them gives them (six decimals, `f32`), centred
        // on their bounding box: VHACD's voxel grid and cutting planes follow the coordinates.
        let vertices: Vec<Vector> = self
            .vertices
            .iter()
            .map(|v| Vector::from_array(v.map(|c| format!("{c:.6}").parse::<f32>().unwrap_or(0.0))))
            .collect();
        let (lo, hi) = vertices.iter().fold(
            (Vector::splat(f32::MAX), Vector::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let centre = (lo + hi) / 2.0;
        let vertices: Vec<Vector> = vertices.into_iter().map(|p| p - centre).collect();
        let triangles: Vec<[u32; 3]> = self.triangles.iter().map(|t| t.map(|i| i as u32)).collect();
        let params = VHACDParameters {
            resolution: 64,
            concavity: 0.001,
            // VHACD splits at most log2 of this plus one times: at most 32 parts.
            max_convex_hulls: 16,
            ..VHACDParameters::default()
        };
        VHACD::decompose(&params, &vertices, &triangles, true)
            .compute_primitive_intersections(&vertices, &triangles)
            .into_iter()
            .map(|points| try_convex_hull(&points).map_err(|e| format!("{e:?}")))
            .collect()
    }

    /// The OBJ text of the surface's convex parts, `o NAME_K` each.
    fn parts_obj(&self, name: &str, about: &str) -> Result<(String, usize), String> {
        let parts = self.convex_parts()?;
        let mut s = format!(
            "# {name}: {about}\n# {} convex parts (one `o` each) of a surface of {} triangles, \
             metres, z up, centred. Generated by\n# sim/examples/object_meshes.rs: cargo run --release \
             -p sim --example object_meshes -- scenarios/meshes\n",
            parts.len(),
            self.triangles.len()
        );
        let mut first = 1;
        for (k, (vertices, triangles)) in parts.iter().enumerate() {
            let _ = writeln!(s, "o {name}_{k}");
            for v in vertices {
                let _ = writeln!(s, "v {:.6} {:.6} {:.6}", v.x, v.y, v.z);
            }
            for t in triangles {
                let _ = writeln!(s, "f {} {} {}", t[0] + first, t[1] + first, t[2] + first);
            }
            first += vertices.len() as u32;
        }
        Ok((s, parts.len()))
    }
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: V3) -> V3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}

/// A mug: 8 cm across, 9.5 cm tall, 4 mm wall, 6 mm bottom, open top; a D-shaped handle on
/// +x, a 9 mm tube whose hole is 2 cm deep and 3 cm high.
fn cup() -> Mesh {
    let (r, h, wall, bottom) = (0.04, 0.095, 0.004, 0.006);
    let mut m = Mesh::default();
    m.revolve(
        &[
            (0.0, 0.0),
            (r, 0.0),
            (r, h),
            (r - wall, h),
            (r - wall, bottom),
            (0.0, bottom),
        ],
        48,
        0.008,
    );
    // The handle: straight out of the wall at the top, a half circle, straight back in.
    let (centre_x, centre_z, bend, tube_r) = (r + 0.006, 0.05, 0.018, 0.0045);
    let inside = r - 0.002;
    let mut path = Vec::new();
    for k in 0..=3 {
        let x = inside + (centre_x - inside) * f64::from(k) / 3.0;
        path.push([x, 0.0, centre_z + bend]);
    }
    for k in 1..24 {
        let a = FRAC_PI_2 - PI * f64::from(k) / 24.0;
        path.push([centre_x + bend * a.cos(), 0.0, centre_z + bend * a.sin()]);
    }
    for k in 0..=3 {
        let x = centre_x - (centre_x - inside) * f64::from(k) / 3.0;
        path.push([x, 0.0, centre_z - bend]);
    }
    m.tube(&path, [0.0, 1.0, 0.0], |_| tube_r, 12);
    m
}

/// A banana lying on the table: 19 cm along an arc of 14 cm radius in the horizontal plane,
/// 3.6 cm thick in the middle, tapering to 1 cm at the ends.
fn banana() -> Mesh {
    let (bend_r, length, mid_r, end_r) = (0.14, 0.19, 0.018, 0.005);
    let angle = length / bend_r;
    let mut m = Mesh::default();
    let path: Vec<V3> = (0..=40)
        .map(|k| {
            let a = -angle / 2.0 + angle * f64::from(k) / 40.0;
            [bend_r * a.sin(), bend_r * (1.0 - a.cos()), mid_r]
        })
        .collect();
    m.tube(
        &path,
        [0.0, 0.0, 1.0],
        |t| end_r + (mid_r - end_r) * (PI * t).sin().powf(0.6),
        16,
    );
    m
}

/// A bowl: 10.8 cm across its rim, 5.6 cm tall, walls sloping 19° out from a 7 cm foot, a
/// 1 cm high rolled rim standing 4 mm proud of the wall; about 4 mm thick.
fn bowl() -> Mesh {
    let mut m = Mesh::default();
    m.revolve(
        &[
            (0.0, 0.0),
            (0.035, 0.0),
            (0.050, 0.044),
            (0.054, 0.046),
            (0.054, 0.056),
            (0.046, 0.056),
            (0.031, 0.005),
            (0.0, 0.005),
        ],
        48,
        0.008,
    );
    m
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "scenarios/meshes".to_owned()),
    );
    std::fs::create_dir_all(&dir)?;
    let meshes = [
        ("cup", cup(), "a mug with a handle on +x"),
        ("banana", banana(), "a curved banana lying on the table"),
        ("bowl", bowl(), "a bowl with a rolled rim"),
    ];
    for (name, mesh, about) in meshes {
        let path = dir.join(format!("{name}.obj"));
        let (text, parts) = mesh.parts_obj(name, about)?;
        std::fs::write(&path, text)?;
        println!(
            "{}: {parts} convex parts of {} triangles",
            path.display(),
            mesh.triangles.len()
        );
    }
    Ok(())
}
