//! Primitive parts of every kind of body: objects, containers, furniture, walls and people.

use std::f32::consts::FRAC_PI_2;

use parry3d::math::{Pose as Iso, Rotation, Vector};
use parry3d::shape::SharedShape;

use super::WorldError;
use super::body::{Opening, Part, Surface};
use crate::convert::rotation_from_rpy;
use crate::scenario::{
    ContainerShapeSpec, ContainerSpec, FurnitureKind, FurnitureSpec, Meshes, ShapeSpec, convex_part,
};

fn part(shape: SharedShape, x: f32, y: f32, z: f32) -> Part {
    Part {
        shape,
        local: Iso::from_translation(Vector::new(x, y, z)),
    }
}

/// An upright cylinder part (parry's cylinders stand along y; this one along z).
fn upright_cylinder(half_height: f32, radius: f32, x: f32, y: f32, z: f32) -> Part {
    Part {
        shape: SharedShape::cylinder(half_height, radius),
        local: Iso::from_parts(Vector::new(x, y, z), Rotation::from_rotation_x(FRAC_PI_2)),
    }
}

/// The parts of an object shape, centred on its bounding box (a compound: at its parts'
/// offsets); a mesh's are its file's convex parts, read with the scenario into `meshes`.
pub fn object_parts(
    name: &str,
    shape: &ShapeSpec,
    meshes: &Meshes,
) -> Result<Vec<Part>, WorldError> {
    let f = |v: f64| v as f32;
    Ok(match shape {
        ShapeSpec::Mesh { file, .. } => {
            let mesh = meshes.get(name).ok_or_else(|| WorldError::Shape {
                body: name.to_owned(),
                message: format!(
                    "the mesh `{file}` was not read with the scenario (a shape changed after \
                     loading?)"
                ),
            })?;
            mesh.parts
                .iter()
                .map(|(centre, shape)| part(shape.clone(), centre.x, centre.y, centre.z))
                .collect()
        }
        ShapeSpec::Compound { parts } => {
            let mut joined = Vec::new();
            for p in parts {
                if matches!(p.shape, ShapeSpec::Compound { .. }) {
                    return Err(WorldError::Shape {
                        body: name.to_owned(),
                        message: "a part of `shape.compound` is itself a compound".to_owned(),
                    });
                }
                let [roll, pitch, yaw] = p.rpy_deg.map(|d| f(d).to_radians());
                let local = Iso::from_parts(
                    Vector::new(f(p.at_m[0]), f(p.at_m[1]), f(p.at_m[2])),
                    rotation_from_rpy(roll, pitch, yaw),
                );
                joined.extend(
                    object_parts(name, &p.shape, meshes)?
                        .into_iter()
                        .map(|q| Part {
                            shape: q.shape,
                            local: local * q.local,
                        }),
                );
            }
            joined
        }
        ShapeSpec::Box { size_m } => vec![part(
            SharedShape::cuboid(f(size_m[0]) / 2.0, f(size_m[1]) / 2.0, f(size_m[2]) / 2.0),
            0.0,
            0.0,
            0.0,
        )],
        ShapeSpec::Cylinder { radius_m, height_m } => {
            vec![upright_cylinder(
                f(*height_m) / 2.0,
                f(*radius_m),
                0.0,
                0.0,
                0.0,
            )]
        }
        ShapeSpec::Sphere { radius_m } => {
            vec![part(SharedShape::ball(f(*radius_m)), 0.0, 0.0, 0.0)]
        }
        ShapeSpec::Capsule { radius_m, length_m } => vec![part(
            SharedShape::capsule_x(f(*length_m) / 2.0, f(*radius_m)),
            0.0,
            0.0,
            0.0,
        )],
        ShapeSpec::ConvexHull { points_m } => {
            let points: Vec<Vector> = points_m
                .iter()
                .map(|p| Vector::new(f(p[0]), f(p[1]), f(p[2])))
                .collect();
            // The hull is centred on the points' bounding box, the body's origin.
            let (_, hull) = convex_part(&points).map_err(|m| WorldError::Shape {
                body: name.to_owned(),
                message: format!("`shape.convex_hull.points_m`: {m}"),
            })?;
            vec![part(hull, 0.0, 0.0, 0.0)]
        }
    })
}

/// Number of wall segments of an open cylinder.
const CYLINDER_WALL_SEGMENTS: usize = 16;

/// The parts (bottom and walls) and the opening of a container, centred on its bounding box.
pub fn container_parts(c: &ContainerSpec) -> (Vec<Part>, Opening) {
    let w = c.wall_m as f32;
    let (parts, inner_half_m, round, hz) = match &c.shape {
        ContainerShapeSpec::Box { size_m } => {
            let [hx, hy, hz] = size_m.map(|v| v as f32 / 2.0);
            (open_box(hx, hy, hz, w), [hx - w, hy - w], false, hz)
        }
        ContainerShapeSpec::Cylinder { radius_m, height_m } => {
            let (r, hz) = (*radius_m as f32, *height_m as f32 / 2.0);
            (open_cylinder(r, hz, w), [r - w, r - w], true, hz)
        }
    };
    let opening = Opening {
        kind: c.kind,
        inner_half_m,
        round,
        bottom_z_m: -hz + w,
        rim_z_m: hz,
        spill_angle_rad: (c.spill_angle_deg as f32).to_radians(),
    };
    (parts, opening)
}

/// A box open at the top: bottom and four walls of thickness `w`.
fn open_box(hx: f32, hy: f32, hz: f32, w: f32) -> Vec<Part> {
    vec![
        part(
            SharedShape::cuboid(hx, hy, w / 2.0),
            0.0,
            0.0,
            -hz + w / 2.0,
        ),
        part(SharedShape::cuboid(w / 2.0, hy, hz), hx - w / 2.0, 0.0, 0.0),
        part(
            SharedShape::cuboid(w / 2.0, hy, hz),
            -hx + w / 2.0,
            0.0,
            0.0,
        ),
        part(
            SharedShape::cuboid(hx - w, w / 2.0, hz),
            0.0,
            hy - w / 2.0,
            0.0,
        ),
        part(
            SharedShape::cuboid(hx - w, w / 2.0, hz),
            0.0,
            -hy + w / 2.0,
            0.0,
        ),
    ]
}

/// A cylinder open at the top: a bottom disc and a ring of wall segments.
fn open_cylinder(r: f32, hz: f32, w: f32) -> Vec<Part> {
    let mut parts = vec![upright_cylinder(w / 2.0, r, 0.0, 0.0, -hz + w / 2.0)];
    let n = CYLINDER_WALL_SEGMENTS as f32;
    let half_chord = (r - w / 2.0) * (std::f32::consts::PI / n).tan() + w / 2.0;
    for i in 0..CYLINDER_WALL_SEGMENTS {
        let a = i as f32 / n * std::f32::consts::TAU;
        let centre = Vector::new(a.cos(), a.sin(), 0.0) * (r - w / 2.0);
        parts.push(Part {
            shape: SharedShape::cuboid(w / 2.0, half_chord, hz),
            local: Iso::from_parts(centre, Rotation::from_rotation_z(a)),
        });
    }
    parts
}

/// The parts and surfaces of a table or shelf, in its frame (origin on the floor at the
/// centre of the footprint).
pub fn furniture_parts(fu: &FurnitureSpec) -> (Vec<Part>, Vec<Surface>) {
    let (hx, hy) = (fu.size_m[0] as f32 / 2.0, fu.size_m[1] as f32 / 2.0);
    let (h, t) = (fu.height_m as f32, fu.thickness_m as f32);
    match fu.kind {
        FurnitureKind::Table => (
            table_parts(hx, hy, h, t),
            vec![Surface {
                name: fu.name.clone(),
                z_m: h,
                half_m: [hx, hy],
            }],
        ),
        FurnitureKind::Shelf => shelf_parts(fu, hx, hy, h, t),
    }
}

/// A board of thickness `t` whose top is at `z_top`.
fn board(z_top: f32, hx: f32, hy: f32, y: f32, t: f32) -> Part {
    part(
        SharedShape::cuboid(hx, hy, t / 2.0),
        0.0,
        y,
        z_top - t / 2.0,
    )
}

/// A top on four legs inset 2 cm from its corners.
fn table_parts(hx: f32, hy: f32, h: f32, t: f32) -> Vec<Part> {
    let leg = 0.025;
    let leg_h = (h - t) / 2.0;
    let mut parts = vec![board(h, hx, hy, 0.0, t)];
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        parts.push(part(
            SharedShape::cuboid(leg, leg, leg_h),
            sx * (hx - leg - 0.02),
            sy * (hy - leg - 0.02),
            leg_h,
        ));
    }
    parts
}

/// Two side panels, a back panel at +y, the top board and the lower boards.
fn shelf_parts(fu: &FurnitureSpec, hx: f32, hy: f32, h: f32, t: f32) -> (Vec<Part>, Vec<Surface>) {
    let side = t / 2.0;
    let (inner_hx, inner_hy) = (hx - t, hy - t / 2.0);
    let mut parts = vec![
        part(
            SharedShape::cuboid(side, hy, h / 2.0),
            hx - side,
            0.0,
            h / 2.0,
        ),
        part(
            SharedShape::cuboid(side, hy, h / 2.0),
            -hx + side,
            0.0,
            h / 2.0,
        ),
        part(
            SharedShape::cuboid(inner_hx, side, h / 2.0),
            0.0,
            hy - side,
            h / 2.0,
        ),
        board(h, inner_hx, inner_hy, -t / 2.0, t),
    ];
    let mut surfaces = vec![Surface {
        name: fu.name.clone(),
        z_m: h,
        half_m: [inner_hx, inner_hy],
    }];
    for (i, l) in fu.levels_m.iter().enumerate() {
        let z = *l as f32;
        parts.push(board(z, inner_hx, inner_hy, -t / 2.0, t));
        surfaces.push(Surface {
            name: format!("{}:{i}", fu.name),
            z_m: z,
            half_m: [inner_hx, inner_hy],
        });
    }
    (parts, surfaces)
}

/// A wall segment from `(x0, y0)` to `(x1, y1)` (axis-aligned), as a box part in map coordinates.
pub fn wall_part(a: [f32; 2], b: [f32; 2], thickness: f32, height: f32) -> Part {
    let centre = Vector::new((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, height / 2.0);
    let hx = ((b[0] - a[0]).abs() / 2.0).max(thickness / 2.0);
    let hy = ((b[1] - a[1]).abs() / 2.0).max(thickness / 2.0);
    Part {
        shape: SharedShape::cuboid(hx, hy, height / 2.0),
        local: Iso::from_translation(centre),
    }
}

/// Where a person's hand is, in the person's frame (facing +x), metres.
pub fn person_hand_local(height_m: f32) -> Vector {
    Vector::new(0.35, -0.15, 0.6 * height_m)
}

/// The parts of a person: body, head and the forward-held forearm, in the person's frame.
pub fn person_parts(height_m: f32) -> Vec<Part> {
    let head_r = 0.11;
    let body_top = height_m - 2.0 * head_r - 0.05;
    let hand = person_hand_local(height_m);
    vec![
        part(
            SharedShape::capsule_z(body_top / 2.0 - 0.18, 0.18),
            0.0,
            0.0,
            body_top / 2.0,
        ),
        part(SharedShape::ball(head_r), 0.0, 0.0, height_m - head_r),
        part(
            SharedShape::capsule_x(0.12, 0.04),
            hand.x - 0.2,
            hand.y,
            hand.z - 0.05,
        ),
    ]
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn aabb_of(parts: &[Part]) -> ([f32; 3], [f32; 3]) {
        parts
            .iter()
            .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
                let b = p.shape.compute_aabb(&p.local);
                (
                    [
                        lo[0].min(b.mins.x),
                        lo[1].min(b.mins.y),
                        lo[2].min(b.mins.z),
                    ],
                    [
                        hi[0].max(b.maxs.x),
                        hi[1].max(b.maxs.y),
                        hi[2].max(b.maxs.z),
                    ],
                )
            })
    }

    #[test]
    fn compound_parts_keep_their_offsets_and_turns() {
        let shape = |toml_text: &str| -> ShapeSpec { toml::from_str(toml_text).unwrap() };
        // A mug: its body on the origin, its handle 5 cm along +x; not recentred.
        let mug = shape(
            "compound = { parts = [\
             { shape = { cylinder = { radius_m = 0.04, height_m = 0.1 } }, at_m = [0, 0, 0.05] },\
             { shape = { box = { size_m = [0.02, 0.01, 0.06] } }, at_m = [0.05, 0, 0.05] }] }",
        );
        let (lo, hi) = aabb_of(&object_parts("mug", &mug, &Meshes::default()).unwrap());
        let near = |a: f32, b: f32| (a - b).abs() < 1e-4;
        assert!(near(lo[0], -0.04) && near(hi[0], 0.06), "{lo:?} {hi:?}");
        assert!(near(lo[2], 0.0) && near(hi[2], 0.1), "{lo:?} {hi:?}");
        // A capsule 0.1 m long, r = 1 cm, pitched 90°: it stands along z.
        let upright = shape(
            "compound = { parts = [{ shape = { capsule = { radius_m = 0.01, length_m = 0.1 } }, \
             at_m = [0, 0, 0.06], rpy_deg = [0, 90, 0] }] }",
        );
        let (lo, hi) = aabb_of(&object_parts("stick", &upright, &Meshes::default()).unwrap());
        assert!(near(lo[2], 0.0) && near(hi[2], 0.12), "{lo:?} {hi:?}");
        assert!(near(hi[0] - lo[0], 0.02), "{lo:?} {hi:?}");
    }
}
