//! The ray-cast depth renderer's inner loop: every body part is cast only against the pixels
//! inside the screen rectangle of its bounding box, with each ray in the part's local frame.

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Mat3, Pose as Iso, Vector};
use parry3d::query::Ray;

use crate::world::World;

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
pub fn pixel_rays(width: u32, height: u32, fx: f32, fy: f32, cx: f32, cy: f32) -> (Vec<f32>, Vec<f32>) {
    let xs = (0..width).map(|u| (u as f32 - cx) / fx).collect();
    let ys = (0..height).map(|v| (v as f32 - cy) / fy).collect();
    (xs, ys)
}

/// The screen rectangle `[u0, u1) × [v0, v1)` that a map-frame box covers, or `None` when it
/// is entirely behind the camera or outside the image.
fn screen_rect(aabb: &Aabb, t_map_camera: &Iso, intr: [f32; 4], width: u32, height: u32) -> Option<[u32; 4]> {
    let [fx, fy, cx, cy] = intr;
    let (mut u0, mut v0, mut u1, mut v1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    let mut any_front = false;
    let mut clipped = false;
    for i in 0..8 {
        let corner = Vector::new(
            if i & 1 == 0 { aabb.mins.x } else { aabb.maxs.x },
            if i & 2 == 0 { aabb.mins.y } else { aabb.maxs.y },
            if i & 4 == 0 { aabb.mins.z } else { aabb.maxs.z },
        );
        let c = t_map_camera.inverse_transform_point(corner);
        if c.z < NEAR_M {
            clipped = true;
            continue;
        }
        any_front = true;
        let (u, v) = (fx * c.x / c.z + cx, fy * c.y / c.z + cy);
        u0 = u0.min(u);
        u1 = u1.max(u);
        v0 = v0.min(v);
        v1 = v1.max(v);
    }
    if !any_front {
        return None;
    }
    if clipped {
        return Some([0, 0, width, height]);
    }
    let clamp = |x: f32, hi: u32| x.clamp(0.0, hi as f32) as u32;
    let r = [clamp(u0.floor(), width), clamp(v0.floor(), height), clamp(u1.ceil() + 1.0, width), clamp(v1.ceil() + 1.0, height)];
    (r[0] < r[2] && r[1] < r[3]).then_some(r)
}

/// Casts every pixel's ray against the floor and every body of the world.
pub fn cast_image(world: &World, t_map_camera: &Iso, intr: [f32; 4], width: u32, height: u32) -> RayImage {
    let n = (width * height) as usize;
    let mut img = RayImage { width, height, depth_m: vec![f32::INFINITY; n], cos_incidence: vec![0.0; n], ids: vec![0; n] };
    let [fx, fy, cx, cy] = intr;
    let (xs, ys) = pixel_rays(width, height, fx, fy, cx, cy);
    cast_floor(&mut img, t_map_camera, &xs, &ys);
    let r_cam = Mat3::from_quat(t_map_camera.rotation);
    for (id, body) in world.bodies.iter().enumerate() {
        let Some(rect) = screen_rect(&body.aabb(), t_map_camera, intr, width, height) else {
            continue;
        };
        for part in &body.parts {
            let pose = body.part_pose(part);
            let Some(prect) = screen_rect(&part.shape.compute_aabb(&pose), t_map_camera, intr, width, height) else {
                continue;
            };
            let rect = [rect[0].max(prect[0]), rect[1].max(prect[1]), rect[2].min(prect[2]), rect[3].min(prect[3])];
            let origin = pose.inverse_transform_point(t_map_camera.translation);
            let m = Mat3::from_quat(pose.rotation.inverse()) * r_cam;
            let tag = u16::try_from(id + 1).unwrap_or(FLOOR_ID - 1);
            for v in rect[1]..rect[3] {
                let row = (v * width) as usize;
                let y = ys[v as usize];
                let base = m.col(1) * y + m.col(2);
                for u in rect[0]..rect[2] {
                    let k = row + u as usize;
                    let dir = base + m.col(0) * xs[u as usize];
                    let ray = Ray::new(origin, dir);
                    if let Some(hit) = part.shape.cast_local_ray_and_get_normal(&ray, img.depth_m[k].min(FAR_M), true) {
                        img.depth_m[k] = hit.time_of_impact;
                        img.cos_incidence[k] = (hit.normal.dot(dir) / dir.length()).abs();
                        img.ids[k] = tag;
                    }
                }
            }
        }
    }
    img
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
