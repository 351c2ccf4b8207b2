//! Two-dimensional convex hulls (Andrew's monotone chain) and point-in-hull tests: the support
//! polygon and object footprints of perception, the planner's footprints, the sim's silhouettes.

/// How far [`ConvexHull::of_xy`] may lie inside the exact hull, metres (1 mm, below a depth
/// camera's noise at arm's length).
pub const XY_HULL_TOLERANCE_M: f64 = 0.001;

/// Most columns [`ConvexHull::of_xy`] uses; wider point sets get wider columns.
const MAX_XY_COLUMNS: usize = 4096;

/// A convex polygon, counter-clockwise, without repeated or collinear vertices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConvexHull {
    vertices: Vec<[f64; 2]>,
}

// Inlined across crates: the point-in-hull tests of perception's hot loops call it per point.
#[inline(always)]
fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// One monotone chain: the points in order, keeping only strict left turns.
fn chain(points: impl Iterator<Item = [f64; 2]>) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    for p in points {
        while out.len() >= 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0 {
            out.pop();
        }
        out.push(p);
    }
    out
}

impl ConvexHull {
    /// The convex hull of `points` (any order; non-finite points are ignored). Fewer than three
    /// non-collinear points give a degenerate hull that contains nothing.
    pub fn of_points(points: &[[f64; 2]]) -> Self {
        let mut sorted: Vec<[f64; 2]> = points
            .iter()
            .copied()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .collect();
        sorted.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        Self::of_sorted_points(sorted)
    }

    /// The convex hull of finite points already sorted by x, then y (as [`of_points`] sorts
    /// them; not checked): no sort, linear time.
    ///
    /// [`of_points`]: Self::of_points
    pub fn of_sorted_points(mut sorted: Vec<[f64; 2]>) -> Self {
        sorted.dedup();
        if sorted.len() < 3 {
            return ConvexHull { vertices: sorted };
        }
        let mut hull = chain(sorted.iter().copied());
        let upper = chain(sorted.iter().rev().copied());
        // Each chain ends where the other starts.
        hull.pop();
        hull.extend_from_slice(&upper[..upper.len() - 1]);
        ConvexHull { vertices: hull }
    }

    /// The convex hull of the horizontal projection of points (`[x, y]`, e.g. of 3-D points in
    /// a z-up frame), to within [`XY_HULL_TOLERANCE_M`], in O(n): per column of that width
    /// along x only the points with the smallest and the largest y are kept (every other point
    /// of the column lies within the column width of the segment between them), then the few
    /// hundred kept points go through the exact monotone chain. The result lies inside the
    /// exact hull. Non-finite points are ignored.
    pub fn of_xy<I>(points: I) -> Self
    where
        I: IntoIterator<Item = [f32; 2]> + Clone,
    {
        let finite = |p: &[f32; 2]| p[0].is_finite() && p[1].is_finite();
        let (lo, hi) = points
            .clone()
            .into_iter()
            .filter(finite)
            // Plain comparisons: the points are finite, so the NaN handling of `f32::min` is
            // not needed (it costs a blend per point).
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                (
                    if p[0] < lo { p[0] } else { lo },
                    if p[0] > hi { p[0] } else { hi },
                )
            });
        if lo > hi {
            return Self::default();
        }
        let range = f64::from(hi) - f64::from(lo);
        let width = XY_HULL_TOLERANCE_M.max(range / MAX_XY_COLUMNS as f64);
        let columns = (range / width) as usize + 1;
        let per_width = 1.0 / width;
        // Per column: the point with the smallest y and the one with the largest.
        let mut extremes = vec![([0.0f32; 2], [0.0f32; 2], false); columns];
        for p in points.into_iter().filter(finite) {
            let c = (((f64::from(p[0]) - f64::from(lo)) * per_width) as usize).min(columns - 1);
            let e = &mut extremes[c];
            if !e.2 {
                *e = (p, p, true);
            } else if p[1] < e.0[1] {
                e.0 = p;
            } else if p[1] > e.1[1] {
                e.1 = p;
            }
        }
        Self::of_column_extremes(
            extremes
                .iter()
                .filter(|e| e.2)
                .map(|e| [e.0, e.1].map(|p| [f64::from(p[0]), f64::from(p[1])])),
        )
    }

    /// The convex hull of points binned into columns along x, given as each column's two
    /// extreme points (any order within a pair; the same point twice for a column of one), the
    /// columns in increasing x, each holding the points of an x-interval that lies wholly
    /// before the next column's: that sequence, each pair put in (x, y) order, is sorted as
    /// [`of_points`] sorts, so the hull needs no sort. Non-finite points are ignored.
    ///
    /// [`of_points`]: Self::of_points
    pub fn of_column_extremes(columns: impl Iterator<Item = [[f64; 2]; 2]>) -> Self {
        let finite = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
        let mut sorted = Vec::with_capacity(columns.size_hint().0 * 2);
        for [a, b] in columns {
            let in_order = a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])).is_le();
            let (first, second) = if in_order { (a, b) } else { (b, a) };
            sorted.extend([first, second].into_iter().filter(finite));
        }
        Self::of_sorted_points(sorted)
    }

    /// The principal axes of the enclosed area, from its second moments: `axes[0]` the major
    /// one (x ≥ 0; y > 0 when x is 0), `axes[1]` it turned +90°. `None` for a degenerate hull.
    ///
    /// The area is used rather than the points the hull came from because a depth camera
    /// samples the visible faces unevenly: a side wall seen at a slant projects to a dense line
    /// that would tilt the axes of the points.
    pub fn principal_axes(&self) -> Option<[[f64; 2]; 2]> {
        let v = &self.vertices;
        if v.len() < 3 {
            return None;
        }
        let o = v[0];
        let (mut area2, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..v.len() {
            let (x0, y0) = (v[i][0] - o[0], v[i][1] - o[1]);
            let j = (i + 1) % v.len();
            let (x1, y1) = (v[j][0] - o[0], v[j][1] - o[1]);
            let a = x0 * y1 - x1 * y0;
            area2 += a;
            sx += (x0 + x1) * a;
            sy += (y0 + y1) * a;
            sxx += (x0 * x0 + x0 * x1 + x1 * x1) * a;
            syy += (y0 * y0 + y0 * y1 + y1 * y1) * a;
            sxy += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * a;
        }
        let area = 0.5 * area2;
        if area <= 0.0 || !area.is_finite() {
            return None;
        }
        let (cx, cy) = (sx / (6.0 * area), sy / (6.0 * area));
        let cxx = sxx / (12.0 * area) - cx * cx;
        let cyy = syy / (12.0 * area) - cy * cy;
        let cxy = sxy / (24.0 * area) - cx * cy;
        let angle = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
        let (s, c) = angle.sin_cos();
        let major = if c < 0.0 || (c == 0.0 && s < 0.0) {
            [-c, -s]
        } else {
            [c, s]
        };
        Some([major, [-major[1], major[0]]])
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Enclosed area, square metres (0 for a degenerate hull).
    pub fn area(&self) -> f64 {
        let v = &self.vertices;
        if v.len() < 3 {
            return 0.0;
        }
        let twice: f64 = (0..v.len())
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        0.5 * twice
    }

    /// A disc inside the hull, as its centre (the vertices' mean) and squared radius (the
    /// distance from the centre to the nearest edge's line, less 1 nm so that rounding cannot
    /// carry it past an edge): every point strictly inside it is inside the hull, which a
    /// caller testing many points can check first with one distance. `None` for a degenerate
    /// hull.
    pub fn inner_disc(&self) -> Option<([f64; 2], f64)> {
        let v = &self.vertices;
        let n = v.len();
        if n < 3 {
            return None;
        }
        let centre = v
            .iter()
            .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]])
            .map(|s| s / n as f64);
        let radius = self.depth_inside(centre) - 1e-9;
        (radius > 0.0 && radius.is_finite()).then_some((centre, radius * radius))
    }

    /// How far `p` lies inside the hull: its distance to the nearest edge's line, positive
    /// inside, negative outside (then the distance to the line it lies beyond the most). A point
    /// lies inside by at least `m` exactly when this is `m` or more. Negative infinity for a
    /// degenerate hull.
    pub fn depth_inside(&self, p: [f64; 2]) -> f64 {
        let v = &self.vertices;
        let n = v.len();
        if n < 3 {
            return f64::NEG_INFINITY;
        }
        v.iter().enumerate().fold(f64::INFINITY, |depth, (i, &a)| {
            let b = v[(i + 1) % n];
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            depth.min(cross(a, b, p) / length)
        })
    }

    /// True when `p` lies inside or on the boundary; `O(log n)` by bisecting the fan of
    /// triangles around the first vertex.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.contains_from(p, &mut 0)
    }

    /// [`contains`](Self::contains), trying first the fan triangle `*wedge` (the one that held
    /// the previous point; updated): neighbouring pixels mostly share it, which saves the
    /// bisection. Same answer for any `wedge`.
    #[inline(always)]
    pub fn contains_from(&self, p: [f64; 2], wedge: &mut usize) -> bool {
        let v = &self.vertices;
        let n = v.len();
        if n < 3 {
            return false;
        }
        let o = v[0];
        if cross(o, v[1], p) < 0.0 || cross(o, v[n - 1], p) > 0.0 {
            return false;
        }
        // The wedge (v[k], v[k + 1]) around v[0] that holds p: the last k in 1..n-1 with p
        // left of or on the ray o → v[k] (the sign changes once along the fan).
        let k = *wedge;
        if (1..n - 1).contains(&k)
            && cross(o, v[k], p) >= 0.0
            && (k + 1 == n - 1 || cross(o, v[k + 1], p) < 0.0)
        {
            return cross(v[k], v[k + 1], p) >= 0.0;
        }
        let (mut lo, mut hi) = (1, n - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if cross(o, v[mid], p) >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        *wedge = lo;
        cross(v[lo], v[hi], p) >= 0.0
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn square_with_interior_and_collinear_points() {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [0.0, 0.5],
            [1.0, 1.0],
        ];
        let h = ConvexHull::of_points(&pts);
        assert_eq!(
            h.vertices(),
            &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
        assert!((h.area() - 1.0).abs() < 1e-12);
        assert!(h.contains([0.5, 0.5]) && h.contains([1.0, 0.3]) && h.contains([0.0, 0.0]));
        assert!(!h.contains([1.01, 0.5]) && !h.contains([-0.1, -0.1]) && !h.contains([0.5, 1.2]));
        for (p, depth) in [
            ([0.5, 0.5], 0.5),
            ([0.9, 0.5], 0.1),
            ([0.3, 0.05], 0.05),
            ([1.0, 0.5], 0.0),
            ([1.2, 0.5], -0.2),
            ([1.2, 1.3], -0.3),
        ] {
            assert!((h.depth_inside(p) - depth).abs() < 1e-12, "{p:?}");
        }
        assert_eq!(
            ConvexHull::of_points(&[[0.0, 0.0], [1.0, 0.0]]).depth_inside([0.5, 0.0]),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn degenerate_inputs_contain_nothing() {
        assert!(!ConvexHull::of_points(&[]).contains([0.0, 0.0]));
        let line = ConvexHull::of_points(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]);
        assert!(line.vertices().len() < 3 && !line.contains([1.0, 1.0]));
        let nan = ConvexHull::of_points(&[[f64::NAN, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(nan.vertices().len(), 3);
    }

    /// Brute force: a point is inside a convex CCW polygon when it is left of every edge.
    fn inside_brute(v: &[[f64; 2]], p: [f64; 2]) -> bool {
        (0..v.len()).all(|i| cross(v[i], v[(i + 1) % v.len()], p) >= 0.0)
    }

    #[test]
    fn random_sets_agree_with_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..200 {
            let n = rng.random_range(3..60);
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
                .collect();
            let h = ConvexHull::of_points(&pts);
            let v = h.vertices();
            // Every input point is inside; every vertex is an input point; turns are strict.
            for &p in &pts {
                assert!(inside_brute(v, p));
            }
            for i in 0..v.len() {
                assert!(pts.contains(&v[i]));
                assert!(cross(v[i], v[(i + 1) % v.len()], v[(i + 2) % v.len()]) > 0.0);
            }
            let mut wedge = 0;
            for _ in 0..50 {
                let q = [rng.random_range(-1.2..1.2), rng.random_range(-1.2..1.2)];
                assert_eq!(h.contains(q), inside_brute(v, q), "{q:?}");
                // Any remembered wedge gives the same answer.
                assert_eq!(h.contains_from(q, &mut wedge), inside_brute(v, q), "{q:?}");
                let mut stale = rng.random_range(0..v.len() + 2);
                assert_eq!(h.contains_from(q, &mut stale), inside_brute(v, q), "{q:?}");
            }
        }
    }

    #[test]
    fn the_xy_hull_is_within_its_tolerance_of_the_exact_hull() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for _ in 0..50 {
            let n = rng.random_range(3..2000);
            let pts: Vec<[f32; 2]> = (0..n)
                .map(|_| {
                    let (a, r) = (rng.random_range(0.0..6.3f32), rng.random_range(0.0..0.1f32));
                    [0.3 + r * a.cos(), -0.2 + 0.5 * r * a.sin()]
                })
                .collect();
            let fast = ConvexHull::of_xy(pts.iter().copied());
            let exact =
                ConvexHull::of_points(&pts.iter().map(|p| p.map(f64::from)).collect::<Vec<_>>());
            // Every fast vertex is an input point, so the fast hull lies inside the exact one;
            // every input point lies within the tolerance of the fast hull.
            let v = fast.vertices();
            assert!(
                v.iter()
                    .all(|q| exact.vertices().contains(q) || exact.contains(*q))
            );
            for p in &pts {
                let p = p.map(f64::from);
                let outside = (0..v.len())
                    .map(|i| {
                        let (a, b) = (v[i], v[(i + 1) % v.len()]);
                        -cross(a, b, p) / (b[0] - a[0]).hypot(b[1] - a[1])
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!(outside <= XY_HULL_TOLERANCE_M + 1e-6, "{outside}");
            }
        }
        assert_eq!(ConvexHull::of_xy([[f32::NAN, 0.0]]), ConvexHull::default());
    }

    #[test]
    fn principal_axes_follow_a_turned_rectangle() {
        for k in 0..12 {
            let yaw = -1.5 + 0.25 * f64::from(k);
            let (s, c) = yaw.sin_cos();
            let corner = |l: f64, w: f64| [0.2 + c * l - s * w, 0.1 + s * l + c * w];
            let h = ConvexHull::of_points(&[
                corner(0.1, 0.03),
                corner(-0.1, 0.03),
                corner(-0.1, -0.03),
                corner(0.1, -0.03),
            ]);
            let [major, minor] = h.principal_axes().unwrap();
            assert!(
                (major[0] * c + major[1] * s).abs() > 1.0 - 1e-9,
                "yaw {yaw}: {major:?}"
            );
            assert!(major[0] >= 0.0);
            assert_eq!(minor, [-major[1], major[0]]);
        }
        assert!(
            ConvexHull::of_points(&[[0.0, 0.0], [1.0, 1.0]])
                .principal_axes()
                .is_none()
        );
    }

    #[test]
    fn column_extremes_give_the_hull_of_their_points_without_a_sort() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for _ in 0..300 {
            let n = rng.random_range(0..80);
            let width = [0.5, 1.0, 3.0][rng.random_range(0..3)];
            // Coarse values, so that duplicates, shared x and one-point columns occur.
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    [
                        0.25 * f64::from(rng.random_range(0..40)),
                        f64::from(rng.random_range(0..8)),
                    ]
                })
                .collect();
            let columns = 12;
            let mut ends: Vec<Option<[[f64; 2]; 2]>> = vec![None; columns];
            for &p in &pts {
                let c = ((p[0] / width) as usize).min(columns - 1);
                ends[c] = Some(match ends[c] {
                    None => [p, p],
                    Some([lo, hi]) => [
                        if p[1] < lo[1] { p } else { lo },
                        if p[1] > hi[1] { p } else { hi },
                    ],
                });
            }
            let kept: Vec<[[f64; 2]; 2]> = ends.into_iter().flatten().collect();
            let expected = ConvexHull::of_points(&kept.concat());
            // Each pair in either order.
            let swapped = kept
                .iter()
                .enumerate()
                .map(|(k, &[a, b])| if k % 2 == 0 { [b, a] } else { [a, b] });
            assert_eq!(ConvexHull::of_column_extremes(swapped), expected);
        }
    }

    #[test]
    fn points_in_the_inner_disc_are_in_the_hull() {
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        let mut inside = 0;
        for _ in 0..200 {
            let n = rng.random_range(3..40);
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|_| [rng.random_range(-2.0..2.0), rng.random_range(-0.5..0.5)])
                .collect();
            let hull = ConvexHull::of_points(&pts);
            let Some((c, r2)) = hull.inner_disc() else {
                assert!(hull.area() < 1e-9, "{hull:?}");
                continue;
            };
            assert!(hull.contains(c));
            for _ in 0..200 {
                let q = [rng.random_range(-2.0..2.0), rng.random_range(-0.5..0.5)];
                if (q[0] - c[0]).powi(2) + (q[1] - c[1]).powi(2) < r2 {
                    inside += 1;
                    assert!(hull.contains(q), "{q:?} in the disc of {hull:?}");
                }
            }
        }
        assert!(inside > 1000, "only {inside} points fell in the discs");
        let square = ConvexHull::of_points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let (c, r2) = square.inner_disc().unwrap();
        assert_eq!(c, [0.5, 0.5]);
        assert!((r2 - 0.25).abs() < 1e-8, "{r2}");
        assert_eq!(
            ConvexHull::of_points(&[[0.0, 0.0], [1.0, 1.0]]).inner_disc(),
            None
        );
    }

    #[test]
    fn sorted_points_give_the_same_hull_without_a_sort() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for _ in 0..200 {
            let n = rng.random_range(0..60);
            // Integer-valued points, so that duplicates and collinear runs occur.
            let mut pts: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    [
                        f64::from(rng.random_range(0..8)),
                        f64::from(rng.random_range(0..8)),
                    ]
                })
                .collect();
            let expected = ConvexHull::of_points(&pts);
            pts.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            assert_eq!(ConvexHull::of_sorted_points(pts), expected);
        }
    }
}
