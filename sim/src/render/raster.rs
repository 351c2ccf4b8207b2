//! The ray-cast depth renderer's inner loop: every body part is cast only against the pixels
//! inside the screen rectangle of its bounding box, with each ray in the part's local frame.

use interfaces::ConvexHull;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Mat3, Pose as Iso, Vector};
use parry3d::query::Ray;
use parry3d::shape::Shape;

use crate::world::World;
use crate::world::ray_cast::FacePlanes;

/// Id written for pixels that see the floor.
pub const FLOOR_ID: u16 = u16::MAX;
/// Rays end here, metres (beyond the sensor's range).
pub const FAR_M: f32 = 10.0;
/// Corners closer than this to the image plane make a part cover the whole image, metres.
const NEAR_M: f32 = 0.02;

/// Per-pixel results of casting the rays, before noise.
#[derive(Debug, Clone, PartialEq)]
pub struct RayImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Optical depth z of the nearest hit, metres (`f32::INFINITY` where nothing was hit).
    pub depth_m: Vec<f32>,
    /// `|cos|` of the angle between the ray and the surface normal at the hit.
    pub cos_incidence: Vec<f32>,
    /// Body id + 1 of the hit, [`FLOOR_ID`] for the floor, 0 for nothing.
    pub ids: Vec<u16>,
}

/// Unnormalised ray directions in the optical frame with z = 1, so the ray parameter is the
/// optical depth.
pub fn pixel_rays(
    width: u32,
    height: u32,
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
) -> (Vec<f32>, Vec<f32>) {
    let xs = (0..width).map(|u| (u as f32 - cx) / fx).collect();
    let ys = (0..height).map(|v| (v as f32 - cy) / fy).collect();
    (xs, ys)
}

/// The screen rectangle `[u0, u1) × [v0, v1)` that a map-frame box covers, or `None` when it
/// is entirely behind the camera or outside the image. Edges crossing the near plane are
/// clipped to it, so a wall reaching behind the camera covers only what it shows.
fn screen_rect(
    aabb: &Aabb,
    t_map_camera: &Iso,
    intr: [f32; 4],
    width: u32,
    height: u32,
) -> Option<[u32; 4]> {
    let [fx, fy, cx, cy] = intr;
    let corners: [Vector; 8] = std::array::from_fn(|i| {
        let corner = Vector::new(
            if i & 1 == 0 { aabb.mins.x } else { aabb.maxs.x },
            if i & 2 == 0 { aabb.mins.y } else { aabb.maxs.y },
            if i & 4 == 0 { aabb.mins.z } else { aabb.maxs.z },
        );
        t_map_camera.inverse_transform_point(corner)
    });
    let (mut u0, mut v0, mut u1, mut v1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    let mut add = |c: Vector| {
        let (u, v) = (fx * c.x / c.z + cx, fy * c.y / c.z + cy);
        u0 = u0.min(u);
        u1 = u1.max(u);
        v0 = v0.min(v);
        v1 = v1.max(v);
    };
    let mut any = false;
    for (i, a) in corners.iter().enumerate() {
        if a.z >= NEAR_M {
            add(*a);
            any = true;
        }
        for bit in [1usize, 2, 4] {
            let j = i | bit;
            if j == i {
                continue;
            }
            let b = corners[j];
            if (a.z >= NEAR_M) != (b.z >= NEAR_M) {
                let t = (NEAR_M - a.z) / (b.z - a.z);
                add(*a + (b - *a) * t);
                any = true;
            }
        }
    }
    if !any {
        return None;
    }
    let clamp = |x: f32, hi: u32| x.clamp(0.0, hi as f32) as u32;
    let r = [
        clamp(u0.floor(), width),
        clamp(v0.floor(), height),
        clamp(u1.ceil() + 1.0, width),
        clamp(v1.ceil() + 1.0, height),
    ];
    (r[0] < r[2] && r[1] < r[3]).then_some(r)
}

/// The silhouette of a part: the convex hull of its oriented bounding box's corners projected
/// into the image (edges crossing the near plane clipped to it), as per-row column spans.
struct Silhouette {
    hull: Vec<[f32; 2]>,
}

impl Silhouette {
    fn of(local: &Aabb, pose: &Iso, t_map_camera: &Iso, intr: [f32; 4]) -> Option<Silhouette> {
        let [fx, fy, cx, cy] = intr;
        let to_cam = t_map_camera.inv_mul(pose);
        let corners: [Vector; 8] = std::array::from_fn(|i| {
            to_cam
                * Vector::new(
                    if i & 1 == 0 {
                        local.mins.x
                    } else {
                        local.maxs.x
                    },
                    if i & 2 == 0 {
                        local.mins.y
                    } else {
                        local.maxs.y
                    },
                    if i & 4 == 0 {
                        local.mins.z
                    } else {
                        local.maxs.z
                    },
                )
        });
        let mut pts: Vec<[f32; 2]> = Vec::with_capacity(32);
        let project = |c: Vector| [fx * c.x / c.z + cx, fy * c.y / c.z + cy];
        for (i, a) in corners.iter().enumerate() {
            if a.z >= NEAR_M {
                pts.push(project(*a));
            }
            for bit in [1usize, 2, 4] {
                let j = i | bit;
                if j == i {
                    continue;
                }
                let b = corners[j];
                if (a.z >= NEAR_M) != (b.z >= NEAR_M) {
                    let t = (NEAR_M - a.z) / (b.z - a.z);
                    pts.push(project(*a + (b - *a) * t));
                }
            }
        }
        (!pts.is_empty()).then(|| Silhouette {
            hull: convex_hull(&pts),
        })
    }

    /// Rows `[v0, v1)` the silhouette covers in a `height`-row image.
    fn rows(&self, height: u32) -> (u32, u32) {
        let (lo, hi) = self.hull.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
        let clamp = |x: f32| x.clamp(0.0, height as f32) as u32;
        (clamp(lo.floor() - 1.0), clamp(hi.ceil() + 2.0))
    }

    /// Columns `[u0, u1)` that the silhouette covers within half a pixel of row `v`, widened
    /// by a pixel on each side.
    fn span(&self, v: f32, width: u32) -> (u32, u32) {
        let n = self.hull.len();
        let (lo_y, hi_y) = (v - 0.5, v + 0.5);
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        let mut take = |x: f32| {
            lo = lo.min(x);
            hi = hi.max(x);
        };
        for i in 0..n {
            let a = self.hull[i];
            let b = self.hull[(i + 1) % n];
            if a[1] >= lo_y && a[1] <= hi_y {
                take(a[0]);
            }
            for y in [lo_y, hi_y] {
                if (a[1] - y) * (b[1] - y) < 0.0 {
                    take(a[0] + (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]));
                }
            }
        }
        if lo > hi {
            return (0, 0);
        }
        let clamp = |x: f32| x.clamp(0.0, width as f32) as u32;
        (clamp(lo.floor() - 1.0), clamp(hi.ceil() + 2.0))
    }
}

/// The convex hull of projected points (the shared monotone chain, [`ConvexHull`]), in image
/// coordinates.
fn convex_hull(pts: &[[f32; 2]]) -> Vec<[f32; 2]> {
    let points: Vec<[f64; 2]> = pts
        .iter()
        .map(|p| [f64::from(p[0]), f64::from(p[1])])
        .collect();
    ConvexHull::of_points(&points)
        .vertices()
        .iter()
        .map(|v| [v[0] as f32, v[1] as f32])
        .collect()
}

/// Casts every pixel's ray against the floor and every body of the world.
pub fn cast_image(
    world: &World,
    t_map_camera: &Iso,
    intr: [f32; 4],
    width: u32,
    height: u32,
) -> RayImage {
    let n = (width * height) as usize;
    let mut img = RayImage {
        width,
        height,
        depth_m: vec![f32::INFINITY; n],
        cos_incidence: vec![0.0; n],
        ids: vec![0; n],
    };
    let [fx, fy, cx, cy] = intr;
    let (xs, ys) = pixel_rays(width, height, fx, fy, cx, cy);
    cast_floor(&mut img, t_map_camera, &xs, &ys);
    let view = View {
        t_map_camera,
        r_cam: Mat3::from_quat(t_map_camera.rotation),
        intr,
        ys: &ys,
    };
    for (id, body) in world.bodies.iter().enumerate() {
        if body.depth_invisible {
            continue;
        }
        if screen_rect(&body.aabb(), t_map_camera, intr, width, height).is_none() {
            continue;
        }
        let tag = u16::try_from(id + 1).unwrap_or(FLOOR_ID - 1);
        for part in &body.parts {
            cast_part(
                &mut img,
                &view,
                part.shape.as_ref(),
                &body.part_pose(part),
                tag,
            );
        }
    }
    img
}

/// The camera as the inner loop needs it.
struct View<'a> {
    t_map_camera: &'a Iso,
    r_cam: Mat3,
    intr: [f32; 4],
    ys: &'a [f32],
}

/// Casts the pixels inside one part's silhouette against it, keeping the nearer hits.
fn cast_part(img: &mut RayImage, view: &View<'_>, shape: &dyn Shape, pose: &Iso, tag: u16) {
    let [fx, _, cx, _] = view.intr;
    let (width, height) = (img.width, img.height);
    let Some(sil) = Silhouette::of(
        &shape.compute_local_aabb(),
        pose,
        view.t_map_camera,
        view.intr,
    ) else {
        return;
    };
    let origin = pose.inverse_transform_point(view.t_map_camera.translation);
    let m = Mat3::from_quat(pose.rotation.inverse()) * view.r_cam;
    let fast = FastShape::of(shape);
    let planes = shape.as_convex_polyhedron().map(FacePlanes::of);
    let step = m.col(0) / fx;
    let (v0, v1) = sil.rows(height);
    for v in v0..v1 {
        let (u0, u1) = sil.span(v as f32, width);
        let (a, b) = ((v * width + u0) as usize, (v * width + u1) as usize);
        let mut dir =
            m.col(1) * view.ys[v as usize] + m.col(2) + m.col(0) * ((u0 as f32 - cx) / fx);
        let pixels = img.depth_m[a..b]
            .iter_mut()
            .zip(img.cos_incidence[a..b].iter_mut())
            .zip(img.ids[a..b].iter_mut());
        for ((depth, cos), pid) in pixels {
            let limit = depth.min(FAR_M);
            let hit = match fast {
                FastShape::Box(half) => ray_box(half, origin, dir, limit),
                FastShape::Cylinder {
                    half_height,
                    radius,
                } => ray_cylinder(half_height, radius, origin, dir, limit),
                FastShape::Other => match &planes {
                    Some(planes) => planes.cast(origin, dir, limit),
                    None => shape
                        .cast_local_ray_and_get_normal(&Ray::new(origin, dir), limit, true)
                        .map(|h| (h.time_of_impact, h.normal)),
                },
            };
            if let Some((t, normal)) = hit {
                *depth = t;
                *cos = (normal.dot(dir) / dir.length()).abs();
                *pid = tag;
            }
            dir += step;
        }
    }
}

/// Shapes the inner loop casts with inlined analytic tests.
#[derive(Debug, Clone, Copy)]
enum FastShape {
    Box(Vector),
    Cylinder { half_height: f32, radius: f32 },
    Other,
}

impl FastShape {
    fn of(shape: &dyn Shape) -> FastShape {
        if let Some(c) = shape.as_cuboid() {
            FastShape::Box(c.half_extents)
        } else if let Some(c) = shape.as_cylinder() {
            FastShape::Cylinder {
                half_height: c.half_height,
                radius: c.radius,
            }
        } else {
            FastShape::Other
        }
    }
}

/// Ray against a solid cylinder about the local y axis (parry's convention): the nearest
/// entry within `max_t` and the outward normal there.
#[inline(always)]
pub fn ray_cylinder(
    half_height: f32,
    radius: f32,
    o: Vector,
    d: Vector,
    max_t: f32,
) -> Option<(f32, Vector)> {
    let a = d.x * d.x + d.z * d.z;
    let b = 2.0 * (o.x * d.x + o.z * d.z);
    let c = o.x * o.x + o.z * o.z - radius * radius;
    if c <= 0.0 && o.y.abs() <= half_height {
        return Some((0.0, Vector::ZERO));
    }
    let mut best: Option<(f32, Vector)> = None;
    if a > 1e-12 {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / (2.0 * a);
            let y = o.y + t * d.y;
            if t >= 0.0 && t <= max_t && y.abs() <= half_height {
                let p = o + d * t;
                best = Some((t, Vector::new(p.x / radius, 0.0, p.z / radius)));
            }
        }
    }
    if d.y.abs() > 1e-12 {
        let cap = if o.y > 0.0 { half_height } else { -half_height };
        let t = (cap - o.y) / d.y;
        let p = o + d * t;
        if t >= 0.0
            && t <= max_t
            && p.x * p.x + p.z * p.z <= radius * radius
            && best.is_none_or(|(tb, _)| t < tb)
        {
            best = Some((t, Vector::new(0.0, cap.signum(), 0.0)));
        }
    }
    best
}

/// Ray against a box `[-half, half]` in its own frame (slab test, the same result as parry's
/// `Aabb` ray cast for rays starting outside, inlined for the renderer's inner loop): the
/// parameter of the entry point within `max_t` and the face normal there.
#[inline(always)]
pub fn ray_box(half: Vector, origin: Vector, dir: Vector, max_t: f32) -> Option<(f32, Vector)> {
    let inv = dir.recip();
    let t1 = (-half - origin) * inv;
    let t2 = (half - origin) * inv;
    let tmin = t1.min(t2);
    let tmax = t1.max(t2);
    let near = tmin.max_element();
    let far = tmax.min_element();
    if near > far || far < 0.0 || near > max_t {
        return None;
    }
    if near < 0.0 {
        return Some((0.0, Vector::ZERO));
    }
    let normal = if near == tmin.x {
        Vector::new(-dir.x.signum(), 0.0, 0.0)
    } else if near == tmin.y {
        Vector::new(0.0, -dir.y.signum(), 0.0)
    } else {
        Vector::new(0.0, 0.0, -dir.z.signum())
    };
    Some((near, normal))
}

/// The floor plane z = 0, analytically.
fn cast_floor(img: &mut RayImage, t_map_camera: &Iso, xs: &[f32], ys: &[f32]) {
    let r = Mat3::from_quat(t_map_camera.rotation);
    let oz = t_map_camera.translation.z;
    if oz <= 0.0 {
        return;
    }
    let width = xs.len();
    for (v, y) in ys.iter().enumerate() {
        let base = r.col(1) * *y + r.col(2);
        for (u, x) in xs.iter().enumerate() {
            let dir = base + r.col(0) * *x;
            if dir.z < -1e-6 {
                let t = -oz / dir.z;
                if t < FAR_M {
                    let k = v * width + u;
                    img.depth_m[k] = t;
                    img.cos_incidence[k] = -dir.z / dir.length();
                    img.ids[k] = FLOOR_ID;
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use parry3d::query::RayCast;
    use parry3d::shape::Cuboid;
    use rand::{Rng, SeedableRng};

    #[test]
    fn ray_box_agrees_with_parry() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let half = Vector::new(0.3, 0.1, 0.02);
        let cuboid = Cuboid::new(half);
        let mut hits = 0;
        for _ in 0..20_000 {
            let o = Vector::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(0.5..2.0),
            );
            let target = Vector::new(
                rng.random_range(-0.4..0.4),
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.05..0.05),
            );
            let d = (target - o) * rng.random_range(0.5..2.0);
            let ours = ray_box(half, o, d, 10.0);
            let theirs = cuboid.cast_local_ray_and_get_normal(&Ray::new(o, d), 10.0, true);
            match (ours, theirs) {
                (Some((t, n)), Some(h)) => {
                    hits += 1;
                    assert!(
                        (t - h.time_of_impact).abs() < 1e-4,
                        "{t} vs {}",
                        h.time_of_impact
                    );
                    assert!((n - h.normal).length() < 1e-4, "{n} vs {}", h.normal);
                }
                (None, None) => {}
                (a, b) => panic!("disagree: {a:?} vs {b:?}"),
            }
        }
        assert!(hits > 5_000, "{hits}");
    }

    #[test]
    fn ray_cylinder_matches_ray_marching() {
        // Parry's cylinder ray cast is a support-map iteration accurate to a few millimetres;
        // the analytic one is checked against marching along the ray in 0.1 mm steps instead.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let (h, r) = (0.05f32, 0.04f32);
        let inside = |p: Vector| p.x * p.x + p.z * p.z <= r * r && p.y.abs() <= h;
        let mut hits = 0;
        for _ in 0..2_000 {
            let o = Vector::new(
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
                rng.random_range(0.2..0.5),
            );
            let target = Vector::new(
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.07..0.07),
                rng.random_range(-0.05..0.05),
            );
            let d = (target - o).normalize();
            let marched = (0..10_000)
                .map(|i| i as f32 * 1e-4)
                .find(|t| inside(o + d * *t));
            match (ray_cylinder(h, r, o, d, 10.0), marched) {
                (Some((t, n)), Some(tm)) => {
                    hits += 1;
                    assert!((t - tm).abs() < 2e-4, "{t} vs marched {tm}");
                    let p = o + d * t;
                    let cap = Vector::new(0.0, p.y.signum(), 0.0);
                    let side = Vector::new(p.x, 0.0, p.z).normalize();
                    let near_cap = (p.y.abs() - h).abs() < 1e-4;
                    let near_side = ((p.x * p.x + p.z * p.z).sqrt() - r).abs() < 1e-4;
                    let ok = (near_cap && n.dot(cap) > 0.999) || (near_side && n.dot(side) > 0.999);
                    assert!(ok, "{n} at {p}");
                }
                (None, None) => {}
                (ours, marched) => {
                    // Only rays grazing an edge by less than a marching step may disagree.
                    let t = ours.map(|(t, _)| t).or(marched).unwrap_or(0.0);
                    let p = o + d * t;
                    let rim = ((p.x * p.x + p.z * p.z).sqrt() - r)
                        .abs()
                        .min((p.y.abs() - h).abs());
                    assert!(
                        rim < 1e-3,
                        "disagree away from the rim at {p}: {ours:?} vs {marched:?}"
                    );
                }
            }
        }
        assert!(hits > 500, "{hits}");
    }

    #[test]
    fn convex_hull_and_spans_cover_a_square() {
        let s = Silhouette {
            hull: convex_hull(&[
                [10.0, 10.0],
                [20.0, 10.0],
                [20.0, 20.0],
                [10.0, 20.0],
                [15.0, 15.0],
            ]),
        };
        assert_eq!(s.hull.len(), 4);
        let (u0, u1) = s.span(15.0, 640);
        assert!(u0 <= 10 && u1 >= 21 && u0 >= 8 && u1 <= 23, "{u0} {u1}");
        assert_eq!(s.span(30.0, 640), (0, 0));
    }
}
