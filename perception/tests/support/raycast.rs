//! A small ray-casting depth camera for tests: boxes and cylinders standing on a table top
//! above a floor, seen by a Kinect-like sensor (disparity quantised to 1/8 pixel, so the depth
//! step grows with z²; a little disparity noise; pixels at depth edges dropped at random).

use interfaces::{DepthFrame, Intrinsics, Pose};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A solid standing on the table top.
#[derive(Debug, Clone, Copy)]
pub enum Solid {
    /// A box `length × width × height` centred at `(x, y)`, turned by `yaw_rad`.
    Box {
        x: f64,
        y: f64,
        yaw_rad: f64,
        length: f64,
        width: f64,
        height: f64,
    },
    /// A vertical cylinder.
    Cylinder {
        x: f64,
        y: f64,
        radius: f64,
        height: f64,
    },
}

impl Solid {
    /// Centre of the solid, base frame, for a table top at `table_m`.
    #[allow(dead_code)] // Not every test crate that includes this module uses it.
    pub fn centre(&self, table_m: f64) -> [f64; 3] {
        match *self {
            Solid::Box { x, y, height, .. } | Solid::Cylinder { x, y, height, .. } => {
                [x, y, table_m + height / 2.0]
            }
        }
    }

    /// Extents `[long side, short side, height]`.
    #[allow(dead_code)]
    pub fn extents(&self) -> [f64; 3] {
        match *self {
            Solid::Box {
                length,
                width,
                height,
                ..
            } => [length.max(width), length.min(width), height],
            Solid::Cylinder { radius, height, .. } => [2.0 * radius, 2.0 * radius, height],
        }
    }

    /// Distance along the ray `o + t·d` to the solid's surface, for a table top at `table_m`.
    fn hit(&self, o: Vector3<f64>, d: Vector3<f64>, table_m: f64) -> Option<f64> {
        match *self {
            Solid::Box {
                x,
                y,
                yaw_rad,
                length,
                width,
                height,
            } => {
                let r = Rotation3::from_axis_angle(&Vector3::z_axis(), -yaw_rad);
                let lo = r * (o - Vector3::new(x, y, table_m + height / 2.0));
                let ld = r * d;
                let half = [length / 2.0, width / 2.0, height / 2.0];
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for a in 0..3 {
                    if ld[a].abs() < 1e-12 {
                        if lo[a].abs() > half[a] {
                            return None;
                        }
                        continue;
                    }
                    let (ta, tb) = ((-half[a] - lo[a]) / ld[a], (half[a] - lo[a]) / ld[a]);
                    t0 = t0.max(ta.min(tb));
                    t1 = t1.min(ta.max(tb));
                }
                (t0 <= t1 && t0 > 0.0).then_some(t0)
            }
            Solid::Cylinder {
                x,
                y,
                radius,
                height,
            } => {
                let (top, bottom) = (table_m + height, table_m);
                let mut best: Option<f64> = None;
                let (ox, oy) = (o.x - x, o.y - y);
                let a = d.x * d.x + d.y * d.y;
                let b = 2.0 * (ox * d.x + oy * d.y);
                let c = ox * ox + oy * oy - radius * radius;
                let disc = b * b - 4.0 * a * c;
                if a > 1e-12 && disc >= 0.0 {
                    let t = (-b - disc.sqrt()) / (2.0 * a);
                    let z = o.z + t * d.z;
                    if t > 0.0 && z >= bottom && z <= top {
                        best = Some(t);
                    }
                }
                if d.z.abs() > 1e-12 {
                    let t = (top - o.z) / d.z;
                    let p = o + d * t;
                    if t > 0.0 && (p.x - x).powi(2) + (p.y - y).powi(2) <= radius * radius {
                        best = Some(best.map_or(t, |b: f64| b.min(t)));
                    }
                }
                best
            }
        }
    }
}

/// A table-top scene and the camera looking at it.
#[derive(Debug, Clone)]
pub struct TableScene {
    /// Height of the table top, metres.
    pub table_m: f64,
    /// The table top's extent `[x_min, x_max, y_min, y_max]` in the base frame.
    pub table_xy: [f64; 4],
    /// Objects on it.
    pub solids: Vec<Solid>,
    /// Camera height above the floor, metres.
    pub camera_height_m: f64,
    /// Camera pitch below horizontal, radians.
    pub pitch_rad: f64,
}

impl TableScene {
    /// The tests' table: top at 0.74 m over `x` 0.35–1.3 m, `y` ±0.7 m, seen by a camera 1.35 m
    /// high pitched 45° down, with `solids` on it.
    pub fn dining_table(solids: Vec<Solid>) -> Self {
        TableScene {
            table_m: 0.74,
            table_xy: [0.35, 1.3, -0.7, 0.7],
            camera_height_m: 1.35,
            pitch_rad: 45f64.to_radians(),
            solids,
        }
    }

    /// Pose of the camera's optical frame in the base frame: at `(0, 0, height)`, looking along
    /// +x, pitched down.
    pub fn t_base_camera(&self) -> Pose {
        let (s, c) = self.pitch_rad.sin_cos();
        let z_cam = Vector3::new(c, 0.0, -s);
        let x_cam = Vector3::new(0.0, -1.0, 0.0);
        let y_cam = z_cam.cross(&x_cam);
        let m = Matrix3::from_columns(&[x_cam, y_cam, z_cam]);
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
        Pose::from_isometry(&Isometry3::from_parts(
            Translation3::new(0.0, 0.0, self.camera_height_m),
            rotation,
        ))
    }

    /// Renders a `width × height` depth frame with Kinect-like noise from `seed`.
    pub fn render(&self, width: u32, height: u32, seed: u64) -> DepthFrame {
        let intr = Intrinsics::kinect(width, height);
        let pose = self.t_base_camera();
        let iso = pose.to_isometry();
        let o = iso.translation.vector;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (w, h) = (width as usize, height as usize);
        let mut depth = vec![0.0f64; w * h];
        for r in 0..h {
            for c in 0..w {
                let ray_cam = Vector3::new(
                    (c as f64 - intr.cx) / intr.fx,
                    (r as f64 - intr.cy) / intr.fy,
                    1.0,
                );
                let d = iso.rotation * ray_cam;
                depth[r * w + c] = self.cast(o, d).unwrap_or(0.0);
            }
        }
        // Kinect-like disparity at the native 640-wide resolution: baseline 7.5 cm, quantised to
        // 1/8 pixel, 0.05 px noise.
        let fb = 525.0 * 0.075;
        let mut mm = vec![0u16; w * h];
        for i in 0..w * h {
            let z = depth[i];
            if z <= 0.0 {
                continue;
            }
            let noise: f64 = rng.random_range(-0.087..0.087); // uniform, σ = 0.05 px
            let disparity = ((fb / z + noise) * 8.0).round() / 8.0;
            if disparity > 0.0 {
                mm[i] = ((fb / disparity) * 1000.0).round().min(65535.0) as u16;
            }
        }
        // The sensor loses half of its native (640-wide) pixels next to a depth jump of more than
        // 3 cm; a coarser image's pixel covers several native ones, so it is lost less often.
        let p_drop = 0.5 * (f64::from(width) / 640.0).min(1.0);
        let jump = |a: f64, b: f64| (a - b).abs() > 0.03;
        let mut out = mm.clone();
        for r in 1..h - 1 {
            for c in 1..w - 1 {
                let i = r * w + c;
                let z = depth[i];
                let edge = [i - 1, i + 1, i - w, i + w]
                    .iter()
                    .any(|&j| jump(z, depth[j]));
                if edge && rng.random_bool(p_drop) {
                    out[i] = 0;
                }
            }
        }
        DepthFrame::from_depth_mm(width, height, &out, intr, pose)
    }

    fn cast(&self, o: Vector3<f64>, d: Vector3<f64>) -> Option<f64> {
        let mut best: Option<f64> = None;
        let mut take = |t: Option<f64>| {
            if let Some(t) = t {
                best = Some(best.map_or(t, |b| b.min(t)));
            }
        };
        for solid in &self.solids {
            take(solid.hit(o, d, self.table_m));
        }
        if d.z < 0.0 {
            let t = (self.table_m - o.z) / d.z;
            let p = o + d * t;
            let [x0, x1, y0, y1] = self.table_xy;
            if p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1 {
                take(Some(t));
            }
            take(Some(-o.z / d.z));
        }
        best
    }
}
