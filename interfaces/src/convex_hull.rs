//! Two-dimensional convex hulls (Andrew's monotone chain) and point-in-hull tests: the support
//! polygon and object footprints of perception, the planner's footprints, the sim's silhouettes.

/// A convex polygon, counter-clockwise, without repeated or collinear vertices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConvexHull {
    vertices: Vec<[f64; 2]>,
}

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
