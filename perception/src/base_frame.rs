//! The base frame (z up) the scene is segmented in, and how it is found.
//!
//! With a camera pose (`t_base_camera` of a robot frame) the base frame is the robot's. Files
//! carry no pose: then "up" is taken as given (`--up X,Y,Z`, in the camera frame) or estimated as
//! the mean direction of the dominant cluster of surface normals, and the *estimated base frame*
//! has its origin at the camera's optical centre, z up, x the camera's viewing direction
//! projected onto the horizontal plane, y = z × x (to the left). Heights in that frame are
//! negative below the camera.

use interfaces::Pose;
use nalgebra::{Matrix3, Vector3};

use crate::normals::Normals;

/// How the camera is placed relative to the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orientation {
    /// The camera's pose in the base frame is known (robot frames).
    Pose(Pose),
    /// "Up" in the camera's optical frame is known (need not be unit length).
    Up([f64; 3]),
    /// Estimate "up" from the dominant cluster of surface normals.
    Estimate,
}

/// How the base frame was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpSource {
    /// From the camera pose.
    Pose,
    /// Given by the caller.
    Given,
    /// Estimated from the normals.
    Estimated,
}

/// A rigid transform from the camera optical frame into the base frame, in `f32` for the hot
/// loops: `p_base = rotation · p_camera + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseFrame {
    /// Rows of the rotation base ← camera.
    pub rotation: [[f32; 3]; 3],
    /// Position of the camera in the base frame, metres.
    pub translation: [f32; 3],
    /// Where the frame came from.
    pub source: UpSource,
}

/// Why "up" could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UpError {
    /// The given up vector is zero or not finite.
    #[error("up vector {0:?} is not usable; give three finite numbers, not all zero, e.g. 0,-1,0")]
    BadUp([f64; 3]),
    /// Too few normals point within 70° of the image's up direction to estimate "up".
    #[error(
        "cannot estimate up: {found} normals within 70° of the image's up direction, need {needed}; give --up X,Y,Z"
    )]
    TooFewNormals {
        /// Normals found in the cone.
        found: usize,
        /// Normals needed.
        needed: usize,
    },
}

impl BaseFrame {
    /// The base frame of a camera pose.
    pub fn from_pose(t_base_camera: &Pose) -> Self {
        let iso = t_base_camera.to_isometry();
        let m = iso.rotation.to_rotation_matrix();
        let t = iso.translation.vector;
        BaseFrame {
            rotation: rows_f32(m.matrix()),
            translation: [t.x as f32, t.y as f32, t.z as f32],
            source: UpSource::Pose,
        }
    }

    /// The estimated base frame for `up` given in the camera frame (see the module docs).
    pub fn from_up(up_camera: [f64; 3], source: UpSource) -> Result<Self, UpError> {
        let up = Vector3::from(up_camera);
        let norm = up.norm();
        if !norm.is_finite() || norm < 1e-9 {
            return Err(UpError::BadUp(up_camera));
        }
        let z = up / norm;
        // Viewing direction projected onto the horizontal plane; the camera's x axis (to the
        // right) when looking straight down or up.
        let forward = Vector3::z();
        let mut x = forward - z * z.dot(&forward);
        if x.norm() < 1e-6 {
            let right = Vector3::x();
            x = right - z * z.dot(&right);
        }
        let x = x.normalize();
        let y = z.cross(&x);
        let m = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
        Ok(BaseFrame {
            rotation: rows_f32(&m),
            translation: [0.0; 3],
            source,
        })
    }

    /// Finds the base frame for `orientation`, estimating "up" from `normals` when asked to.
    pub fn resolve(orientation: Orientation, normals: &Normals) -> Result<Self, UpError> {
        Self::resolve_with(orientation, normals, &mut UpEstimator::default())
    }

    /// [`resolve`](Self::resolve) with the buffers of `up` (kept between frames).
    pub fn resolve_with(
        orientation: Orientation,
        normals: &Normals,
        up: &mut UpEstimator,
    ) -> Result<Self, UpError> {
        match orientation {
            Orientation::Pose(pose) => Ok(Self::from_pose(&pose)),
            Orientation::Up(up) => Self::from_up(up, UpSource::Given),
            Orientation::Estimate => Self::from_up(up.estimate(normals)?, UpSource::Estimated),
        }
    }

    /// Transforms a camera-frame point into the base frame.
    #[inline]
    pub fn point_to_base(&self, p: [f32; 3]) -> [f32; 3] {
        let r = &self.rotation;
        let t = &self.translation;
        [
            r[0][0] * p[0] + r[0][1] * p[1] + r[0][2] * p[2] + t[0],
            r[1][0] * p[0] + r[1][1] * p[1] + r[1][2] * p[2] + t[1],
            r[2][0] * p[0] + r[2][1] * p[1] + r[2][2] * p[2] + t[2],
        ]
    }

    /// Rotates a camera-frame direction into the base frame.
    #[inline]
    pub fn direction_to_base(&self, v: [f32; 3]) -> [f32; 3] {
        let r = &self.rotation;
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    }

    /// Transforms a base-frame point back into the camera frame.
    pub fn point_to_camera(&self, p: [f32; 3]) -> [f32; 3] {
        let r = &self.rotation;
        let d = [
            p[0] - self.translation[0],
            p[1] - self.translation[1],
            p[2] - self.translation[2],
        ];
        [
            r[0][0] * d[0] + r[1][0] * d[1] + r[2][0] * d[2],
            r[0][1] * d[0] + r[1][1] * d[1] + r[2][1] * d[2],
            r[0][2] * d[0] + r[1][2] * d[1] + r[2][2] * d[2],
        ]
    }

    /// "Up" (the base frame's z axis) expressed in the camera frame.
    pub fn up_in_camera(&self) -> [f32; 3] {
        self.rotation[2]
    }
}

fn rows_f32(m: &Matrix3<f64>) -> [[f32; 3]; 3] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)] as f32))
}

/// Cosine of the widest angle between a candidate "up" normal and the image's up (−y).
const CONE_COS: f32 = 0.342; // cos 70°
/// Histogram cell size over the normal's (x, z) components.
const BIN: f32 = 0.04;
/// Cosine of the angle within which normals join the dominant cluster's mean (8°).
const CLUSTER_COS: f32 = 0.990;
/// Every how many-th normal of the cone goes into the histogram.
const HISTOGRAM_STEP: usize = 2;
/// Normals sampled, at most: the grid's stride is the smallest that keeps to it.
const SAMPLED: usize = 8_000;
/// Fewest normals the dominant cluster must have (among the ≤ 8 000 sampled).
const MIN_CLUSTER: usize = 100;

/// Estimates "up" in the camera frame from at most 8 000 normals sampled on a regular grid (4 800
/// at 640x480 and at 160x120; the mean of thousands of normals varies by hundredths of a
/// degree, and the plane is fitted to all its inliers afterwards): the
/// mean of the dominant cluster of normals among those
/// within 70° of the image's up direction (−y: a camera is upright within that), found as the
/// fullest cell of a histogram over the x and z components of every second of them (3×3
/// smoothed) and refined by three mean-shift steps over all the normals within 8° of the current
/// mean (branch-free sums in `f32` lanes, blocks added in `f64`).
///
/// Normals are oriented to the camera, so a surface the camera looks down on yields its upward
/// normal; a wall facing the camera lies about 90° from −y and falls outside the cone.
pub fn estimate_up(normals: &Normals) -> Result<[f64; 3], UpError> {
    UpEstimator::default().estimate(normals)
}

/// [`estimate_up`] with its buffers kept between frames (no allocation once warmed up).
#[derive(Debug, Default)]
pub struct UpEstimator {
    /// The normals in the cone, structure of arrays; the first `found` of each are valid.
    cone: [Vec<f32>; 3],
}

impl UpEstimator {
    /// The up direction in the camera frame, as [`estimate_up`] finds it.
    pub fn estimate(&mut self, normals: &Normals) -> Result<[f64; 3], UpError> {
        estimate_up_into(&mut self.cone, normals)
    }
}

#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn estimate_up_into(buffers: &mut [Vec<f32>; 3], normals: &Normals) -> Result<[f64; 3], UpError> {
    const SIDE: usize = (2.0 / BIN) as usize + 1;
    let cell = |v: f32| (((v + 1.0) * (1.0 / BIN)) as usize).min(SIDE - 1);
    // Every `stride`-th pixel of every `stride`-th row.
    let (width, height) = (normals.width(), normals.height());
    let stride = ((width * height) as f64 / SAMPLED as f64)
        .sqrt()
        .ceil()
        .max(1.0) as usize;
    let (nx, ny, nz) = (normals.nx(), normals.ny(), normals.nz());
    // The normals in the cone, structure of arrays, gathered branch-free: every sampled normal
    // is written at the cursor, which moves past it only when it lies in the cone.
    let capacity = width.div_ceil(stride) * height.div_ceil(stride) + 1;
    // Grown, never cleared: every slot up to the cursor is written before it is read.
    for buffer in buffers.iter_mut() {
        if buffer.len() < capacity {
            buffer.resize(capacity, 0.0);
        }
    }
    let mut found = 0usize;
    {
        let [cx, cy, cz] = buffers;
        let (cx, cy, cz) = (
            &mut cx[..capacity],
            &mut cy[..capacity],
            &mut cz[..capacity],
        );
        for r in (0..height).step_by(stride) {
            let row = r * width..((r + 1) * width).min(nx.len()).min(ny.len()).min(nz.len());
            let (rx, ry, rz) = (&nx[row.clone()], &ny[row.clone()], &nz[row]);
            let mut c = 0;
            while c < rx.len() && c < ry.len() && c < rz.len() && found < capacity {
                let (x, y, z) = (rx[c], ry[c], rz[c]);
                (cx[found], cy[found], cz[found]) = (x, y, z);
                // NaN fails the comparison.
                found += usize::from(-y > CONE_COS);
                c += stride;
            }
        }
    }
    let cone: [&[f32]; 3] = [0, 1, 2].map(|a| &buffers[a][..found]);
    // The histogram only seeds the mean shift: every second normal of the cone suffices.
    let mut histogram = [[0u32; SIDE]; SIDE];
    for (&x, &z) in cone[0].iter().zip(cone[2]).step_by(HISTOGRAM_STEP) {
        histogram[cell(z)][cell(x)] += 1;
    }
    if cone[0].len() < MIN_CLUSTER {
        return Err(UpError::TooFewNormals {
            found: cone[0].len(),
            needed: MIN_CLUSTER,
        });
    }
    let (bz, bx) = fullest_cell(&histogram);
    let centre = |k: usize| (k as f32 + 0.5) * BIN - 1.0;
    let (bz, bx) = (centre(bz), centre(bx));
    let by = -(1.0 - bx * bx - bz * bz).max(0.0).sqrt();
    let mut mean = [bx, by, bz];
    let mut support = 0usize;
    for _ in 0..3 {
        let (sum, count) = sum_within(cone, mean);
        support = count;
        let norm = (sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]).sqrt();
        if support == 0 || norm == 0.0 {
            break;
        }
        mean = sum.map(|v| (v / norm) as f32);
    }
    if support < MIN_CLUSTER {
        return Err(UpError::TooFewNormals {
            found: support,
            needed: MIN_CLUSTER,
        });
    }
    Ok(mean.map(f64::from))
}

/// The sum and the number of the unit vectors `cone` (structure of arrays) within the angle
/// `acos(CLUSTER_COS)` of `mean`: branch-free blocks of `f32` lanes, each block's sum added in
/// `f64`.
#[inline(always)]
fn sum_within(cone: [&[f32]; 3], mean: [f32; 3]) -> ([f64; 3], usize) {
    const LANES: usize = 8;
    const BLOCK: usize = 64 * LANES;
    let n = cone[0].len().min(cone[1].len()).min(cone[2].len());
    let (xs, ys, zs) = (&cone[0][..n], &cone[1][..n], &cone[2][..n]);
    let weight = |x: f32, y: f32, z: f32| {
        f32::from(u8::from(
            x * mean[0] + y * mean[1] + z * mean[2] > CLUSTER_COS,
        ))
    };
    let mut total = [0.0f64; 4];
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        let (bx, by, bz) = (&xs[start..end], &ys[start..end], &zs[start..end]);
        // Sums of x, y, z and the count, per lane.
        let mut sums = [[0.0f32; LANES]; 4];
        let whole = bx.len() / LANES * LANES;
        for ((cx, cy), cz) in bx[..whole]
            .chunks_exact(LANES)
            .zip(by[..whole].chunks_exact(LANES))
            .zip(bz[..whole].chunks_exact(LANES))
        {
            for l in 0..LANES {
                let w = weight(cx[l], cy[l], cz[l]);
                sums[0][l] += w * cx[l];
                sums[1][l] += w * cy[l];
                sums[2][l] += w * cz[l];
                sums[3][l] += w;
            }
        }
        for k in whole..bx.len() {
            let w = weight(bx[k], by[k], bz[k]);
            sums[0][0] += w * bx[k];
            sums[1][0] += w * by[k];
            sums[2][0] += w * bz[k];
            sums[3][0] += w;
        }
        for (t, lanes) in total.iter_mut().zip(&sums) {
            *t += lanes.iter().map(|&v| f64::from(v)).sum::<f64>();
        }
    }
    ([total[0], total[1], total[2]], total[3] as usize)
}

/// The cell `(row, col)` whose 3×3 neighbourhood holds the most counts (from a summed-area
/// table of the histogram).
fn fullest_cell<const SIDE: usize>(histogram: &[[u32; SIDE]; SIDE]) -> (usize, usize) {
    let mut area = [[0u32; SIDE]; SIDE];
    for r in 0..SIDE {
        let mut row = 0u32;
        for c in 0..SIDE {
            row += histogram[r][c];
            area[r][c] = row + if r > 0 { area[r - 1][c] } else { 0 };
        }
    }
    // Sum over rows r0..=r1, cols c0..=c1.
    let sum = |r0: usize, r1: usize, c0: usize, c1: usize| {
        let at = |r: Option<usize>, c: Option<usize>| match (r, c) {
            (Some(r), Some(c)) => area[r][c],
            _ => 0,
        };
        let (rb, cb) = (r0.checked_sub(1), c0.checked_sub(1));
        at(Some(r1), Some(c1)) + at(rb, cb) - at(rb, Some(c1)) - at(Some(r1), cb)
    };
    let mut best = (0u32, 0usize, 0usize);
    for r in 1..SIDE - 1 {
        for c in 1..SIDE - 1 {
            let s = sum(r - 1, r + 1, c - 1, c + 1);
            if s > best.0 {
                best = (s, r, c);
            }
        }
    }
    (best.1, best.2)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::cloud::{DepthRange, OrganizedCloud};
    use crate::normals::{IntegralNormals, NormalParams};
    use interfaces::Intrinsics;

    #[test]
    fn pose_frame_round_trips_points() {
        let pose = Pose::from_xyz_rpy([0.1, -0.2, 1.3], -2.0, 0.1, 0.4);
        let f = BaseFrame::from_pose(&pose);
        let p = [0.3, -0.1, 1.2];
        let back = f.point_to_camera(f.point_to_base(p));
        for k in 0..3 {
            assert!((back[k] - p[k]).abs() < 1e-5);
        }
        let iso = pose.to_isometry();
        let expect = iso * nalgebra::Point3::new(0.3, -0.1, 1.2);
        let got = f.point_to_base(p);
        assert!((f64::from(got[2]) - expect.z).abs() < 1e-5);
    }

    #[test]
    fn up_frame_is_right_handed_and_z_is_up() {
        let f = BaseFrame::from_up([0.0, -2.0, -1.0], UpSource::Given).unwrap();
        let up = f.direction_to_base([0.0, -2.0 / 5f32.sqrt(), -1.0 / 5f32.sqrt()]);
        assert!((up[2] - 1.0).abs() < 1e-6 && up[0].abs() < 1e-6);
        // The viewing direction maps onto +x (and down).
        let fwd = f.direction_to_base([0.0, 0.0, 1.0]);
        assert!(fwd[0] > 0.0 && fwd[1].abs() < 1e-6 && fwd[2] < 0.0);
        let r = f.rotation;
        let x = Vector3::new(r[0][0], r[0][1], r[0][2]);
        let y = Vector3::new(r[1][0], r[1][1], r[1][2]);
        let z = Vector3::new(r[2][0], r[2][1], r[2][2]);
        assert!((x.cross(&y) - z).norm() < 1e-6);
        assert!(BaseFrame::from_up([0.0; 3], UpSource::Given).is_err());
        assert!(BaseFrame::from_up([f64::NAN, 1.0, 0.0], UpSource::Given).is_err());
    }

    /// A camera 1 m above a floor, pitched down by 40°, with a wall 2.5 m ahead filling the top.
    fn floor_and_wall(width: usize, height: usize) -> (OrganizedCloud, [f64; 3]) {
        let intr = Intrinsics::kinect(width as u32, height as u32);
        let pitch = 40f64.to_radians();
        // Up in the camera frame, camera pitched down: (0, −cos, −sin).
        let up = [0.0, -pitch.cos(), -pitch.sin()];
        let forward_h = [0.0, -pitch.sin(), pitch.cos()]; // horizontal viewing direction
        let depth: Vec<u16> = (0..width * height)
            .map(|i| {
                let (r, c) = ((i / width) as f64, (i % width) as f64);
                let ray = [(c - intr.cx) / intr.fx, (r - intr.cy) / intr.fy, 1.0];
                let dot = |a: [f64; 3]| a[0] * ray[0] + a[1] * ray[1] + a[2] * ray[2];
                // Floor: up · p = −1; wall: forward_h · p = 2.5.
                let t_floor = if dot(up) < 0.0 {
                    -1.0 / dot(up)
                } else {
                    f64::INFINITY
                };
                let t_wall = if dot(forward_h) > 0.0 {
                    2.5 / dot(forward_h)
                } else {
                    f64::INFINITY
                };
                (t_floor.min(t_wall) * 1000.0).min(60000.0) as u16
            })
            .collect();
        let cloud =
            OrganizedCloud::from_depth(width, height, &depth, 1000.0, &intr, DepthRange::default())
                .unwrap();
        (cloud, up)
    }

    #[test]
    fn up_is_the_floor_normal_not_the_wall() {
        let (cloud, up) = floor_and_wall(160, 120);
        let mut normals = Normals::default();
        IntegralNormals::new().estimate(&cloud, &NormalParams::for_width(160), &mut normals);
        let est = estimate_up(&normals).unwrap();
        let dot: f64 = (0..3).map(|k| est[k] * up[k]).sum();
        assert!(dot > 0.9995, "{est:?} vs {up:?}");
    }

    #[test]
    fn no_normals_is_an_error() {
        let normals = Normals::default();
        assert!(matches!(
            estimate_up(&normals),
            Err(UpError::TooFewNormals { found: 0, .. })
        ));
    }
}
