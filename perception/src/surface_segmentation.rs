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

use crate::cloud::OrganizedCloud;
use crate::depth_noise::DepthNoise;
use crate::normals::Normals;
use crate::tabletop::{PointsAbove, footprint_hull_xy};
use interfaces::ConvexHull;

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

/// The thresholds of the crease test.
#[derive(Debug, Clone, Copy)]
struct CreaseTest {
    min_concavity: f32,
    fold_ratio: f32,
}

/// No point at this pixel / no label yet.
const NONE: u32 = u32::MAX;

/// Organized segmenter with reusable buffers.
#[derive(Debug, Default)]
pub struct SurfaceSegmenter {
    /// Per pixel: index of its point, or `NONE`; all `NONE` between calls.
    slot: Vec<u32>,
    seed: Vec<bool>,
    crease: Vec<bool>,
    bend: Vec<f32>,
    parent: Vec<u32>,
    labels: Vec<u32>,
    queue: Vec<u32>,
    sizes: Vec<u32>,
    contacts: Vec<(u32, u32)>,
    remap: Vec<u32>,
    shapes: Vec<SegmentShape>,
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

/// Everything the per-pixel tests read, borrowed once.
#[derive(Clone, Copy)]
struct Surface<'a> {
    x: &'a [f32],
    y: &'a [f32],
    z: &'a [f32],
    nx: &'a [f32],
    ny: &'a [f32],
    nz: &'a [f32],
    width: usize,
    height: usize,
    jump_per_m: f32,
    jump_sigmas: f32,
    plane_sigmas: f32,
    plane_normal_cos: f32,
    noise: DepthNoise,
}

impl Surface<'_> {
    /// True when pixels `p` and `q` (both valid points) are one surface (module docs).
    #[inline(always)]
    fn continuous(&self, p: usize, q: usize) -> bool {
        let (zp, zq) = (self.z[p], self.z[q]);
        let near = if zp < zq { zp } else { zq };
        let sigma = self.noise.sigma_m(near);
        if (zp - zq).abs() <= self.jump_per_m * near + self.jump_sigmas * sigma {
            return true;
        }
        let (n, m) = (
            [self.nx[p], self.ny[p], self.nz[p]],
            [self.nx[q], self.ny[q], self.nz[q]],
        );
        // Without a normal (NaN) there is no tangent plane.
        let agree = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
        if agree.is_nan() || agree < self.plane_normal_cos {
            return false;
        }
        let d = [self.x[q] - self.x[p], self.y[q] - self.y[p], zq - zp];
        (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]).abs() <= self.plane_sigmas * sigma
    }

    /// Concavity of the normals at `a` and `b`: `(n_b − n_a) · (p_b − p_a)` and `|p_b − p_a|`;
    /// `None` when either has no normal.
    #[inline(always)]
    fn concavity(&self, a: usize, b: usize) -> Option<(f32, f32)> {
        let dn = [
            self.nx[b] - self.nx[a],
            self.ny[b] - self.ny[a],
            self.nz[b] - self.nz[a],
        ];
        let d = [
            self.x[b] - self.x[a],
            self.y[b] - self.y[a],
            self.z[b] - self.z[a],
        ];
        let dot = dn[0] * d[0] + dn[1] * d[1] + dn[2] * d[2];
        // NaN (no normal or no point) fails the comparison.
        if !dot.is_finite() {
            return None;
        }
        Some((dot, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()))
    }

    /// True when pixel `p` lies on a concave fold at `stride` pixels: the normals `stride`
    /// pixels to either side turn towards each other by more than `crease.min_concavity`, and
    /// those `2 × stride` away by not much more (a fold's normals are those of its two faces at
    /// any distance; on a smoothly curved concave surface, the inside of a bowl, the turn grows
    /// with the distance).
    #[inline(always)]
    fn on_crease(&self, p: usize, stride: usize, crease: &CreaseTest) -> bool {
        let (r, c) = (p / self.width, p % self.width);
        let folded = |step: usize, reach: usize| {
            let Some((dot, len)) = self.concavity(p - step, p + step) else {
                return false;
            };
            let near = dot / len.max(1e-6);
            if near >= -crease.min_concavity {
                return false;
            }
            let wide = if reach >= 2 * stride {
                self.concavity(p - 2 * step, p + 2 * step)
            } else {
                None
            };
            wide.is_none_or(|(dot, len)| near <= crease.fold_ratio * dot / len.max(1e-6))
        };
        let (right, below) = (self.width - 1 - c, self.height - 1 - r);
        (c.min(right) >= stride && folded(stride, c.min(right)))
            || (r.min(below) >= stride && folded(stride * self.width, r.min(below)))
    }
}

fn find(parent: &mut [u32], mut a: u32) -> u32 {
    while parent[a as usize] != a {
        let up = parent[parent[a as usize] as usize];
        parent[a as usize] = up;
        a = up;
    }
    a
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index is the root: components keep the order of their first point.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi as usize] = lo;
    }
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
        for (k, &p) in pixels.iter().enumerate() {
            self.slot[p as usize] = k as u32;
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
        self.merge_contents(&surface, above, params, min_points);
        for &p in pixels {
            self.slot[p as usize] = NONE;
        }
    }

    fn mark_seeds(&mut self, s: &Surface<'_>, pixels: &[u32], stride: usize, crease: &CreaseTest) {
        self.crease.clear();
        self.crease.extend(
            pixels
                .iter()
                .map(|&p| s.on_crease(p as usize, stride, crease)),
        );
        self.seed.clear();
        self.seed.extend(
            pixels
                .iter()
                .zip(&self.crease)
                .map(|(&p, &crease)| !crease && !s.nx[p as usize].is_nan()),
        );
        // The bend along the row: the normalised concavity `stride` pixels to either side
        // (negative: concave), NaN where there is none.
        self.bend.clear();
        self.bend.extend(pixels.iter().map(|&p| {
            let p = p as usize;
            let c = p % s.width;
            if c < stride || c + stride >= s.width {
                return f32::NAN;
            }
            s.concavity(p - stride, p + stride)
                .map_or(f32::NAN, |(dot, len)| dot / len.max(1e-6))
        }));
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
            let c = p % s.width;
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

    /// The 4-neighbours of pixel `p` that hold a point, by point index.
    #[inline(always)]
    fn neighbours(&self, s: &Surface<'_>, p: usize) -> [u32; 4] {
        let c = p % s.width;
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
            for j in self.neighbours(s, p) {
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

    fn grow(&mut self, s: &Surface<'_>, pixels: &[u32]) {
        self.queue.clear();
        self.queue
            .extend((0..pixels.len() as u32).filter(|&k| self.labels[k as usize] != NONE));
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
        for &l in &self.labels {
            self.sizes[l as usize] += 1;
        }
        // Border pairs as (lower label, higher label, on a crease), both labels' order kept.
        self.contacts.clear();
        for (k, &p) in pixels.iter().enumerate() {
            let p = p as usize;
            let a = self.labels[k];
            let [_, right, _, down] = self.neighbours(s, p);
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
        self.remap.clear();
        self.remap.resize(self.components, NONE);
        let mut next = 0u32;
        for k in 0..self.labels.len() {
            let root = find(&mut self.parent, self.labels[k]) as usize;
            if self.remap[root] == NONE {
                self.remap[root] = next;
                next += 1;
            }
            self.labels[k] = self.remap[root];
        }
        self.components = next as usize;
    }

    /// Per segment: its [`SegmentShape`].
    fn measure_shapes(&mut self, s: &Surface<'_>, above: &PointsAbove, floating_m: f32) {
        self.shapes.clear();
        self.shapes.resize(self.components, SegmentShape::EMPTY);
        for (k, (&p, &h)) in above.pixel.iter().zip(&above.height).enumerate() {
            let e = &mut self.shapes[self.labels[k] as usize];
            let x = s.x[p as usize];
            e.left = e.left.min(x);
            e.right = e.right.max(x);
            e.top = e.top.max(h);
            e.bottom = e.bottom.min(h);
            e.height_sum += h;
            e.points += 1.0;
            e.low_points += f32::from(u8::from(h <= floating_m));
            let bend = self.bend[k];
            if !bend.is_nan() {
                e.bend_sum += bend;
                e.bend_points += 1.0;
            }
        }
    }

    /// Pairs of segments that meet, as `(a, b << 1 | kind)` in `self.contacts`: kind 0 when `b`
    /// is seen over the upper edge of `a` (a depth jump up the image from `a` to `b`, across
    /// at most `reach` pixels without a point of either), kind 1 when they touch on one
    /// surface (continuous neighbours; listed both ways).
    fn find_contacts(&mut self, s: &Surface<'_>, pixels: &[u32], reach: usize) {
        self.contacts.clear();
        for (k, &p) in pixels.iter().enumerate() {
            let p = p as usize;
            let a = self.labels[k];
            let [_, right, up, down] = self.neighbours(s, p);
            for j in [right, down] {
                if j != NONE {
                    let b = self.labels[j as usize];
                    if a != b && s.continuous(p, pixels[j as usize] as usize) {
                        self.contacts.push((a, (b << 1) | 1));
                        self.contacts.push((b, (a << 1) | 1));
                    }
                }
            }
            if up != NONE && self.labels[up as usize] == a {
                continue;
            }
            // The first point above, across holes and pixels below the band.
            let mut q = p;
            for _ in 0..reach {
                let Some(next) = q.checked_sub(s.width) else {
                    break;
                };
                q = next;
                let j = self.slot[q];
                if j == NONE {
                    continue;
                }
                let b = self.labels[j as usize];
                if b != a && s.z[q] > s.z[p] && !s.continuous(p, q) {
                    self.contacts.push((a, b << 1));
                }
                break;
            }
        }
        self.contacts.sort_unstable();
    }

    /// Joins the parts of one object that the surface cuts separate (module docs, step 5):
    ///
    /// - *The inside of an open container*: segment `b` seen over the upper edge of `a`, whose
    ///   lateral extent (camera x) lies within `a`'s, whose top is as high as `a`'s (within
    ///   `rim_m`: one rim), which lies mostly below that rim (mean height at least `rim_m`
    ///   below) and is concave along the rows (mean bend at least `min_inside_bend`) is the far inner
    ///   wall of the container whose near outer wall is `a`. An object standing behind another
    ///   is wider than it seen from the camera, of another height, shows its top face or a
    ///   flat or convex face.
    /// - *A part that hangs on an object*: a smaller segment `b` touching `a` on one surface,
    ///   with at most `max_hanging_low_fraction` of its points within `floating_m` of the support (it does not stand
    ///   on it), that rests on no neighbour (no neighbour's top within `support_band_m` of its
    ///   bottom) and whose middle height is below `a`'s top by more than `rim_m` (it hangs on
    ///   `a`'s side): a handle, a spout. An object standing on another starts at the other's
    ///   top; one standing on the support starts at it.
    fn merge_attached_parts(
        &mut self,
        s: &Surface<'_>,
        above: &PointsAbove,
        min_border: usize,
        params: &SurfaceParams,
    ) {
        self.measure_shapes(s, above, params.floating_m);
        self.find_contacts(s, &above.pixel, 4 * min_border);
        self.parent.clear();
        self.parent.extend(0..self.components as u32);
        let rim_m = params.rim_tolerance_m;
        // A segment rests on a neighbour whose top is at its bottom (within the support band).
        self.supported.clear();
        self.supported.resize(self.components, false);
        for &(a, b) in &self.contacts {
            let (ea, eb) = (self.shapes[a as usize], self.shapes[(b >> 1) as usize]);
            if (ea.bottom - eb.top).abs() <= params.support_band_m {
                self.supported[a as usize] = true;
            }
        }
        let mut i = 0;
        while i < self.contacts.len() {
            let pair = self.contacts[i];
            let start = i;
            while i < self.contacts.len() && self.contacts[i] == pair {
                i += 1;
            }
            let (a, b, touching) = (pair.0, pair.1 >> 1, pair.1 & 1 == 1);
            let (ea, eb) = (self.shapes[a as usize], self.shapes[b as usize]);
            let joined = if touching {
                eb.points < ea.points
                    && eb.low_points <= params.max_hanging_low_fraction * eb.points
                    && !self.supported[b as usize]
                    && (eb.top + eb.bottom) / 2.0 < ea.top - rim_m
            } else {
                // The cut between the near wall and the inside runs somewhere through the rim's
                // sides: a tenth of the wall's width either way.
                let margin = rim_m / 2.0 + 0.1 * (ea.right - ea.left);
                let within = eb.left >= ea.left - margin && eb.right <= ea.right + margin;
                within
                    && (eb.top - ea.top).abs() <= rim_m
                    && eb.mean_height() <= ea.top - rim_m
                    && eb.mean_bend() <= -params.min_inside_bend
            };
            if joined && i - start >= min_border {
                union(&mut self.parent, a, b);
            }
        }
        self.renumber();
    }

    /// Joins each segment that lies inside another's footprint and does not rest on its top
    /// to that other (module docs, step 6): at least `min_contents_fraction` of its points lie
    /// within `contents_margin_m` of the other's footprint hull, its bottom lies more than
    /// `support_band_m` below the other's top, and the other reaches down to it (its bottom at
    /// most `contents_floor_m` higher); a segment smaller than `min_points` (a fragment, not an
    /// object) needs only the footprint test. Renumbers.
    fn merge_contents(
        &mut self,
        s: &Surface<'_>,
        above: &PointsAbove,
        params: &SurfaceParams,
        min_points: usize,
    ) {
        let m = self.components;
        if m < 2 {
            return;
        }
        self.measure_shapes(s, above, params.floating_m);
        self.measure_footprints(above);
        self.parent.clear();
        self.parent.extend(0..m as u32);
        let margin = params.contents_margin_m;
        let mut hulls: Vec<Option<ConvexHull>> = vec![None; m];
        for b in 0..m {
            let fb = self.footprints[b];
            let eb = self.shapes[b];
            // A fragment too small for an object (isolated points the cuts left) needs no
            // height test: it is part of what it lies in, not an obstacle inside it.
            let fragment = (eb.points as usize) < min_points;
            // Each segment joins one other: the one with the smallest footprint that holds it
            // (a fragment between two stacked boxes must not join them).
            let mut best: Option<(usize, f32)> = None;
            for (a, hull) in hulls.iter_mut().enumerate() {
                let (fa, ea) = (self.footprints[a], self.shapes[a]);
                let within = fb[0] >= fa[0] - margin
                    && fb[1] <= fa[1] + margin
                    && fb[2] >= fa[2] - margin
                    && fb[3] <= fa[3] + margin;
                let lies_in = eb.bottom < ea.top - params.support_band_m
                    && ea.bottom <= eb.bottom + params.contents_floor_m;
                let area = (fa[1] - fa[0]) * (fa[3] - fa[2]);
                if a == b
                    || !within
                    || !(fragment || lies_in)
                    || best.is_some_and(|(_, smallest)| smallest <= area)
                {
                    continue;
                }
                if hull.is_none() {
                    *hull = Some(self.footprint_of(above, a));
                }
                if let Some(hull) = hull
                    && self.inside_fraction(above, b, hull, margin) >= params.min_contents_fraction
                {
                    best = Some((a, area));
                }
            }
            if let Some((a, _)) = best {
                union(&mut self.parent, a as u32, b as u32);
            }
        }
        self.renumber();
    }

    /// Per segment: its horizontal box (`self.footprints`) and its points grouped
    /// (`self.members`, `self.starts`).
    fn measure_footprints(&mut self, above: &PointsAbove) {
        let m = self.components;
        self.footprints.clear();
        self.footprints.resize(
            m,
            [
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::INFINITY,
                f32::NEG_INFINITY,
            ],
        );
        self.starts.clear();
        self.starts.resize(m + 1, 0);
        for (k, (&x, &y)) in above.x.iter().zip(&above.y).enumerate() {
            let l = self.labels[k] as usize;
            let f = &mut self.footprints[l];
            *f = [f[0].min(x), f[1].max(x), f[2].min(y), f[3].max(y)];
            self.starts[l + 1] += 1;
        }
        for l in 0..m {
            self.starts[l + 1] += self.starts[l];
        }
        self.members.clear();
        self.members.resize(self.labels.len(), 0);
        self.remap.clear();
        self.remap.extend_from_slice(&self.starts[..m]);
        for (k, &l) in self.labels.iter().enumerate() {
            let slot = &mut self.remap[l as usize];
            self.members[*slot as usize] = k as u32;
            *slot += 1;
        }
    }

    /// The points of segment `l`.
    fn members_of(&self, l: usize) -> &[u32] {
        &self.members[self.starts[l] as usize..self.starts[l + 1] as usize]
    }

    /// The convex hull of segment `a`'s horizontal footprint.
    fn footprint_of(&mut self, above: &PointsAbove, a: usize) -> ConvexHull {
        let (mut xs, mut ys) = (
            std::mem::take(&mut self.hull_x),
            std::mem::take(&mut self.hull_y),
        );
        xs.clear();
        ys.clear();
        for &k in self.members_of(a) {
            xs.push(above.x[k as usize]);
            ys.push(above.y[k as usize]);
        }
        let hull = footprint_hull_xy(&xs, &ys);
        (self.hull_x, self.hull_y) = (xs, ys);
        hull
    }

    /// Fraction of segment `b`'s points within `margin_m` of `hull` (each moved `margin_m`
    /// towards the hull's centre before the test).
    fn inside_fraction(
        &self,
        above: &PointsAbove,
        b: usize,
        hull: &ConvexHull,
        margin_m: f32,
    ) -> f32 {
        let vertices = hull.vertices();
        if vertices.len() < 3 {
            return 0.0;
        }
        let n = vertices.len() as f64;
        let centre = vertices
            .iter()
            .fold([0.0, 0.0], |c, v| [c[0] + v[0] / n, c[1] + v[1] / n]);
        let members = self.members_of(b);
        let mut wedge = 0;
        let inside = members
            .iter()
            .filter(|&&k| {
                let p = [
                    f64::from(above.x[k as usize]),
                    f64::from(above.y[k as usize]),
                ];
                let (dx, dy) = (centre[0] - p[0], centre[1] - p[1]);
                let step = (f64::from(margin_m) / dx.hypot(dy).max(1e-9)).min(1.0);
                hull.contains_from([p[0] + step * dx, p[1] + step * dy], &mut wedge)
            })
            .count();
        inside as f32 / members.len().max(1) as f32
    }
}

/// What the merging of attached parts needs to know of a segment.
#[derive(Debug, Clone, Copy)]
struct SegmentShape {
    /// Smallest and largest camera x, metres.
    left: f32,
    right: f32,
    /// Largest and smallest height above the support, metres.
    top: f32,
    bottom: f32,
    height_sum: f32,
    points: f32,
    /// Points at most `floating_m` above the support.
    low_points: f32,
    bend_sum: f32,
    bend_points: f32,
}

impl SegmentShape {
    const EMPTY: SegmentShape = SegmentShape {
        left: f32::INFINITY,
        right: f32::NEG_INFINITY,
        top: f32::NEG_INFINITY,
        bottom: f32::INFINITY,
        height_sum: 0.0,
        points: 0.0,
        low_points: 0.0,
        bend_sum: 0.0,
        bend_points: 0.0,
    };

    fn mean_height(&self) -> f32 {
        self.height_sum / self.points.max(1.0)
    }

    fn mean_bend(&self) -> f32 {
        self.bend_sum / self.bend_points.max(1.0)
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
            assert_eq!(s.on_crease(centre, 2, &test), crease, "sign {sign}");
            // Far from the fold both faces are flat: no crease.
            assert!(!s.on_crease(24 * w + 8, 2, &test));
        }
    }
}
