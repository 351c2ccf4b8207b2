//! Convex polygons in the horizontal plane: the object's footprint hull and the forearm region.

use interfaces::ConvexHull;

/// A convex polygon, counter-clockwise, without repeated or collinear vertices: the shared
/// [`ConvexHull`] with what the planner asks of it (extents, slabs, box tests).
///
/// It may be degenerate (one or two vertices) when built from coincident or collinear points.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct ConvexPolygon {
    hull: ConvexHull,
}

/// Twice the signed area of the triangle `o, a, b` (positive when `b` is left of `o → a`).
fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

impl ConvexPolygon {
    /// The convex hull of points (Andrew's monotone chain), O(n log n).
    pub(crate) fn hull(points: Vec<[f64; 2]>) -> Self {
        Self {
            hull: ConvexHull::of_points(&points),
        }
    }

    /// The convex hull of the horizontal projection of 3-D points, to within
    /// [`interfaces::XY_HULL_TOLERANCE_M`], in O(n) ([`ConvexHull::of_xy`]).
    pub(crate) fn hull_of_xy(points: &[[f32; 3]]) -> Self {
        Self {
            hull: ConvexHull::of_xy(points.iter().map(|p| [p[0], p[1]])),
        }
    }

    /// The principal axes of the enclosed area (`axes[0]` the major one, x ≥ 0); `None`
    /// without an area.
    pub(crate) fn principal_axes(&self) -> Option<[[f64; 2]; 2]> {
        self.hull.principal_axes()
    }

    /// Area, square metres (0 without an area).
    pub(crate) fn area_m2(&self) -> f64 {
        self.hull.area()
    }

    /// The vertices, counter-clockwise.
    pub(crate) fn vertices(&self) -> &[[f64; 2]] {
        self.hull.vertices()
    }

    /// True when `p` lies inside or on the boundary (polygons with an area only).
    pub(crate) fn contains(&self, p: [f64; 2]) -> bool {
        self.hull.contains(p)
    }

    /// True when the axis-aligned box `[min, max]` certainly misses the polygon: all four
    /// corners lie outside one edge.
    pub(crate) fn misses_box(&self, min: [f64; 2], max: [f64; 2]) -> bool {
        let corners = [min, [max[0], min[1]], max, [min[0], max[1]]];
        let n = self.vertices().len();
        (0..n).any(|i| {
            let (a, b) = (self.vertices()[i], self.vertices()[(i + 1) % n]);
            corners.iter().all(|c| cross(a, b, *c) < 0.0)
        })
    }

    /// Axis-aligned bounds `(min, max)`; `None` when empty.
    pub(crate) fn bounds(&self) -> Option<([f64; 2], [f64; 2])> {
        let first = *self.vertices().first()?;
        Some(self.vertices().iter().fold((first, first), |(lo, hi), v| {
            (
                [lo[0].min(v[0]), lo[1].min(v[1])],
                [hi[0].max(v[0]), hi[1].max(v[1])],
            )
        }))
    }

    /// Smallest and largest `v · dir` over the vertices; `(0, 0)` when empty.
    pub(crate) fn extent_along(&self, dir: [f64; 2]) -> (f64, f64) {
        if self.vertices().is_empty() {
            return (0.0, 0.0);
        }
        self.vertices()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                let s = dot(*v, dir);
                (lo.min(s), hi.max(s))
            })
    }

    /// The range of `(p − origin) · across` over the part of the polygon inside the slab
    /// `|(p − origin) · along| ≤ half_depth`; `None` when the slab misses the polygon.
    ///
    /// `along` and `across` are unit vectors; `half_depth` may be infinite (whole polygon).
    pub(crate) fn slab_extent(
        &self,
        origin: [f64; 2],
        along: [f64; 2],
        across: [f64; 2],
        half_depth: f64,
    ) -> Option<(f64, f64)> {
        let local = |v: [f64; 2]| {
            let d = [v[0] - origin[0], v[1] - origin[1]];
            (dot(d, along), dot(d, across))
        };
        let mut range: Option<(f64, f64)> = None;
        let mut include = |y: f64| {
            range = Some(match range {
                None => (y, y),
                Some((lo, hi)) => (lo.min(y), hi.max(y)),
            });
        };
        let n = self.vertices().len();
        for i in 0..n {
            let (xa, ya) = local(self.vertices()[i]);
            if xa.abs() <= half_depth {
                include(ya);
            }
            if n < 2 || !half_depth.is_finite() {
                continue;
            }
            let (xb, yb) = local(self.vertices()[(i + 1) % n]);
            for bound in [-half_depth, half_depth] {
                if (xa - bound) * (xb - bound) < 0.0 {
                    let t = (bound - xa) / (xb - xa);
                    include(ya + t * (yb - ya));
                }
            }
        }
        range
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use interfaces::XY_HULL_TOLERANCE_M;

    fn square() -> ConvexPolygon {
        let mut pts = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]];
        pts.push([0.5, 0.0]);
        ConvexPolygon::hull(pts)
    }

    #[test]
    fn hull_drops_interior_and_collinear_points() {
        let h = square();
        assert_eq!(h.vertices().len(), 4);
        assert!(h.contains([0.5, 0.5]) && h.contains([1.0, 0.5]) && !h.contains([1.1, 0.5]));
    }

    #[test]
    fn column_hull_is_within_the_tolerance_of_the_exact_hull() {
        let pts: Vec<[f32; 3]> = (0..400)
            .map(|i| {
                let a = i as f32 * 0.7;
                let r = 0.05 + 0.05 * ((i * 37 % 100) as f32 / 100.0);
                [r * a.cos(), 0.5 * r * a.sin(), 0.0]
            })
            .collect();
        let fast = ConvexPolygon::hull_of_xy(&pts);
        let slow = ConvexPolygon::hull(
            pts.iter()
                .map(|p| [f64::from(p[0]), f64::from(p[1])])
                .collect(),
        );
        // Inside the exact hull, and every point within the tolerance of the fast one.
        assert!(fast.vertices().iter().all(|v| slow.vertices().contains(v)));
        for p in &pts {
            let q = [f64::from(p[0]), f64::from(p[1])];
            let n = fast.vertices().len();
            let outside = (0..n)
                .map(|i| {
                    let (a, b) = (fast.vertices()[i], fast.vertices()[(i + 1) % n]);
                    -cross(a, b, q) / (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                outside <= XY_HULL_TOLERANCE_M + 1e-9,
                "{q:?} is {outside} m outside"
            );
        }
    }

    #[test]
    fn collinear_points_have_no_area() {
        let pts: Vec<[f32; 3]> = (0..10).map(|i| [i as f32 * 0.01, 0.0, 0.1]).collect();
        assert!(ConvexPolygon::hull_of_xy(&pts).principal_axes().is_none());
    }

    #[test]
    fn slab_extent_clips_to_the_slab() {
        // A triangle (0,0) (2,0) (0,2): at x in [0.9, 1.1] the y range is [0, 1.1].
        let t = ConvexPolygon::hull(vec![[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]);
        let (lo, hi) = t
            .slab_extent([1.0, 0.0], [1.0, 0.0], [0.0, 1.0], 0.1)
            .unwrap();
        assert!(lo.abs() < 1e-12 && (hi - 1.1).abs() < 1e-12, "{lo} {hi}");
        assert!(
            t.slab_extent([3.0, 0.0], [1.0, 0.0], [0.0, 1.0], 0.5)
                .is_none()
        );
        let (lo, hi) = t
            .slab_extent([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], f64::INFINITY)
            .unwrap();
        assert_eq!((lo, hi), (0.0, 2.0));
    }

    #[test]
    fn misses_box_is_conservative() {
        let h = square();
        assert!(h.misses_box([2.0, 2.0], [3.0, 3.0]));
        assert!(!h.misses_box([0.9, 0.9], [3.0, 3.0]));
    }
}
