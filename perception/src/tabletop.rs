//! The support's extent and what stands on it: the convex hull of the plane's inliers, and the
//! points above the plane whose horizontal projection lies inside that hull.
//!
//! The hull is found in the image, then placed in the base frame. For a pinhole camera, the map
//! from image coordinates to the support plane (and on to its horizontal projection) is a
//! homography, and a homography of points in front of the camera keeps their convex hull: the
//! hull's vertices are the images of the image-space hull's vertices. Every inlier lies on its
//! image row between the row's two extreme inliers, so the image-space hull is that of the row
//! ends, which come sorted by row: one monotone chain, no sort, `O(rows)` instead of sorting
//! 10⁵ inliers. The measured points of its few vertices are then placed in the base frame and
//! their hull taken (sensor noise can make them slightly non-convex); the inliers dropped on
//! the way differ from the plane by the sensor noise only.

use interfaces::BaseBox;

use crate::base_frame::BaseFrame;
use crate::cloud::{OrganizedCloud, RowMajor};
use crate::plane::PlaneFit;
use interfaces::ConvexHull;

/// Which points count as standing on the support.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TabletopParams {
    /// Lowest height above the plane, metres (above the plane's inlier band and its noise).
    pub min_height_m: f32,
    /// The lowest height grows with the square of the depth by this factor, 1/metres, as a
    /// structured-light sensor's depth noise does (a Kinect's σ is about 1.4e-3·z², its
    /// quantisation step about 2.9e-3·z²; 0.008 is about 4σ plus a step, so the floor's noise
    /// 2 m away, seen obliquely, stays below it): the same 8 mm within 1 m.
    pub noise_height_per_m2: f32,
    /// Highest height above the plane, metres.
    pub max_height_m: f32,
    /// Lowest height of a point inside an object's footprint that still joins the object (its
    /// inner bottom), metres; above the table's noise.
    pub bottom_min_height_m: f32,
}

impl TabletopParams {
    /// The lowest height above the plane of an object point at camera depth `z_m`: the fixed
    /// minimum, or the sensor's noise at that depth when it is larger.
    #[inline]
    pub fn lowest_height_m(&self, z_m: f32) -> f32 {
        self.min_height_m.max(self.noise_height_per_m2 * z_m * z_m)
    }
}

impl Default for TabletopParams {
    fn default() -> Self {
        TabletopParams {
            min_height_m: 0.008,
            noise_height_per_m2: 0.008,
            max_height_m: 0.6,
            bottom_min_height_m: 0.006,
        }
    }
}

/// Points above the support plane inside its hull, base frame, structure of arrays.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointsAbove {
    /// x, metres.
    pub x: Vec<f32>,
    /// y, metres.
    pub y: Vec<f32>,
    /// z, metres.
    pub z: Vec<f32>,
    /// Height above the plane, metres.
    pub height: Vec<f32>,
    /// Row-major pixel index.
    pub pixel: Vec<u32>,
}

impl PointsAbove {
    /// Keeps only the points inside `region` (base frame).
    pub fn retain_inside(&mut self, region: &BaseBox) {
        self.filter(|p| region.contains(p));
    }

    /// Drops the points inside any of `boxes` (base frame).
    pub fn remove_inside(&mut self, boxes: &[BaseBox]) {
        if !boxes.is_empty() {
            self.filter(|p| !boxes.iter().any(|b| b.contains(p)));
        }
    }

    /// Keeps the points for which `keep` holds, in order.
    fn filter(&mut self, keep: impl Fn([f64; 3]) -> bool) {
        let mut kept = 0;
        for i in 0..self.len() {
            let p = [
                f64::from(self.x[i]),
                f64::from(self.y[i]),
                f64::from(self.z[i]),
            ];
            if !keep(p) {
                continue;
            }
            self.x[kept] = self.x[i];
            self.y[kept] = self.y[i];
            self.z[kept] = self.z[i];
            self.height[kept] = self.height[i];
            self.pixel[kept] = self.pixel[i];
            kept += 1;
        }
        self.x.truncate(kept);
        self.y.truncate(kept);
        self.z.truncate(kept);
        self.height.truncate(kept);
        self.pixel.truncate(kept);
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.pixel.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.pixel.is_empty()
    }

    /// Removes every point.
    pub fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
        self.height.clear();
        self.pixel.clear();
    }
}

/// The convex hull, in the base frame's x-y plane, of the plane's inliers (see the module docs).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
pub fn support_hull(cloud: &OrganizedCloud, base: &BaseFrame, plane: &PlaneFit) -> ConvexHull {
    let (width, height) = (cloud.width(), cloud.height());
    let mut row_ends = vec![(u32::MAX, 0u32); height];
    let inliers = &plane.inlier_pixels;
    if inliers.is_sorted() {
        // As the plane finder gives them: each row's inliers are a run, whose first and last
        // are the row's ends; two binary searches a row instead of a step per inlier.
        let mut rest = &inliers[..];
        for (r, ends) in row_ends.iter_mut().enumerate() {
            let row_start = r * width;
            let n = rest.partition_point(|&p| (p as usize) < row_start + width);
            if let (Some(&first), Some(&last)) = (rest.first(), rest[..n].last()) {
                *ends = (
                    (first as usize - row_start) as u32,
                    (last as usize - row_start) as u32,
                );
            }
            rest = &rest[n..];
        }
    } else {
        row_ends_of_any_order(inliers, width, &mut row_ends);
    }
    // The row ends as (row, column), in increasing order: the image-space hull without a sort.
    let ends: Vec<[f64; 2]> = row_ends
        .iter()
        .enumerate()
        .filter(|(_, (lo, _))| *lo != u32::MAX)
        .flat_map(|(r, &(lo, hi))| [[r as f64, f64::from(lo)], [r as f64, f64::from(hi)]])
        .collect();
    let image_hull = ConvexHull::of_sorted_points(ends);
    let corners: Vec<[f64; 2]> = image_hull
        .vertices()
        .iter()
        .filter_map(|&[r, c]| cloud.point(r as usize * width + c as usize))
        .map(|p| {
            let b = base.point_to_base(p);
            [f64::from(b[0]), f64::from(b[1])]
        })
        .collect();
    ConvexHull::of_points(&corners)
}

/// The first and last column of each row's pixels among `pixels` (any order), into
/// `row_ends` (rows it does not reach are left as they are).
fn row_ends_of_any_order(pixels: &[u32], width: usize, row_ends: &mut [(u32, u32)]) {
    let mut split = RowMajor::new(width);
    // The ends of the current run of one row's pixels, kept in registers (pixels mostly come
    // row by row) and merged into `row_ends` when the row changes.
    let mut run: Option<(usize, u32, u32)> = None;
    let mut merge = |run: Option<(usize, u32, u32)>| {
        if let Some((r, lo, hi)) = run
            && let Some(re) = row_ends.get_mut(r)
        {
            *re = (re.0.min(lo), re.1.max(hi));
        }
    };
    for &p in pixels {
        let (r, c) = split.row_col(p);
        if c >= width {
            continue;
        }
        let c32 = c as u32;
        run = match run {
            Some((row, lo, hi)) if row == r => Some((row, lo.min(c32), hi.max(c32))),
            other => {
                merge(other);
                Some((r, c32, c32))
            }
        };
    }
    merge(run);
}

/// Pixels whose height test is computed in one vectorisable loop before the survivors are
/// placed in the base frame and tested against the hull.
const BLOCK: usize = 256;

/// Collects into `out` the points whose height above `plane` is within the band of `params`,
/// whose horizontal distance from the base origin is at most `max_distance_m` (the region of
/// interest) and whose horizontal projection lies inside `hull`.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
pub fn points_above(
    cloud: &OrganizedCloud,
    base: &BaseFrame,
    plane: &PlaneFit,
    hull: &ConvexHull,
    params: &TabletopParams,
    max_distance_m: f32,
    out: &mut PointsAbove,
) {
    let max_d2 = max_distance_m * max_distance_m;
    out.clear();
    let (w, w0) = height_function(base, plane);
    let (xs, ys, zs) = (cloud.x(), cloud.y(), cloud.z());
    let n = xs.len().min(ys.len()).min(zs.len());
    let mut heights = [0.0f32; BLOCK];
    // A block's accepted points, staged in fixed arrays and appended to `out` a block at a
    // time (one copy per channel instead of a push, with its capacity check, per value).
    let mut staged = [[0.0f32; BLOCK]; 4];
    let mut staged_pixels = [0u32; BLOCK];
    let mut wedge = 0;
    // Most points above a table lie well inside its hull: one distance decides them.
    let disc = hull.inner_disc();
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        let (bx, by, bz) = (&xs[start..end], &ys[start..end], &zs[start..end]);
        let heights = &mut heights[..end - start];
        for (k, h) in heights.iter_mut().enumerate() {
            let height = w[0] * bx[k] + w[1] * by[k] + w[2] * bz[k] + w0;
            let lowest = params.lowest_height_m(bz[k]);
            // NaN (a hole) fails both comparisons.
            let inside = height > lowest && height <= params.max_height_m;
            *h = if inside { height } else { f32::NAN };
        }
        let mut accepted = 0;
        for (k, &h) in heights.iter().enumerate() {
            if h.is_nan() {
                continue;
            }
            let p = base.point_to_base([bx[k], by[k], bz[k]]);
            if p[0] * p[0] + p[1] * p[1] > max_d2 {
                continue;
            }
            let q = [f64::from(p[0]), f64::from(p[1])];
            let in_disc = disc.is_some_and(|(c, r2)| {
                (q[0] - c[0]) * (q[0] - c[0]) + (q[1] - c[1]) * (q[1] - c[1]) < r2
            });
            if !in_disc && !hull.contains_from(q, &mut wedge) {
                continue;
            }
            // At most one point per pixel of the block: `accepted < BLOCK`.
            for (channel, v) in staged.iter_mut().zip([p[0], p[1], p[2], h]) {
                channel[accepted] = v;
            }
            staged_pixels[accepted] = (start + k) as u32;
            accepted += 1;
        }
        for (to, from) in [&mut out.x, &mut out.y, &mut out.z, &mut out.height]
            .into_iter()
            .zip(&staged)
        {
            to.extend_from_slice(&from[..accepted]);
        }
        out.pixel.extend_from_slice(&staged_pixels[..accepted]);
    }
}

/// Width of the x-bins of a footprint, metres.
const FOOTPRINT_BIN_M: f32 = 0.005;

/// The convex hull of the horizontal projection of `points`, from the smallest and largest y in
/// each 5 mm bin of x (a subset of the points, so the hull lies inside the true one and within
/// one bin of it), in linear time.
pub fn footprint_hull(points: &PointsAbove) -> ConvexHull {
    footprint_hull_xy(&points.x, &points.y)
}

/// [`footprint_hull`] of the points `(xs[i], ys[i])` (base frame, metres).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
pub fn footprint_hull_xy(xs: &[f32], ys: &[f32]) -> ConvexHull {
    let min_x = xs.iter().copied().fold(f32::INFINITY, f32::min);
    let max_x = xs.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    if xs.is_empty() || max_x < min_x {
        return ConvexHull::default();
    }
    let per_m = 1.0 / FOOTPRINT_BIN_M;
    let bins = (((max_x - min_x) * per_m) as usize + 1).min(4096);
    // Per bin: (smallest y, its x, largest y, its x).
    let mut ends = vec![(f32::INFINITY, 0.0f32, f32::NEG_INFINITY, 0.0f32); bins];
    for (&x, &y) in xs.iter().zip(ys) {
        let b = (((x - min_x) * per_m) as usize).min(bins - 1);
        let e = &mut ends[b];
        if y < e.0 {
            *e = (y, x, e.2, e.3);
        }
        if y > e.2 {
            *e = (e.0, e.1, y, x);
        }
    }
    ConvexHull::of_column_extremes(ends.iter().filter(|e| e.0.is_finite()).map(|e| {
        [
            [f64::from(e.1), f64::from(e.0)],
            [f64::from(e.3), f64::from(e.2)],
        ]
    }))
}

/// Adds to `object` the points of its image box that lie between `min_height_m` and
/// `max_height_m` above the plane inside its footprint: the inner bottom of a pot or bowl, which
/// the height band leaves to the table. The lower bound keeps out the table itself, visible
/// under an overhanging rim, whose points scatter around height 0 by the sensor noise.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
pub fn absorb_low_points(
    cloud: &OrganizedCloud,
    base: &BaseFrame,
    plane: &PlaneFit,
    params: &TabletopParams,
    object: &mut PointsAbove,
) {
    let footprint = footprint_hull(object);
    if footprint.area() <= 0.0 {
        return;
    }
    let width = cloud.width();
    let (mut r0, mut r1, mut c0, mut c1) = (usize::MAX, 0, usize::MAX, 0);
    let mut split = RowMajor::new(width);
    for &p in &object.pixel {
        let (r, c) = split.row_col(p);
        (r0, r1, c0, c1) = (r0.min(r), r1.max(r), c0.min(c), c1.max(c));
    }
    if r0 > r1 {
        return;
    }
    let (w, w0) = height_function(base, plane);
    let (xs, ys, zs) = (cloud.x(), cloud.y(), cloud.z());
    let mut wedge = 0;
    let mut heights = Vec::with_capacity(c1 - c0 + 1);
    for r in r0..=r1 {
        let span = r * width + c0..r * width + c1 + 1;
        let (bx, by, bz) = (&xs[span.clone()], &ys[span.clone()], &zs[span.clone()]);
        // The heights of the row's span in one vectorisable loop, NaN where out of the band.
        heights.clear();
        heights.extend(bx.iter().zip(by).zip(bz).map(|((&x, &y), &z)| {
            let h = w[0] * x + w[1] * y + w[2] * z + w0;
            // NaN (a hole) fails the comparisons.
            let low = h > params.bottom_min_height_m && h <= params.lowest_height_m(z);
            if low { h } else { f32::NAN }
        }));
        for (k, &h) in heights.iter().enumerate() {
            if h.is_nan() {
                continue;
            }
            let i = span.start + k;
            let p = base.point_to_base([xs[i], ys[i], zs[i]]);
            if footprint.contains_from([f64::from(p[0]), f64::from(p[1])], &mut wedge) {
                object.x.push(p[0]);
                object.y.push(p[1]);
                object.z.push(p[2]);
                object.height.push(h);
                object.pixel.push(i as u32);
            }
        }
    }
}

/// Height above `plane` as one affine function of the camera-frame point:
/// `h = n · (R p + t) − d = (Rᵀ n) · p + (n · t − d)`.
pub(crate) fn height_function(base: &BaseFrame, plane: &PlaneFit) -> ([f32; 3], f32) {
    let n = plane.normal.map(|v| v as f32);
    let r = &base.rotation;
    let w: [f32; 3] = std::array::from_fn(|k| n[0] * r[0][k] + n[1] * r[1][k] + n[2] * r[2][k]);
    let t = &base.translation;
    (
        w,
        n[0] * t[0] + n[1] * t[1] + n[2] * t[2] - plane.offset_m as f32,
    )
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::base_frame::UpSource;

    /// A 20x10 cloud seen straight down from 1 m (up = −z in the camera frame): a table square
    /// at depth 1 m in columns 2..18, rows 1..9, a 5 cm block on it at columns 8..10, and one
    /// raised point outside the table (column 0).
    fn scene() -> (OrganizedCloud, BaseFrame, PlaneFit) {
        let (w, h) = (20usize, 10usize);
        let mut x = vec![f32::NAN; w * h];
        let mut y = vec![f32::NAN; w * h];
        let mut z = vec![f32::NAN; w * h];
        let mut inliers = Vec::new();
        for r in 0..h {
            for c in 0..w {
                let i = r * w + c;
                let on_table = (2..18).contains(&c) && (1..9).contains(&r);
                let depth = if (8..10).contains(&c) && (4..6).contains(&r) {
                    0.95
                } else if on_table {
                    inliers.push(i as u32);
                    1.0
                } else if c == 0 && r == 5 {
                    0.9
                } else {
                    continue;
                };
                x[i] = (c as f32 - 10.0) * 0.01;
                y[i] = (r as f32 - 5.0) * 0.01;
                z[i] = depth;
            }
        }
        let cloud = OrganizedCloud::from_xyz(w, h, x, y, z).unwrap();
        let base = BaseFrame::from_up([0.0, 0.0, -1.0], UpSource::Given).unwrap();
        let plane = PlaneFit {
            normal: [0.0, 0.0, 1.0],
            offset_m: -1.0,
            inlier_pixels: inliers,
            candidates: 0,
        };
        (cloud, base, plane)
    }

    #[test]
    fn low_points_inside_a_footprint_join_the_object() {
        let (cloud, base, plane) = scene();
        // An "object" made of a ring of raised pixels around (row 5, col 10), whose middle
        // pixel lies 1 cm above the table.
        let mut x = cloud.x().to_vec();
        let mut y = cloud.y().to_vec();
        let mut z = cloud.z().to_vec();
        let mut object = PointsAbove::default();
        for r in 3..8 {
            for c in 12..17 {
                let i = r * 20 + c;
                let ring = r == 3 || r == 7 || c == 12 || c == 16;
                z[i] = if ring { 0.9 } else { 0.99 };
                x[i] = (c as f32 - 10.0) * 0.01;
                y[i] = (r as f32 - 5.0) * 0.01;
            }
        }
        let cloud = OrganizedCloud::from_xyz(20, 10, x, y, z).unwrap();
        for r in 3..8 {
            for c in 12..17 {
                let i = r * 20 + c;
                if r == 3 || r == 7 || c == 12 || c == 16 {
                    let p = base.point_to_base(cloud.point(i).unwrap());
                    object.x.push(p[0]);
                    object.y.push(p[1]);
                    object.z.push(p[2]);
                    object.height.push(0.1);
                    object.pixel.push(i as u32);
                }
            }
        }
        let before = object.len();
        let band = TabletopParams {
            min_height_m: 0.015,
            bottom_min_height_m: 0.005,
            ..TabletopParams::default()
        };
        absorb_low_points(&cloud, &base, &plane, &band, &mut object);
        // The 3 x 3 inner pixels at 1 cm join; the table outside the ring does not.
        assert_eq!(object.len(), before + 9);
        assert!(
            object.height[before..]
                .iter()
                .all(|h| (h - 0.01).abs() < 1e-4)
        );
    }

    #[test]
    fn hull_spans_the_table_from_its_row_ends() {
        let (cloud, base, plane) = scene();
        let hull = support_hull(&cloud, &base, &plane);
        // 16 x 8 pixels of 1 cm, corner to corner: 0.15 m by 0.07 m.
        assert!((hull.area() - 0.15 * 0.07).abs() < 1e-6, "{}", hull.area());
        assert_eq!(hull.vertices().len(), 4);
    }

    /// The hull found in the image equals the hull of all inliers placed in the base frame,
    /// for a table seen obliquely in perspective (exact points) and a scattered inlier set.
    #[test]
    fn the_image_space_hull_is_the_hull_of_all_inliers_in_perspective() {
        use rand::{Rng, SeedableRng};
        let (w, h) = (64usize, 48usize);
        let (f, cx, cy) = (52.5f64, 31.5f64, 23.5f64);
        // The table plane n · p = d in the camera frame: tilted 40° towards the camera, 1 m out.
        let (s, c) = 40f64.to_radians().sin_cos();
        let n = [0.0, -c, -s];
        let d = -1.0;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut x, mut y, mut z) = (
            vec![f32::NAN; w * h],
            vec![f32::NAN; w * h],
            vec![f32::NAN; w * h],
        );
        let mut inliers = Vec::new();
        for r in 0..h {
            for col in 0..w {
                let ray = [(col as f64 - cx) / f, (r as f64 - cy) / f, 1.0];
                let t = d / (n[0] * ray[0] + n[1] * ray[1] + n[2] * ray[2]);
                let i = r * w + col;
                (x[i], y[i], z[i]) = ((t * ray[0]) as f32, (t * ray[1]) as f32, t as f32);
                // A scattered subset inside a slanted band of the image.
                if col + r / 2 > 10 && col < 50 + r / 3 && rng.random_bool(0.3) {
                    inliers.push(i as u32);
                }
            }
        }
        let cloud = OrganizedCloud::from_xyz(w, h, x, y, z).unwrap();
        let base = BaseFrame::from_up([-n[0], -n[1], -n[2]], UpSource::Given).unwrap();
        let all: Vec<[f64; 2]> = inliers
            .iter()
            .map(|&i| {
                let b = base.point_to_base(cloud.point(i as usize).unwrap());
                [f64::from(b[0]), f64::from(b[1])]
            })
            .collect();
        let plane = PlaneFit {
            normal: [0.0, 0.0, 1.0],
            offset_m: 0.0,
            inlier_pixels: inliers,
            candidates: 0,
        };
        let expected = ConvexHull::of_points(&all);
        let hull = support_hull(&cloud, &base, &plane);
        assert!(expected.area() > 0.1, "{}", expected.area());
        assert!(
            (hull.area() - expected.area()).abs() < 1e-6 * expected.area(),
            "{} vs {}",
            hull.area(),
            expected.area()
        );
        // Every inlier is inside, or within rounding of the boundary (f32 points make exactly
        // collinear image points slightly non-collinear).
        let v = hull.vertices();
        let edge_distance = |p: [f64; 2]| {
            (0..v.len())
                .map(|k| {
                    let (a, b) = (v[k], v[(k + 1) % v.len()]);
                    let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
                    let t = ((ab[0] * ap[0] + ab[1] * ap[1]) / (ab[0] * ab[0] + ab[1] * ab[1]))
                        .clamp(0.0, 1.0);
                    (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1])
                })
                .fold(f64::INFINITY, f64::min)
        };
        for &p in &all {
            assert!(hull.contains(p) || edge_distance(p) < 1e-5, "{p:?}");
        }
        // Inliers in any order (the sorted ones take the binary-search path): the same hull.
        assert!(plane.inlier_pixels.is_sorted());
        let mut shuffled = PlaneFit {
            inlier_pixels: plane.inlier_pixels.iter().rev().copied().collect(),
            ..plane.clone()
        };
        shuffled.inlier_pixels.swap(0, 7);
        assert!(!shuffled.inlier_pixels.is_sorted());
        assert_eq!(support_hull(&cloud, &base, &shuffled), hull);
    }

    #[test]
    fn only_raised_points_inside_the_hull_are_kept() {
        let (cloud, base, plane) = scene();
        let hull = support_hull(&cloud, &base, &plane);
        let mut out = PointsAbove::default();
        points_above(
            &cloud,
            &base,
            &plane,
            &hull,
            &TabletopParams::default(),
            10.0,
            &mut out,
        );
        let mut pixels = out.pixel.clone();
        pixels.sort_unstable();
        assert_eq!(pixels, vec![4 * 20 + 8, 4 * 20 + 9, 5 * 20 + 8, 5 * 20 + 9]);
        assert!(out.height.iter().all(|h| (h - 0.05).abs() < 1e-5));
        // Lower the band's ceiling below the block: nothing is left.
        let low = TabletopParams {
            max_height_m: 0.04,
            ..TabletopParams::default()
        };
        points_above(&cloud, &base, &plane, &hull, &low, 10.0, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn the_lowest_height_grows_with_the_square_of_the_depth() {
        let p = TabletopParams::default();
        assert_eq!(p.lowest_height_m(0.6), p.min_height_m);
        assert_eq!(p.lowest_height_m(1.0), p.min_height_m);
        assert!((p.lowest_height_m(2.0) - 4.0 * p.noise_height_per_m2).abs() < 1e-6);
        assert!(p.lowest_height_m(2.0) > 3.0 * p.min_height_m);
    }

    #[test]
    fn points_inside_excluded_boxes_are_dropped_in_order() {
        let mut points = PointsAbove::default();
        for (i, x) in [0.1f32, 0.5, 0.9, 1.3].into_iter().enumerate() {
            points.x.push(x);
            points.y.push(0.0);
            points.z.push(0.8);
            points.height.push(0.05);
            points.pixel.push(i as u32);
        }
        let hand = BaseBox {
            min_m: [0.4, -0.1, 0.7],
            max_m: [1.0, 0.1, 0.9],
        };
        points.remove_inside(&[hand]);
        assert_eq!(points.x, vec![0.1, 1.3]);
        assert_eq!(points.pixel, vec![0, 3]);
        assert_eq!(points.len(), 2);
        points.remove_inside(&[]);
        assert_eq!(points.len(), 2);
    }
}
