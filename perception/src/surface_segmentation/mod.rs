//! Organized segmentation of the points above the support: connected components on the image
//! grid that never cross a depth discontinuity or a concave crease of the surface.
//!
//! Two neighbouring pixels (4-neighbourhood) are one surface when their depths differ by less
//! than a jump a pixel's footprint and the sensor's noise allow (`jump_px_factor × z × pixel
//! angle + jump_sigmas × σ(z)`), or when the second lies on the first's tangent plane within
//! `plane_sigmas × σ(z)` (a face seen at a grazing angle changes depth fast but stays on its
//! plane). σ(z) is the measured [`DepthNoise`], so the thresholds follow the sensor.
//!
//! A pixel lies on a *concave crease* when the normals `stride` pixels to either side (along
//! the row or the column) turn towards each other: `(n_b − n_a) · (p_b − p_a) < −τ |p_b − p_a|`
//! (Stein et al., "Object Partitioning using Local Convexity", CVPR 2014, use the same test
//! between patches). Two surfaces meeting in a valley — a box on a box, a box against a box,
//! two cylinders side by side, an object standing on the table — meet in a concave crease; the
//! faces of one object meet in convex edges (`> 0`), a cylinder's mantle is convex throughout.
//!
//! 1. *Seeds* are the pixels with a normal off every crease; their connected components are the
//!    segments.
//! 2. The other pixels (creases, pixels whose normal window crossed an edge) join the segment
//!    that reaches them first in a breadth-first growth from all seeds at once, through
//!    continuous neighbours only; the inside of a bowl, concave everywhere, joins its rim this
//!    way. A crease band between two objects is shared out between them.
//! 3. Pixels no seed reaches form components of their own (a thin object without normals).
//! 4. Touching segments whose common border lies mostly off creases join (they were apart only
//!    for want of normals, at a convex edge or a thin rim); segments smaller than `min_points`
//!    join the neighbouring segment they share the longest border with.
//! 5. Parts of one object that the cuts separate join it: the inside of an open container seen
//!    over its near rim, and a part hanging on an object's side such as a handle (see
//!    `merge_attached_parts` for the tests that tell them from an object behind or on another).
//! 6. What lies inside another segment's footprint without resting on its top joins it: the
//!    contents of a container, its floor and the inner face of its far wall (which the crease
//!    along the floor and the depth jump over the near wall cut off). An object standing on
//!    another starts at the other's top, and one under another reaches lower than it: both
//!    stay apart. A fragment too small for an object inside an object's footprint joins it
//!    rather than stand in it as an obstacle (`merge_contents`).
//!
//! Cost: a few passes over the points with flat per-pixel arrays; no allocation per point.

mod parts;
mod surface;

use crate::cloud::{OrganizedCloud, RowMajor};
use crate::depth_noise::DepthNoise;
use crate::grouping::label_runs;
use crate::normals::Normals;
use crate::tabletop::PointsAbove;
use parts::SegmentShape;
use surface::{CreaseTest, Surface, find, union};

/// Parameters of the organized segmentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceParams {
    /// Depth change between neighbours that is still one surface, as a multiple of `z × pixel
    /// angle` (a pixel's lateral footprint), on top of `jump_sigmas × σ(z)`.
    pub jump_px_factor: f32,
    /// Noise allowance of the depth-jump test, in σ(z) of the measured noise.
    pub jump_sigmas: f32,
    /// Largest distance of a neighbour from a pixel's tangent plane that is still the same
    /// surface, in σ(z).
    pub plane_sigmas: f32,
    /// Smallest cosine between the normals of neighbours joined by the tangent-plane test.
    pub plane_normal_cos: f32,
    /// Concavity `τ` (see the module docs) above which a pixel lies on a crease: 0.15 is about
    /// a 9° fold at full contrast; the window smoothing of the normals lowers what a fold shows.
    pub min_concavity: f32,
    /// Distance of the normals compared by the crease test, as a multiple of the normals'
    /// window radius (at least one pixel).
    pub stride_factor: f32,
    /// A crease is a fold when the concavity at the stride is at least this fraction of the
    /// concavity at twice the stride (1 for a sharp fold, ½ for a surface of even curvature).
    pub fold_ratio: f32,
    /// Two touching segments are one when fewer than this fraction of the pixel pairs along
    /// their common border lie on a crease (they were apart only for want of normals, at a
    /// convex edge or a thin rim).
    pub max_crease_border_fraction: f32,
    /// Largest difference between the heights of a container's near and far rim, metres (the
    /// inside of a bowl or pot seen over its near rim joins the wall).
    pub rim_tolerance_m: f32,
    /// Smallest mean bend (minus the normalised concavity along the rows) of a container's
    /// inside: the inner wall of a bowl or pot curves around the camera's view, a box's face
    /// behind another box is flat.
    pub min_inside_bend: f32,
    /// Height above the support below which a part that hangs on an object (a handle) has
    /// (almost) no points, metres.
    pub floating_m: f32,
    /// Largest fraction of a hanging part's points within `floating_m` of the support (what
    /// the growth takes along the object's side below the part).
    pub max_hanging_low_fraction: f32,
    /// A segment whose lowest point lies within this distance of a neighbour's top rests on
    /// that neighbour (a box on a box), metres; about the width of a crease band.
    pub support_band_m: f32,
    /// A segment lies inside another's footprint when its points lie within this distance
    /// of that footprint's convex hull (base frame, horizontal), metres: a wall's thickness.
    pub contents_margin_m: f32,
    /// Smallest fraction of a segment's points inside another's footprint for it to lie
    /// inside it.
    pub min_contents_fraction: f32,
    /// A container reaches down to what lies in it: its lowest point lies at most this far
    /// above theirs, metres (a box on a wider box is not in it).
    pub contents_floor_m: f32,
}

impl Default for SurfaceParams {
    fn default() -> Self {
        SurfaceParams {
            jump_px_factor: 2.0,
            jump_sigmas: 4.0,
            plane_sigmas: 4.0,
            plane_normal_cos: 0.94,
            min_concavity: 0.15,
            stride_factor: 1.0,
            fold_ratio: 0.7,
            max_crease_border_fraction: 0.5,
            rim_tolerance_m: 0.02,
            min_inside_bend: 0.08,
            floating_m: 0.02,
            max_hanging_low_fraction: 0.05,
            support_band_m: 0.04,
            contents_margin_m: 0.01,
            min_contents_fraction: 0.9,
            contents_floor_m: 0.02,
        }
    }
}

/// No point at this pixel / no label yet.
const NONE: u32 = u32::MAX;

/// Organized segmenter with reusable buffers.
#[derive(Debug, Default)]
pub struct SurfaceSegmenter {
    /// Per pixel: index of its point, or `NONE`; all `NONE` between calls.
    slot: Vec<u32>,
    /// Per point: its image column (found once, without a division per pixel test).
    column: Vec<u32>,
    seed: Vec<bool>,
    crease: Vec<bool>,
    bend: Vec<f32>,
    parent: Vec<u32>,
    labels: Vec<u32>,
    queue: Vec<u32>,
    /// Per point, while growing: whether it has an unlabelled neighbour.
    frontier: Vec<bool>,
    sizes: Vec<u32>,
    contacts: Vec<(u32, u32)>,
    /// Per label, while renumbering: the root of its union-find tree.
    roots: Vec<u32>,
    remap: Vec<u32>,
    shapes: Vec<SegmentShape>,
    /// The shapes of the segments before the last merge, kept for their buffer.
    merged_shapes: Vec<SegmentShape>,
    supported: Vec<bool>,
    /// Per segment: its horizontal box in the base frame, `[min x, max x, min y, max y]`.
    footprints: Vec<[f32; 4]>,
    /// Point indices grouped by segment: segment `l` owns `members[starts[l]..starts[l + 1]]`.
    members: Vec<u32>,
    starts: Vec<u32>,
    hull_x: Vec<f32>,
    hull_y: Vec<f32>,
    components: usize,
}

impl SurfaceSegmenter {
    /// A new segmenter.
    pub fn new() -> Self {
        Self::default()
    }

    /// The labels of the last call, one per point: components numbered 0, 1, … in the order of
    /// their first point.
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// Number of components of the last call.
    pub fn component_count(&self) -> usize {
        self.components
    }

    /// Segments the points `above` (their pixels: row-major indices into `cloud`, increasing,
    /// each a valid point) with the normals of the same image; `radius_px` is the normals'
    /// window radius, `min_points` the size below which a segment joins a neighbour.
    #[allow(clippy::too_many_arguments)]
    pub fn segment(
        &mut self,
        cloud: &OrganizedCloud,
        normals: &Normals,
        above: &PointsAbove,
        noise: DepthNoise,
        params: &SurfaceParams,
        radius_px: usize,
        min_points: usize,
    ) {
        let (width, height) = (cloud.width(), cloud.height());
        let pixels = &above.pixel;
        let surface = Surface {
            x: cloud.x(),
            y: cloud.y(),
            z: cloud.z(),
            nx: normals.nx(),
            ny: normals.ny(),
            nz: normals.nz(),
            width,
            height,
            jump_per_m: params.jump_px_factor * cloud.pixel_angle_rad(),
            jump_sigmas: params.jump_sigmas,
            plane_sigmas: params.plane_sigmas,
            plane_normal_cos: params.plane_normal_cos,
            noise,
        };
        self.labels.clear();
        self.components = 0;
        if pixels.is_empty() || normals.nx().len() != width * height {
            self.labels.resize(pixels.len(), 0);
            self.components = usize::from(!pixels.is_empty());
            return;
        }
        self.slot.resize(width * height, NONE);
        self.column.clear();
        let mut split = RowMajor::new(width);
        for (k, &p) in pixels.iter().enumerate() {
            self.slot[p as usize] = k as u32;
            self.column.push(split.row_col(p).1 as u32);
        }
        let stride = ((radius_px as f32 * params.stride_factor).round() as usize).max(1);
        let crease = CreaseTest {
            min_concavity: params.min_concavity,
            fold_ratio: params.fold_ratio,
        };
        self.mark_seeds(&surface, pixels, stride, &crease);
        self.link_seeds(&surface, pixels);
        self.grow(&surface, pixels);
        self.label_rest(&surface, pixels);
        self.merge_segments(
            &surface,
            pixels,
            min_points,
            params.max_crease_border_fraction,
        );
        self.merge_attached_parts(&surface, above, 2 * stride, params);
        self.merge_contents(above, params, min_points);
        for &p in pixels {
            self.slot[p as usize] = NONE;
        }
    }

    /// Per point: whether it lies on a crease, whether it is a seed, and its bend along the
    /// row (the normalised concavity `stride` pixels to either side, negative: concave; NaN
    /// where there is none).
    fn mark_seeds(&mut self, s: &Surface<'_>, pixels: &[u32], stride: usize, crease: &CreaseTest) {
        self.crease.clear();
        self.seed.clear();
        self.bend.clear();
        let mut split = RowMajor::new(s.width);
        for &p in pixels {
            let (r, c) = split.row_col(p);
            let p = p as usize;
            let (on_crease, bend) = s.crease_and_bend(p, r, c, stride, crease);
            self.crease.push(on_crease);
            self.seed.push(!on_crease && !s.nx[p].is_nan());
            self.bend.push(bend);
        }
    }

    /// Union-find over the seeds' continuous right and lower neighbours; labels the seeds'
    /// components (others stay `NONE`).
    fn link_seeds(&mut self, s: &Surface<'_>, pixels: &[u32]) {
        let n = pixels.len();
        self.parent.clear();
        self.parent.extend(0..n as u32);
        for (k, &p) in pixels.iter().enumerate() {
            if !self.seed[k] {
                continue;
            }
            let p = p as usize;
            let c = self.column[k] as usize;
            for q in [(c + 1 < s.width).then_some(p + 1), Some(p + s.width)]
                .into_iter()
                .flatten()
            {
                let Some(&j) = self.slot.get(q) else { continue };
                if j != NONE && self.seed[j as usize] && s.continuous(p, q) {
                    union(&mut self.parent, k as u32, j);
                }
            }
        }
        self.labels.clear();
        self.labels.resize(n, NONE);
        let mut next = 0u32;
        for k in 0..n {
            if !self.seed[k] {
                continue;
            }
            let root = find(&mut self.parent, k as u32) as usize;
            if root == k {
                self.labels[k] = next;
                next += 1;
            } else {
                self.labels[k] = self.labels[root];
            }
        }
        self.components = next as usize;
    }

    /// The 4-neighbours (left, right, up, down) of point `k` at pixel `p` that hold a point,
    /// by point index.
    #[inline(always)]
    fn neighbours(&self, s: &Surface<'_>, k: usize, p: usize) -> [u32; 4] {
        let c = self.column[k] as usize;
        let at = |q: Option<usize>| q.and_then(|q| self.slot.get(q).copied()).unwrap_or(NONE);
        [
            at((c > 0).then(|| p - 1)),
            at((c + 1 < s.width).then_some(p + 1)),
            at(p.checked_sub(s.width)),
            at(Some(p + s.width)),
        ]
    }

    /// Breadth-first growth of the labelled points into the unlabelled ones, through
    /// continuous neighbours, from everything queued in `self.queue`.
    fn flood(&mut self, s: &Surface<'_>, pixels: &[u32]) {
        let mut head = 0;
        while let Some(&k) = self.queue.get(head) {
            head += 1;
            let p = pixels[k as usize] as usize;
            let label = self.labels[k as usize];
            for j in self.neighbours(s, k as usize, p) {
                if j != NONE
                    && self.labels[j as usize] == NONE
                    && s.continuous(p, pixels[j as usize] as usize)
                {
                    self.labels[j as usize] = label;
                    self.queue.push(j);
                }
            }
        }
        self.queue.clear();
    }

    /// Grows the seeds' labels into the points no seed holds, breadth first from every
    /// labelled point in index order. Only a labelled point next to an unlabelled one can
    /// label anything, and the unlabelled points are few (creases, points without a normal):
    /// they mark their neighbours, and only the marked labelled points are queued, in the
    /// same order as a queue of all of them (the same labels, without visiting the interior).
    fn grow(&mut self, s: &Surface<'_>, pixels: &[u32]) {
        let n = pixels.len();
        self.frontier.clear();
        self.frontier.resize(n, false);
        for (k, &p) in pixels.iter().enumerate() {
            if self.labels[k] != NONE {
                continue;
            }
            for j in self.neighbours(s, k, p as usize) {
                if let Some(f) = self.frontier.get_mut(j as usize) {
                    *f = true;
                }
            }
        }
        self.queue.clear();
        self.queue.extend(
            (0..n as u32).filter(|&k| self.labels[k as usize] != NONE && self.frontier[k as usize]),
        );
        self.flood(s, pixels);
    }

    /// Gives the points no seed reached components of their own.
    fn label_rest(&mut self, s: &Surface<'_>, pixels: &[u32]) {
        for k in 0..pixels.len() {
            if self.labels[k] != NONE {
                continue;
            }
            self.labels[k] = self.components as u32;
            self.components += 1;
            self.queue.push(k as u32);
            self.flood(s, pixels);
        }
    }

    /// Joins touching segments whose common border is mostly off creases, and each segment
    /// below `min_points` to the neighbour it shares the longest border with; renumbers in
    /// order of first point.
    fn merge_segments(
        &mut self,
        s: &Surface<'_>,
        pixels: &[u32],
        min_points: usize,
        max_crease_fraction: f32,
    ) {
        let m = self.components;
        self.sizes.clear();
        self.sizes.resize(m, 0);
        for (label, run) in label_runs(&self.labels) {
            self.sizes[label] += run.len() as u32;
        }
        // Border pairs as (lower label, higher label, on a crease), both labels' order kept.
        self.contacts.clear();
        for (k, &p) in pixels.iter().enumerate() {
            let p = p as usize;
            let a = self.labels[k];
            let [_, right, _, down] = self.neighbours(s, k, p);
            for j in [right, down] {
                if j == NONE {
                    continue;
                }
                let b = self.labels[j as usize];
                if a == b || !s.continuous(p, pixels[j as usize] as usize) {
                    continue;
                }
                let on_crease = self.crease[k] || self.crease[j as usize];
                self.contacts
                    .push((a.min(b), (a.max(b) << 1) | u32::from(on_crease)));
            }
        }
        self.contacts.sort_unstable();
        self.parent.clear();
        self.parent.extend(0..m as u32);
        // Per small segment: its best neighbour and the border length.
        self.remap.clear();
        self.remap.resize(2 * m, 0);
        let small = |l: u32| (self.sizes[l as usize] as usize) < min_points;
        let mut i = 0;
        while i < self.contacts.len() {
            let (a, b) = (self.contacts[i].0, self.contacts[i].1 >> 1);
            let start = i;
            let mut creased = 0usize;
            while i < self.contacts.len() && (self.contacts[i].0, self.contacts[i].1 >> 1) == (a, b)
            {
                creased += (self.contacts[i].1 & 1) as usize;
                i += 1;
            }
            let border = (i - start) as u32;
            if (creased as f32) < max_crease_fraction * border as f32 {
                union(&mut self.parent, a, b);
            }
            for (x, y) in [(a, b), (b, a)] {
                if small(x) && border > self.remap[2 * x as usize + 1] {
                    self.remap[2 * x as usize] = y;
                    self.remap[2 * x as usize + 1] = border;
                }
            }
        }
        for x in 0..m {
            if small(x as u32) && self.remap[2 * x + 1] > 0 {
                union(&mut self.parent, x as u32, self.remap[2 * x]);
            }
        }
        self.renumber();
    }

    /// Relabels every point by the root of its label in `self.parent`, numbering the merged
    /// components in order of their first point.
    fn renumber(&mut self) {
        // Each label's root once (labels are far fewer than points), then one lookup a point.
        self.roots.clear();
        self.roots
            .extend((0..self.components as u32).map(|l| find(&mut self.parent, l)));
        self.remap.clear();
        self.remap.resize(self.components, NONE);
        let mut next = 0u32;
        for label in &mut self.labels {
            let root = self.roots[*label as usize] as usize;
            if self.remap[root] == NONE {
                self.remap[root] = next;
                next += 1;
            }
            *label = self.remap[root];
        }
        self.components = next as usize;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::normals::{IntegralNormals, NormalParams};

    /// A camera looking straight down from 1 m at two boxes side by side that touch (one 10 cm,
    /// one 20 cm high), with the floor around: the floor is dropped, the boxes' points go in.
    fn two_touching_boxes() -> (OrganizedCloud, PointsAbove) {
        let (w, h) = (160usize, 120usize);
        let f = 131.25f32;
        let (mut x, mut y, mut z) = (vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]);
        let mut pixels = Vec::new();
        for r in 0..h {
            for c in 0..w {
                let i = r * w + c;
                let (u, v) = ((c as f32 - 79.5) / f, (r as f32 - 59.5) / f);
                // Footprints: box A x in [-0.15, 0), box B x in [0, 0.15), y in [-0.1, 0.1].
                let floor = 1.0f32;
                let mut depth = floor;
                for (x0, x1, top) in [(-0.15f32, 0.0f32, 0.9f32), (0.0, 0.15, 0.8)] {
                    let (px, py) = (u * top, v * top);
                    if (x0..x1).contains(&px) && (-0.1..0.1).contains(&py) {
                        depth = depth.min(top);
                    }
                }
                x[i] = u * depth;
                y[i] = v * depth;
                z[i] = depth;
                if depth < floor {
                    pixels.push(i as u32);
                }
            }
        }
        let cloud = OrganizedCloud::from_xyz(w, h, x, y, z).unwrap();
        let mut above = PointsAbove::default();
        for &p in &pixels {
            let [px, py, pz] = cloud.point(p as usize).unwrap();
            above.x.push(px);
            above.y.push(py);
            above.z.push(pz);
            above.height.push(1.0 - pz);
            above.pixel.push(p);
        }
        (cloud, above)
    }

    #[test]
    fn touching_boxes_of_different_height_are_cut_at_the_depth_jump() {
        let (cloud, above) = two_touching_boxes();
        let pixels = above.pixel.clone();
        let mut normals = Normals::default();
        let np = NormalParams::for_width(cloud.width());
        IntegralNormals::new().estimate(&cloud, &np, &mut normals);
        let mut s = SurfaceSegmenter::new();
        s.segment(
            &cloud,
            &normals,
            &above,
            DepthNoise::KINECT,
            &SurfaceParams::default(),
            np.radius_px,
            20,
        );
        assert_eq!(s.component_count(), 2);
        // Every point of one box has one label, and the two boxes have different ones.
        let label_of = |top: f32| {
            let mut l: Vec<u32> = pixels
                .iter()
                .zip(s.labels())
                .filter(|(p, _)| (cloud.z()[**p as usize] - top).abs() < 1e-3)
                .map(|(_, l)| *l)
                .collect();
            l.dedup();
            l
        };
        let (a, b) = (label_of(0.9), label_of(0.8));
        assert_eq!((a.len(), b.len()), (1, 1), "{a:?} {b:?}");
        assert_ne!(a, b);
    }

    #[test]
    fn a_v_shaped_valley_is_a_crease_and_a_ridge_is_not() {
        // Two planes meeting along the column axis, seen from 1 m: a valley (concave) and a
        // ridge (convex), each 40 mm deep over 0.2 m.
        for (sign, crease) in [(1.0f32, true), (-1.0, false)] {
            let (w, h) = (64usize, 48usize);
            let f = 52.5f32;
            let (mut x, mut y, mut z) = (vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]);
            for r in 0..h {
                for c in 0..w {
                    let i = r * w + c;
                    let (u, v) = ((c as f32 - 31.5) / f, (r as f32 - 23.5) / f);
                    // Depth of the fold surface z = 1 − sign·0.4·|x|, solved along the ray.
                    let depth = 1.0 / (1.0 + sign * 0.4 * u.abs());
                    x[i] = u * depth;
                    y[i] = v * depth;
                    z[i] = depth;
                }
            }
            let cloud = OrganizedCloud::from_xyz(w, h, x, y, z).unwrap();
            let mut normals = Normals::default();
            IntegralNormals::new().estimate(&cloud, &NormalParams::for_width(w), &mut normals);
            let s = Surface {
                x: cloud.x(),
                y: cloud.y(),
                z: cloud.z(),
                nx: normals.nx(),
                ny: normals.ny(),
                nz: normals.nz(),
                width: w,
                height: h,
                jump_per_m: 0.0,
                jump_sigmas: 0.0,
                plane_sigmas: 0.0,
                plane_normal_cos: 1.0,
                noise: DepthNoise::KINECT,
            };
            let test = CreaseTest {
                min_concavity: 0.15,
                fold_ratio: 0.7,
            };
            let centre = 24 * w + 32;
            assert_eq!(
                s.crease_and_bend(centre, 24, 32, 2, &test).0,
                crease,
                "sign {sign}"
            );
            // Far from the fold both faces are flat: no crease.
            assert!(!s.crease_and_bend(24 * w + 8, 24, 8, 2, &test).0);
        }
    }
}
