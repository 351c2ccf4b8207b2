//! Steps 5 and 6 of the organized segmentation (see the parent module's docs): the parts of one
//! object that the cuts separate join it, told apart by the shape of each segment.

use interfaces::ConvexHull;

use super::surface::{Surface, union};
use super::{NONE, SurfaceParams, SurfaceSegmenter};
use crate::grouping::{group_by_label, label_runs};
use crate::tabletop::{PointsAbove, footprint_hull_xy};

impl SurfaceSegmenter {
    /// Per segment: its [`SegmentShape`].
    fn measure_shapes(&mut self, s: &Surface<'_>, above: &PointsAbove, floating_m: f32) {
        self.shapes.clear();
        self.shapes.resize(self.components, SegmentShape::EMPTY);
        for (label, run) in label_runs(&self.labels) {
            // The run's shape in registers, updated in point order as before (the same sums).
            let mut e = self.shapes[label];
            for k in run {
                let h = above.height[k];
                let x = s.x[above.pixel[k] as usize];
                // Plain comparisons (a NaN keeps the bound, as `f32::min` would, without its
                // blend per call).
                e.left = if x < e.left { x } else { e.left };
                e.right = if x > e.right { x } else { e.right };
                e.top = if h > e.top { h } else { e.top };
                e.bottom = if h < e.bottom { h } else { e.bottom };
                e.height_sum += h;
                e.points += 1.0;
                e.low_points += f32::from(u8::from(h <= floating_m));
                let bend = self.bend[k];
                if !bend.is_nan() {
                    e.bend_sum += bend;
                    e.bend_points += 1.0;
                }
            }
            self.shapes[label] = e;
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
            let [_, right, up, down] = self.neighbours(s, k, p);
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
    pub(super) fn merge_attached_parts(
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
        self.fold_shapes();
    }

    /// The shapes of the segments `renumber` just merged, from those of their parts (one pass
    /// over the segments instead of one over the points).
    fn fold_shapes(&mut self) {
        let mut merged = std::mem::take(&mut self.merged_shapes);
        merged.clear();
        merged.resize(self.components, SegmentShape::EMPTY);
        for (l, shape) in self.shapes.iter().enumerate() {
            let into = self.remap[self.roots[l] as usize] as usize;
            merged[into] = merged[into].joined(shape);
        }
        self.merged_shapes = std::mem::replace(&mut self.shapes, merged);
    }

    /// Joins each segment that lies inside another's footprint and does not rest on its top
    /// to that other (module docs, step 6), with the shapes `merge_attached_parts` left: at least `min_contents_fraction` of its points lie
    /// within `contents_margin_m` of the other's footprint hull, its bottom lies more than
    /// `support_band_m` below the other's top, and the other reaches down to it (its bottom at
    /// most `contents_floor_m` higher); a segment smaller than `min_points` (a fragment, not an
    /// object) needs only the footprint test. Renumbers.
    pub(super) fn merge_contents(
        &mut self,
        above: &PointsAbove,
        params: &SurfaceParams,
        min_points: usize,
    ) {
        let m = self.components;
        if m < 2 {
            return;
        }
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
        for (label, run) in label_runs(&self.labels) {
            let mut f = self.footprints[label];
            for (&x, &y) in above.x[run.clone()].iter().zip(&above.y[run]) {
                // Plain comparisons: the points above are finite.
                f = [
                    if x < f[0] { x } else { f[0] },
                    if x > f[1] { x } else { f[1] },
                    if y < f[2] { y } else { f[2] },
                    if y > f[3] { y } else { f[3] },
                ];
            }
            self.footprints[label] = f;
        }
        group_by_label(
            &self.labels,
            m,
            &mut self.starts,
            &mut self.members,
            &mut self.remap,
        );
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
pub(super) struct SegmentShape {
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

    /// The shape of the union of two segments.
    fn joined(&self, other: &SegmentShape) -> SegmentShape {
        SegmentShape {
            left: self.left.min(other.left),
            right: self.right.max(other.right),
            top: self.top.max(other.top),
            bottom: self.bottom.min(other.bottom),
            height_sum: self.height_sum + other.height_sum,
            points: self.points + other.points,
            low_points: self.low_points + other.low_points,
            bend_sum: self.bend_sum + other.bend_sum,
            bend_points: self.bend_points + other.bend_points,
        }
    }

    fn mean_height(&self) -> f32 {
        self.height_sum / self.points.max(1.0)
    }

    fn mean_bend(&self) -> f32 {
        self.bend_sum / self.bend_points.max(1.0)
    }
}
