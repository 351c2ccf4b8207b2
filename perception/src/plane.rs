//! The horizontal support plane: points with vertical normals in a region of interest, RANSAC
//! constrained by the normals, least-squares refinement.
//!
//! Candidates are the pixels whose normal (in the base frame) lies within `max_normal_angle_deg`
//! of vertical and whose point lies inside the [`RegionOfInterest`]. RANSAC draws three
//! candidates per hypothesis from a seeded ChaCha generator (same input, same plane), rejects
//! hypotheses whose normal is not within the same angle of vertical, and scores the rest on a
//! fixed random subset of the candidates ("efficient RANSAC": the score of a hypothesis costs a
//! bounded number of tests, whatever the image size): a candidate supports a hypothesis when it
//! lies within `inlier_distance_m` of it and its own normal agrees within the angle. The best
//! hypothesis's inliers among all candidates are then fitted by least squares (the plane through
//! their centroid normal to the direction of least variance; selection and moments in one
//! branch-free pass), and the refined plane's inliers are the result. Everything runs in the
//! camera frame (the base frame enters as "up" and the region test), so no point is transformed;
//! only the final plane is.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::base_frame::BaseFrame;
use crate::cloud::OrganizedCloud;
use crate::normals::Normals;

/// The part of the scene the support plane is searched in, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionOfInterest {
    /// Lowest plane height considered, metres (base frame z).
    pub min_height_m: f32,
    /// Highest plane height considered, metres.
    pub max_height_m: f32,
    /// Largest horizontal distance from the base origin, metres.
    pub max_distance_m: f32,
}

impl RegionOfInterest {
    /// For a robot whose base frame is on the floor: tables and shelves 0.2–1.5 m high within
    /// 2.5 m.
    pub fn robot() -> Self {
        RegionOfInterest {
            min_height_m: 0.2,
            max_height_m: 1.5,
            max_distance_m: 2.5,
        }
    }

    /// For the estimated frame of a file without pose (origin at the camera): any support
    /// 0.1–3 m below the camera within 1.5 m (an arm's reach from where the robot would stand).
    pub fn below_camera() -> Self {
        RegionOfInterest {
            min_height_m: -3.0,
            max_height_m: -0.1,
            max_distance_m: 1.5,
        }
    }
}

/// Parameters of the plane search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneParams {
    /// Largest angle between a candidate's normal (and the plane's) and vertical, degrees.
    pub max_normal_angle_deg: f32,
    /// Largest distance of an inlier from the plane, metres.
    pub inlier_distance_m: f32,
    /// Most RANSAC hypotheses drawn; fewer when the best one's support makes it unlikely, at
    /// `confidence`, that a better one remains (the usual adaptive stopping rule).
    pub iterations: u32,
    /// Probability of having drawn one all-inlier sample when stopping early.
    pub confidence: f64,
    /// Candidates each hypothesis is scored on.
    pub score_sample: usize,
    /// Fewest inliers a plane needs, as a fraction of the image's pixels.
    pub min_inlier_fraction: f32,
    /// Seed of the hypothesis generator.
    pub seed: u64,
}

impl Default for PlaneParams {
    fn default() -> Self {
        PlaneParams {
            max_normal_angle_deg: 15.0,
            inlier_distance_m: 0.015,
            iterations: 200,
            confidence: 0.999,
            score_sample: 1000,
            min_inlier_fraction: 0.005,
            seed: 7,
        }
    }
}

/// A fitted plane `normal · p = offset_m` in the base frame and its inliers.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFit {
    /// Unit normal, pointing up (positive z).
    pub normal: [f64; 3],
    /// Offset along the normal, metres: the plane's height at the origin for a level plane.
    pub offset_m: f64,
    /// Row-major pixel indices of the inliers.
    pub inlier_pixels: Vec<u32>,
    /// Candidates (vertical normals in the region of interest) the search started from.
    pub candidates: usize,
}

impl PlaneFit {
    /// Signed height of a base-frame point above the plane, metres.
    #[inline]
    pub fn height_of(&self, p: [f32; 3]) -> f64 {
        self.normal[0] * f64::from(p[0])
            + self.normal[1] * f64::from(p[1])
            + self.normal[2] * f64::from(p[2])
            - self.offset_m
    }

    /// Height of the plane below the base-frame point `(x, y)`, metres.
    pub fn z_at(&self, x: f64, y: f64) -> f64 {
        (self.offset_m - self.normal[0] * x - self.normal[1] * y) / self.normal[2]
    }
}

/// Why no plane was found; the text goes into the scene's `note`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoPlane {
    /// Too few points with vertical normals inside the region of interest.
    #[error(
        "no plane in view: {found} points with a vertical normal in the region of interest, need {needed}"
    )]
    TooFewCandidates {
        /// Candidates found.
        found: usize,
        /// Candidates needed.
        needed: usize,
    },
    /// The best plane has too few inliers.
    #[error("no plane in view: the best horizontal plane has {found} inliers, need {needed}")]
    TooFewInliers {
        /// Inliers of the best plane.
        found: usize,
        /// Inliers needed.
        needed: usize,
    },
}

/// Plane search with reusable candidate buffers.
///
/// The search runs in the camera frame: the candidates keep their camera coordinates and
/// normals, and the base frame enters through "up" (the base z axis in the camera frame) and
/// the region-of-interest test; only the final plane is turned into the base frame. Distances
/// and angles do not change under the rotation, so this is the same search without a transform
/// per point.
#[derive(Debug, Default)]
pub struct PlaneFinder {
    /// The candidates' camera-frame points and normals, column by column: the first `found`
    /// entries, then NaN to a whole group of `LANES`, then stale values.
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    normal_x: Vec<f32>,
    normal_y: Vec<f32>,
    normal_z: Vec<f32>,
    /// Pixel indices of the candidates (the first `found` entries are valid).
    pixel: Vec<u32>,
    /// Number of candidates.
    found: usize,
    sample: Vec<u32>,
    /// Per pixel of a block: candidate (1) or not (0).
    mask: Vec<u8>,
}

/// A plane hypothesis `n · p = d` in `f32` (camera frame).
#[derive(Debug, Clone, Copy)]
struct Hypothesis {
    n: [f32; 3],
    d: f32,
}

/// Pixels whose candidate test is computed in one vectorisable loop before they are compacted
/// (and candidates whose `f32` moments are summed before they are added in `f64`).
const BLOCK: usize = 256;

/// Candidates per group of the vectorised moment sums, and pixels per group of the candidates'
/// compaction.
const LANES: usize = 8;

/// A compaction group's masks read as one word when every pixel is a candidate.
const ALL_CANDIDATES: u64 = u64::from_ne_bytes([1; LANES]);

impl PlaneFinder {
    /// A new finder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Finds the horizontal support plane of `cloud` in the base frame `base`.
    pub fn find(
        &mut self,
        cloud: &OrganizedCloud,
        normals: &Normals,
        base: &BaseFrame,
        roi: &RegionOfInterest,
        params: &PlaneParams,
    ) -> Result<PlaneFit, NoPlane> {
        let cos_max = params.max_normal_angle_deg.to_radians().cos();
        collect_candidates(self, cloud, normals, base, roi, cos_max);
        let needed = ((params.min_inlier_fraction * cloud.len() as f32).ceil() as usize).max(3);
        let found = self.found;
        if found < needed {
            return Err(NoPlane::TooFewCandidates { found, needed });
        }
        let up = base.up_in_camera();
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        self.draw_sample(&mut rng, params.score_sample);
        let mut best: Option<(usize, Hypothesis)> = None;
        let mut needed_iterations = params.iterations;
        let mut drawn = 0u32;
        while drawn < needed_iterations {
            drawn += 1;
            let Some(h) = self.hypothesis(&mut rng, up, cos_max) else {
                continue;
            };
            let score = self.score(&h, params.inlier_distance_m, cos_max);
            if best.is_none_or(|(s, _)| score > s) {
                best = Some((score, h));
                let ratio = score as f64 / self.sample.len().max(1) as f64;
                needed_iterations =
                    needed_iterations.min(adaptive_iterations(ratio, params.confidence));
            }
        }
        let Some((_, mut plane)) = best else {
            return Err(NoPlane::TooFewInliers { found: 0, needed });
        };
        // The best hypothesis's inliers among all candidates, fitted by least squares (one
        // pass: selection and moments together); then the refined plane's inliers.
        let moments = inlier_moments(self, &plane, params.inlier_distance_m, cos_max);
        if moments.count >= 3.0 {
            plane = moments.plane(up);
        }
        let mut inlier_pixels = Vec::new();
        select_inliers(
            self,
            &plane,
            params.inlier_distance_m,
            cos_max,
            &mut inlier_pixels,
        );
        if inlier_pixels.len() < needed {
            return Err(NoPlane::TooFewInliers {
                found: inlier_pixels.len(),
                needed,
            });
        }
        // Into the base frame: n_b = R n_c; n_c · p_c = d ⇔ n_b · p_b = d + n_b · t.
        let n = base.direction_to_base(plane.n).map(f64::from);
        let t = base.translation.map(f64::from);
        Ok(PlaneFit {
            normal: n,
            offset_m: f64::from(plane.d) + n[0] * t[0] + n[1] * t[1] + n[2] * t[2],
            inlier_pixels,
            candidates: found,
        })
    }

    #[inline(always)]
    fn columns_mut(&mut self) -> [&mut Vec<f32>; 6] {
        [
            &mut self.x,
            &mut self.y,
            &mut self.z,
            &mut self.normal_x,
            &mut self.normal_y,
            &mut self.normal_z,
        ]
    }

    fn draw_sample(&mut self, rng: &mut ChaCha8Rng, size: usize) {
        let n = self.found;
        self.sample.clear();
        if n <= size {
            self.sample.extend(0..n as u32);
        } else {
            self.sample
                .extend((0..size).map(|_| rng.random_range(0..n) as u32));
        }
    }

    fn point(&self, k: usize) -> [f32; 3] {
        [self.x[k], self.y[k], self.z[k]]
    }

    /// The plane through three random candidates, if it is within the angle of horizontal
    /// (`up`: the base frame's z axis in the camera frame); its normal points up.
    fn hypothesis(&self, rng: &mut ChaCha8Rng, up: [f32; 3], cos_max: f32) -> Option<Hypothesis> {
        let n = self.found;
        let (i, j, k) = (
            rng.random_range(0..n),
            rng.random_range(0..n),
            rng.random_range(0..n),
        );
        if i == j || j == k || i == k {
            return None;
        }
        let (a, b, c) = (self.point(i), self.point(j), self.point(k));
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let cross = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
        if len.is_nan() || len <= 1e-9 {
            return None;
        }
        let upward = cross[0] * up[0] + cross[1] * up[1] + cross[2] * up[2];
        let s = if upward < 0.0 { -1.0 / len } else { 1.0 / len };
        let normal = cross.map(|c| c * s);
        if upward.abs() / len < cos_max {
            return None;
        }
        Some(Hypothesis {
            n: normal,
            d: normal[0] * a[0] + normal[1] * a[1] + normal[2] * a[2],
        })
    }

    #[inline]
    fn supports(&self, h: &Hypothesis, k: usize, distance_m: f32, cos_max: f32) -> bool {
        let dist = h.n[0] * self.x[k] + h.n[1] * self.y[k] + h.n[2] * self.z[k] - h.d;
        let agree =
            h.n[0] * self.normal_x[k] + h.n[1] * self.normal_y[k] + h.n[2] * self.normal_z[k];
        dist.abs() <= distance_m && agree >= cos_max
    }

    fn score(&self, h: &Hypothesis, distance_m: f32, cos_max: f32) -> usize {
        let mut count = 0;
        for &k in &self.sample {
            count += usize::from(self.supports(h, k as usize, distance_m, cos_max));
        }
        count
    }

    /// The candidates' columns in groups of `LANES` (the last one padded with NaN), one group
    /// count for all (which lets the loops over them vectorise).
    #[inline(always)]
    fn columns(&self) -> [&[[f32; LANES]]; 6] {
        let groups = self.found.div_ceil(LANES);
        [
            &self.x,
            &self.y,
            &self.z,
            &self.normal_x,
            &self.normal_y,
            &self.normal_z,
        ]
        .map(|column| {
            let (whole, _) = column.as_chunks::<LANES>();
            &whole[..groups.min(whole.len())]
        })
    }
}

/// Collects the pixels with a vertical normal inside the region of interest, with their
/// camera-frame points and normals.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn collect_candidates(
    finder: &mut PlaneFinder,
    cloud: &OrganizedCloud,
    normals: &Normals,
    base: &BaseFrame,
    roi: &RegionOfInterest,
    cos_max: f32,
) {
    let up = base.up_in_camera();
    let (nx, ny, nz) = (normals.nx(), normals.ny(), normals.nz());
    let (xs, ys, zs) = (cloud.x(), cloud.y(), cloud.z());
    let n = nx
        .len()
        .min(ny.len())
        .min(nz.len())
        .min(xs.len())
        .min(ys.len())
        .min(zs.len());
    let max_d2 = roi.max_distance_m * roi.max_distance_m;
    let (r, t) = (&base.rotation, &base.translation);
    // The buffers keep their length between frames (no clearing): every slot up to the
    // cursor is written before it is read.
    if finder.pixel.len() < n + LANES {
        finder.pixel.resize(n + LANES, 0);
    }
    for column in finder.columns_mut() {
        if column.len() < n + LANES {
            column.resize(n + LANES, f32::NAN);
        }
    }
    finder.mask.clear();
    finder.mask.resize(BLOCK, 0);
    let mut found = 0usize;
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        let len = end - start;
        let (bx, by, bz) = (&xs[start..end], &ys[start..end], &zs[start..end]);
        let (bnx, bny, bnz) = (&nx[start..end], &ny[start..end], &nz[start..end]);
        let mask = &mut finder.mask[..len];
        for k in 0..len {
            let vertical = up[0] * bnx[k] + up[1] * bny[k] + up[2] * bnz[k];
            let p = [bx[k], by[k], bz[k]];
            let base_x = r[0][0] * p[0] + r[0][1] * p[1] + r[0][2] * p[2] + t[0];
            let base_y = r[1][0] * p[0] + r[1][1] * p[1] + r[1][2] * p[2] + t[1];
            let base_z = r[2][0] * p[0] + r[2][1] * p[1] + r[2][2] * p[2] + t[2];
            // No normal or a hole: NaN, which fails every comparison.
            mask[k] = u8::from(
                (vertical >= cos_max)
                    & (base_z >= roi.min_height_m)
                    & (base_z <= roi.max_height_m)
                    & (base_x * base_x + base_y * base_y <= max_d2),
            );
        }
        // Compaction of the pixel index, point and normal, a group of `LANES` pixels at a
        // time: candidates come in runs (the pixels of a horizontal surface), so most groups
        // are all candidates (copied whole) or none (skipped); a mixed group, at a run's end,
        // writes each pixel at the cursor and moves it by the pixel's mask (branch-free: a
        // branch per pixel mispredicts at every run's end).
        let pixel = &mut finder.pixel[..n + LANES];
        let (cx, cy, cz) = (
            &mut finder.x[..n + LANES],
            &mut finder.y[..n + LANES],
            &mut finder.z[..n + LANES],
        );
        let (cnx, cny, cnz) = (
            &mut finder.normal_x[..n + LANES],
            &mut finder.normal_y[..n + LANES],
            &mut finder.normal_z[..n + LANES],
        );
        let sources = [bx, by, bz, bnx, bny, bnz];
        for (g, group) in mask.chunks(LANES).enumerate() {
            let at = g * LANES;
            // The group's masks as one word (a short last group: mixed).
            match <[u8; LANES]>::try_from(group).map(u64::from_ne_bytes) {
                Ok(0) => continue,
                Ok(ALL_CANDIDATES) => {
                    // `found` ≤ the pixels before this group, so `found + LANES` ≤ `n`.
                    let targets = [
                        &mut *cx, &mut *cy, &mut *cz, &mut *cnx, &mut *cny, &mut *cnz,
                    ];
                    for (target, source) in targets.into_iter().zip(sources) {
                        target[found..found + LANES].copy_from_slice(&source[at..at + LANES]);
                    }
                    for (i, p) in pixel[found..found + LANES].iter_mut().enumerate() {
                        *p = (start + at + i) as u32;
                    }
                    found += LANES;
                    continue;
                }
                _ => {}
            }
            for (i, &keep) in group.iter().enumerate() {
                let k = at + i;
                pixel[found] = (start + k) as u32;
                cx[found] = bx[k];
                cy[found] = by[k];
                cz[found] = bz[k];
                cnx[found] = bnx[k];
                cny[found] = bny[k];
                cnz[found] = bnz[k];
                found += usize::from(keep);
            }
        }
    }
    finder.found = found;
    // NaN padding to a whole group of lanes: it fails every inlier test.
    for column in finder.columns_mut() {
        column[found..found.div_ceil(LANES) * LANES].fill(f32::NAN);
    }
}

/// Moments of the inliers of `h`, about a point of `h` (which keeps them small), in one
/// branch-free pass: blocks of `f32` sums added in `f64`.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn inlier_moments(finder: &PlaneFinder, h: &Hypothesis, distance_m: f32, cos_max: f32) -> Moments {
    let [x, y, z, nx, ny, nz] = finder.columns();
    // The foot of the perpendicular from the first candidate: a point on the plane.
    // The columns keep stale values beyond `found` (see `collect_candidates`).
    let first = |column: &[f32]| column[..finder.found].first().copied();
    let o = match (first(&finder.x), first(&finder.y), first(&finder.z)) {
        (Some(px), Some(py), Some(pz)) => {
            let e = h.n[0] * px + h.n[1] * py + h.n[2] * pz - h.d;
            [px - e * h.n[0], py - e * h.n[1], pz - e * h.n[2]]
        }
        _ => [0.0; 3],
    };
    let mut m = Moments {
        origin: o,
        ..Moments::default()
    };
    // Sums of the count, x, y, z and the six products (xx, xy, xz, yy, yz, zz), per lane,
    // over blocks of `BLOCK` candidates: independent lanes vectorise, and `f32` is exact
    // enough within a block. The last partial group of lanes is padded with NaN, which
    // fails the inlier test.
    let mut acc = [[0.0f32; LANES]; 10];
    let groups = x.len();
    let (y, z, nx, ny, nz) = (
        &y[..groups],
        &z[..groups],
        &nx[..groups],
        &ny[..groups],
        &nz[..groups],
    );
    for g in 0..groups {
        let (bx, by, bz, bnx, bny, bnz) = (&x[g], &y[g], &z[g], &nx[g], &ny[g], &nz[g]);
        let mut v = [[0.0f32; LANES]; 4];
        for l in 0..LANES {
            let dist = h.n[0] * bx[l] + h.n[1] * by[l] + h.n[2] * bz[l] - h.d;
            let agree = h.n[0] * bnx[l] + h.n[1] * bny[l] + h.n[2] * bnz[l];
            let inlier = (dist.abs() <= distance_m) & (agree >= cos_max);
            // 0 for an outlier by a bit mask: an `if` here compiles to masked stores, which
            // are slow on some processors (an AMD EPYC).
            let keep = 0u32.wrapping_sub(u32::from(inlier));
            let masked = |value: f32| f32::from_bits(value.to_bits() & keep);
            v[0][l] = masked(1.0);
            v[1][l] = masked(bx[l] - o[0]);
            v[2][l] = masked(by[l] - o[1]);
            v[3][l] = masked(bz[l] - o[2]);
        }
        let [w, dx, dy, dz] = v;
        for l in 0..LANES {
            acc[0][l] += w[l];
            acc[1][l] += dx[l];
            acc[2][l] += dy[l];
            acc[3][l] += dz[l];
            acc[4][l] += dx[l] * dx[l];
            acc[5][l] += dx[l] * dy[l];
            acc[6][l] += dx[l] * dz[l];
            acc[7][l] += dy[l] * dy[l];
            acc[8][l] += dy[l] * dz[l];
            acc[9][l] += dz[l] * dz[l];
        }
        if (g + 1) % (BLOCK / LANES) == 0 {
            m.add(&acc);
            acc = [[0.0f32; LANES]; 10];
        }
    }
    m.add(&acc);
    m
}

/// Appends the pixels of the inliers of `h` to `out`.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn select_inliers(
    finder: &PlaneFinder,
    h: &Hypothesis,
    distance_m: f32,
    cos_max: f32,
    out: &mut Vec<u32>,
) {
    let [x, y, z, nx, ny, nz] = finder.columns();
    let groups = x.len();
    let (y, z, nx, ny, nz) = (
        &y[..groups],
        &z[..groups],
        &nx[..groups],
        &ny[..groups],
        &nz[..groups],
    );
    let pixel = &finder.pixel[..finder.found];
    let start = out.len();
    // Room for whole groups: every lane is written, the cursor passes inliers.
    out.resize(start + groups * LANES, 0);
    let mut kept = start;
    for g in 0..groups {
        let (bx, by, bz, bnx, bny, bnz) = (&x[g], &y[g], &z[g], &nx[g], &ny[g], &nz[g]);
        let mut inlier = [false; LANES];
        for l in 0..LANES {
            let dist = h.n[0] * bx[l] + h.n[1] * by[l] + h.n[2] * bz[l] - h.d;
            let agree = h.n[0] * bnx[l] + h.n[1] * bny[l] + h.n[2] * bnz[l];
            inlier[l] = (dist.abs() <= distance_m) & (agree >= cos_max);
        }
        for (l, &keep) in inlier.iter().enumerate() {
            out[kept] = pixel.get(g * LANES + l).copied().unwrap_or(0);
            kept += usize::from(keep);
        }
    }
    out.truncate(kept);
}

/// Count, sums and sums of products of inlier coordinates relative to `origin`.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    origin: [f32; 3],
    count: f64,
    s: [f64; 3],
    /// xx, xy, xz, yy, yz, zz.
    ss: [f64; 6],
}

impl Moments {
    /// Adds per-lane `f32` sums (count, x, y, z, xx, xy, xz, yy, yz, zz) in `f64`.
    fn add(&mut self, acc: &[[f32; LANES]; 10]) {
        let sum = |a: usize| acc[a].iter().map(|&v| f64::from(v)).sum::<f64>();
        self.count += sum(0);
        for a in 0..3 {
            self.s[a] += sum(1 + a);
        }
        for a in 0..6 {
            self.ss[a] += sum(4 + a);
        }
    }

    /// The least-squares plane: through the centroid, normal to the direction of least
    /// variance, the normal on the side of `up`.
    fn plane(&self, up: [f32; 3]) -> Hypothesis {
        let (count, s, ss) = (self.count, self.s, self.ss);
        let m = s.map(|v| v / count);
        let c = |k: usize, a: usize, b: usize| ss[k] / count - m[a] * m[b];
        let cov = Matrix3::new(
            c(0, 0, 0),
            c(1, 0, 1),
            c(2, 0, 2),
            c(1, 0, 1),
            c(3, 1, 1),
            c(4, 1, 2),
            c(2, 0, 2),
            c(4, 1, 2),
            c(5, 2, 2),
        );
        let o = self.origin;
        let mean = Vector3::new(
            m[0] + f64::from(o[0]),
            m[1] + f64::from(o[1]),
            m[2] + f64::from(o[2]),
        );
        let eigen = SymmetricEigen::new(cov);
        let smallest = eigen.eigenvalues.imin();
        let mut n: Vector3<f64> = eigen.eigenvectors.column(smallest).into_owned();
        if n.dot(&Vector3::new(
            f64::from(up[0]),
            f64::from(up[1]),
            f64::from(up[2]),
        )) < 0.0
        {
            n = -n;
        }
        Hypothesis {
            n: [n.x as f32, n.y as f32, n.z as f32],
            d: n.dot(&mean) as f32,
        }
    }
}

/// Hypotheses needed to draw one all-inlier sample of three with probability `confidence`
/// when a fraction `inlier_ratio` of the candidates are inliers.
fn adaptive_iterations(inlier_ratio: f64, confidence: f64) -> u32 {
    let all_inliers = inlier_ratio.clamp(0.0, 1.0).powi(3);
    if all_inliers >= 1.0 {
        return 1;
    }
    if all_inliers <= 0.0 {
        return u32::MAX;
    }
    let n = (1.0 - confidence).ln() / (1.0 - all_inliers).ln();
    n.ceil().clamp(1.0, f64::from(u32::MAX)) as u32
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::base_frame::UpSource;

    #[test]
    fn adaptive_iterations_follow_the_textbook_formula() {
        // w = 0.5: 1 − 0.125 per draw; 0.875^n < 0.01 from n = 35.
        assert_eq!(adaptive_iterations(0.5, 0.99), 35);
        assert_eq!(adaptive_iterations(1.0, 0.99), 1);
        assert_eq!(adaptive_iterations(0.0, 0.99), u32::MAX);
    }
    use crate::cloud::DepthRange;
    use crate::normals::{IntegralNormals, NormalParams};
    use interfaces::Intrinsics;

    /// A camera 1.2 m above the floor looking down 45° at a table top 0.75 m high and 0.8 m
    /// deep (starting 0.5 m ahead), the floor around it. Returns the cloud and "up".
    fn table_scene(width: usize, height: usize) -> (OrganizedCloud, [f64; 3]) {
        let intr = Intrinsics::kinect(width as u32, height as u32);
        let pitch = 45f64.to_radians();
        let up = [0.0, -pitch.cos(), -pitch.sin()];
        let fwd = [0.0, -pitch.sin(), pitch.cos()];
        let depth: Vec<u16> = (0..width * height)
            .map(|i| {
                let (r, c) = ((i / width) as f64, (i % width) as f64);
                let ray = [(c - intr.cx) / intr.fx, (r - intr.cy) / intr.fy, 1.0];
                let dot = |a: [f64; 3]| a[0] * ray[0] + a[1] * ray[1] + a[2] * ray[2];
                let down = -dot(up);
                if down <= 0.0 {
                    return 0;
                }
                // The table top is 0.45 m below the camera, the floor 1.2 m.
                let t_table = 0.45 / down;
                let ahead = t_table * dot(fwd);
                let t = if (0.5..1.3).contains(&ahead) {
                    t_table
                } else {
                    1.2 / down
                };
                (t * 1000.0).min(60000.0) as u16
            })
            .collect();
        let cloud =
            OrganizedCloud::from_depth(width, height, &depth, 1000.0, &intr, DepthRange::default())
                .unwrap();
        (cloud, up)
    }

    fn find(
        cloud: &OrganizedCloud,
        up: [f64; 3],
        roi: RegionOfInterest,
        seed: u64,
    ) -> Result<PlaneFit, NoPlane> {
        let mut normals = Normals::default();
        IntegralNormals::new().estimate(
            cloud,
            &NormalParams::for_width(cloud.width()),
            &mut normals,
        );
        let base = BaseFrame::from_up(up, UpSource::Given).unwrap();
        let params = PlaneParams {
            seed,
            ..PlaneParams::default()
        };
        PlaneFinder::new().find(cloud, &normals, &base, &roi, &params)
    }

    #[test]
    fn finds_the_table_top_and_refines_its_height() {
        let (cloud, up) = table_scene(160, 120);
        // Only heights within 0.2 m around the table, in the camera-centred frame.
        let roi = RegionOfInterest {
            min_height_m: -0.6,
            max_height_m: -0.3,
            max_distance_m: 3.0,
        };
        let fit = find(&cloud, up, roi, 7).unwrap();
        assert!((fit.offset_m + 0.45).abs() < 0.003, "{}", fit.offset_m);
        assert!(fit.normal[2] > 0.9999, "{:?}", fit.normal);
        assert!(fit.inlier_pixels.len() > 1000);
    }

    #[test]
    fn largest_horizontal_plane_wins_and_the_seed_makes_it_repeatable() {
        let (cloud, up) = table_scene(160, 120);
        let a = find(&cloud, up, RegionOfInterest::below_camera(), 3).unwrap();
        let b = find(&cloud, up, RegionOfInterest::below_camera(), 3).unwrap();
        assert_eq!(a, b);
        // The floor covers more of this image than the table.
        assert!((a.offset_m + 1.2).abs() < 0.01, "{}", a.offset_m);
    }

    #[test]
    fn no_plane_in_the_region_says_why() {
        let (cloud, up) = table_scene(160, 120);
        let roi = RegionOfInterest {
            min_height_m: 0.5,
            max_height_m: 2.0,
            max_distance_m: 3.0,
        };
        let e = find(&cloud, up, roi, 7).unwrap_err();
        assert!(
            matches!(e, NoPlane::TooFewCandidates { found: 0, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("no plane in view"));
    }
}
