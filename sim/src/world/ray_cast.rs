//! Ray casts against a body part's shape that are exact for convex polyhedra.
//!
//! parry casts a ray against a `ConvexPolyhedron` (the parts of a mesh, a `convex_hull`
//! shape) with GJK in `f32`, which returns hits off the polyhedron: a ray from the head
//! camera 0.8 m away reported hits up to 3.8 cm in front of a centimetre-sized part of the
//! cup's mesh, a streak of depth points nearer the camera than the cup (`tests/
//! render_convex_parts_exactly.rs` in this crate). Here a convex polyhedron is cast by
//! clipping the ray against the planes of its faces, which is exact to rounding; every other
//! shape keeps parry's cast.

use parry3d::math::{Pose as Iso, Vector};
use parry3d::query::{Ray, RayIntersection};
use parry3d::shape::{ConvexPolyhedron, FeatureId, Shape};

/// The face planes of a convex polyhedron: outward unit normal `n` and offset `h`, the solid
/// being every point `p` with `n · p ≤ h` for all faces.
#[derive(Debug, Clone, PartialEq)]
pub struct FacePlanes {
    planes: Vec<(Vector, f32)>,
}

impl FacePlanes {
    /// The planes of `poly`'s faces.
    pub fn of(poly: &ConvexPolyhedron) -> FacePlanes {
        let points = poly.points();
        let adjacent = poly.vertices_adj_to_face();
        let planes = poly
            .faces()
            .iter()
            .filter_map(|f| {
                let v = adjacent.get(f.first_vertex_or_edge as usize)?;
                let p = points.get(*v as usize)?;
                Some((f.normal, f.normal.dot(*p)))
            })
            .collect();
        FacePlanes { planes }
    }

    /// The face planes of `shape` when it is a convex polyhedron.
    pub fn of_shape(shape: &dyn Shape) -> Option<FacePlanes> {
        shape.as_convex_polyhedron().map(FacePlanes::of)
    }

    /// The ray `origin + t · dir` (local frame) against the solid: the parameter `t` of the
    /// entry point within `max_t` and the outward normal of the face entered there; `(0, 0)`
    /// when the origin is inside; `None` when the ray misses within `max_t`.
    pub fn cast(&self, origin: Vector, dir: Vector, max_t: f32) -> Option<(f32, Vector)> {
        let (mut enter, mut exit) = (f32::NEG_INFINITY, f32::INFINITY);
        let mut normal = Vector::ZERO;
        for &(n, h) in &self.planes {
            let towards = n.dot(dir);
            let inside_by = h - n.dot(origin);
            if towards == 0.0 {
                if inside_by < 0.0 {
                    return None;
                }
                continue;
            }
            let t = inside_by / towards;
            if towards < 0.0 {
                if t > enter {
                    enter = t;
                    normal = n;
                }
            } else if t < exit {
                exit = t;
            }
            if enter > exit {
                return None;
            }
        }
        if self.planes.is_empty() || exit < 0.0 || enter > max_t {
            return None;
        }
        if enter <= 0.0 {
            return Some((0.0, Vector::ZERO));
        }
        Some((enter, normal))
    }
}

/// The ray (in `shape`'s frame) against `shape`, as parry's `cast_local_ray_and_get_normal`
/// with `solid`, but exact for convex polyhedra; `planes` are the shape's
/// ([`FacePlanes::of_shape`]), computed once for many rays.
pub fn cast_local_ray_and_get_normal(
    shape: &dyn Shape,
    planes: Option<&FacePlanes>,
    ray: &Ray,
    max_t: f32,
    solid: bool,
) -> Option<RayIntersection> {
    match planes {
        Some(planes) if solid => planes
            .cast(ray.origin, ray.dir, max_t)
            .map(|(t, normal)| RayIntersection::new(t, normal, FeatureId::Unknown)),
        _ => shape.cast_local_ray_and_get_normal(ray, max_t, solid),
    }
}

/// The map-frame ray against `shape` at `pose`: the hit with its normal in the map frame,
/// as parry's `cast_ray_and_get_normal` with `solid`, but exact for convex polyhedra
/// (`planes` as in [`cast_local_ray_and_get_normal`]).
pub fn cast_ray_and_get_normal(
    shape: &dyn Shape,
    planes: Option<&FacePlanes>,
    pose: &Iso,
    ray: &Ray,
    max_t: f32,
    solid: bool,
) -> Option<RayIntersection> {
    let local = Ray::new(
        pose.inverse_transform_point(ray.origin),
        pose.rotation.inverse() * ray.dir,
    );
    cast_local_ray_and_get_normal(shape, planes, &local, max_t, solid).map(|mut hit| {
        hit.normal = pose.rotation * hit.normal;
        hit
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use parry3d::query::RayCast;
    use parry3d::shape::Cuboid;
    use rand::{Rng, SeedableRng};

    /// A box as a convex polyhedron agrees with parry's exact box cast.
    #[test]
    fn a_hull_box_casts_as_the_box() {
        let half = Vector::new(0.02, 0.01, 0.03);
        let corners: Vec<Vector> = (0..8)
            .map(|i| {
                Vector::new(
                    if i & 1 == 0 { -half.x } else { half.x },
                    if i & 2 == 0 { -half.y } else { half.y },
                    if i & 4 == 0 { -half.z } else { half.z },
                )
            })
            .collect();
        let poly = ConvexPolyhedron::from_convex_hull(&corners).unwrap();
        let cuboid = Cuboid::new(half);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut hits, mut agree) = (0, 0);
        for _ in 0..2000 {
            let o = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize()
                * 0.8;
            let target = Vector::new(
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
            );
            let ray = Ray::new(o, target - o);
            let planes = FacePlanes::of(&poly);
            let ours = cast_local_ray_and_get_normal(&poly, Some(&planes), &ray, 10.0, true);
            let theirs = cuboid.cast_local_ray_and_get_normal(&ray, 10.0, true);
            assert_eq!(ours.is_some(), theirs.is_some(), "ray {ray:?}");
            if let (Some(a), Some(b)) = (ours, theirs) {
                hits += 1;
                assert!(
                    (a.time_of_impact - b.time_of_impact).abs() < 1e-5,
                    "{a:?} {b:?}"
                );
                if a.normal.dot(b.normal) > 0.999 {
                    agree += 1;
                }
            }
        }
        assert!(hits > 200, "{hits} hits");
        // Rays through an edge may name either face.
        assert!(agree * 100 >= hits * 99, "{agree} of {hits} normals agree");
    }

    #[test]
    fn an_origin_inside_is_a_hit_at_zero_and_a_ray_away_misses() {
        let poly = ConvexPolyhedron::from_convex_hull(&[
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(0.01, 0.0, 0.0),
            Vector::new(0.0, 0.01, 0.0),
            Vector::new(0.0, 0.0, 0.01),
        ])
        .unwrap();
        let planes = FacePlanes::of(&poly);
        let inside = Vector::new(0.001, 0.001, 0.001);
        assert_eq!(
            planes.cast(inside, Vector::X, 1.0),
            Some((0.0, Vector::ZERO))
        );
        let outside = Vector::new(-0.1, 0.002, 0.002);
        assert_eq!(planes.cast(outside, -Vector::X, 1.0), None);
        let (t, n) = planes.cast(outside, Vector::X, 1.0).unwrap();
        assert!(
            (t - 0.1).abs() < 1e-6 && n.dot(-Vector::X) > 0.999,
            "{t} {n:?}"
        );
        // Beyond max_t.
        assert_eq!(planes.cast(outside, Vector::X, 0.05), None);
        // Parallel to a face and outside it.
        assert_eq!(
            planes.cast(Vector::new(-0.1, -0.001, 0.002), Vector::X, 1.0),
            None
        );
    }
}
