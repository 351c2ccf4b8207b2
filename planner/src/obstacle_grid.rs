//! The obstacle points projected into the horizontal plane, bucketed in a uniform 2-D grid so
//! that each collision query visits only the cells its shape overlaps.

use crate::convex_polygon::ConvexPolygon;

/// Most cells a grid may have.
const MAX_CELLS: usize = 1 << 20;

/// Slack on cell bounds in the skip tests, metres: points are bucketed in `f32`.
const CELL_SLACK_M: f64 = 1e-5;

/// Obstacle points in the horizontal plane, sorted by grid cell (counting sort).
#[derive(Debug, Clone)]
pub(crate) struct ObstacleGrid {
    origin_m: [f64; 2],
    cell_m: f64,
    nx: usize,
    ny: usize,
    /// `cell_start[c]..cell_start[c + 1]` indexes `xy` for cell `c = iy * nx + ix`.
    cell_start: Vec<usize>,
    xy: Vec<[f32; 2]>,
}

impl ObstacleGrid {
    /// Buckets the points that fall inside the region `[roi_min, roi_max]` (metres, base
    /// frame); points outside cannot touch any shape the planner checks. `points` must be
    /// finite. One pass over all points counts per cell; the scatter visits only those inside.
    pub(crate) fn build(
        points: &[[f32; 3]],
        roi_min: [f64; 2],
        roi_max: [f64; 2],
        cell_m: f64,
    ) -> Self {
        // A huge region (an arm kilometres long) coarsens the cells instead of exhausting memory.
        let area = (roi_max[0] - roi_min[0]).max(0.0) * (roi_max[1] - roi_min[1]).max(0.0);
        let cell_m = cell_m.max((area / MAX_CELLS as f64).sqrt());
        let nx = ((roi_max[0] - roi_min[0]) / cell_m).floor().max(0.0) as usize + 1;
        let ny = ((roi_max[1] - roi_min[1]) / cell_m).floor().max(0.0) as usize + 1;
        let (x0, y0, inv) = (roi_min[0] as f32, roi_min[1] as f32, (1.0 / cell_m) as f32);
        let (wx, wy) = (nx as f32, ny as f32);
        let cell_of = |p: &[f32; 3]| {
            let (fx, fy) = ((p[0] - x0) * inv, (p[1] - y0) * inv);
            (fx >= 0.0 && fy >= 0.0 && fx < wx && fy < wy).then(|| fy as usize * nx + fx as usize)
        };
        let mut cell_start = vec![0usize; nx * ny + 1];
        let mut inside: Vec<([f32; 2], usize)> = Vec::with_capacity(points.len() / 4);
        for p in points {
            if let Some(c) = cell_of(p) {
                cell_start[c + 1] += 1;
                inside.push(([p[0], p[1]], c));
            }
        }
        for c in 0..nx * ny {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut xy = vec![[0.0f32; 2]; inside.len()];
        for (p, c) in inside {
            xy[fill[c]] = p;
            fill[c] += 1;
        }
        Self {
            origin_m: [f64::from(x0), f64::from(y0)],
            cell_m: 1.0 / f64::from(inv),
            nx,
            ny,
            cell_start,
            xy,
        }
    }

    /// Number of points held.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.xy.len()
    }

    /// The cells overlapping `[min, max]` as `(ix0..=ix1, iy0..=iy1)`; `None` when disjoint.
    fn cell_range(&self, min: [f64; 2], max: [f64; 2]) -> Option<[usize; 4]> {
        if self.nx == 0 {
            return None;
        }
        let n = [self.nx, self.ny];
        let mut r = [0usize; 4];
        for k in 0..2 {
            let a = ((min[k] - self.origin_m[k]) / self.cell_m).floor();
            let b = ((max[k] - self.origin_m[k]) / self.cell_m).floor();
            if b < 0.0 || a >= n[k] as f64 || a.is_nan() || b.is_nan() {
                return None;
            }
            r[2 * k] = a.max(0.0) as usize;
            r[2 * k + 1] = (b as usize).min(n[k] - 1);
        }
        Some(r)
    }

    fn cell_bounds(&self, ix: usize, iy: usize) -> ([f64; 2], [f64; 2]) {
        let min = [
            self.origin_m[0] + ix as f64 * self.cell_m,
            self.origin_m[1] + iy as f64 * self.cell_m,
        ];
        (
            [min[0] - CELL_SLACK_M, min[1] - CELL_SLACK_M],
            [
                min[0] + self.cell_m + CELL_SLACK_M,
                min[1] + self.cell_m + CELL_SLACK_M,
            ],
        )
    }

    fn cell_points(&self, ix: usize, iy: usize) -> &[[f32; 2]] {
        let c = iy * self.nx + ix;
        &self.xy[self.cell_start[c]..self.cell_start[c + 1]]
    }

    /// True when a point lies within `radius_m` of `center` (inclusive).
    pub(crate) fn any_in_disk(&self, center: [f64; 2], radius_m: f64) -> bool {
        let min = [center[0] - radius_m, center[1] - radius_m];
        let max = [center[0] + radius_m, center[1] + radius_m];
        let Some([x0, x1, y0, y1]) = self.cell_range(min, max) else {
            return false;
        };
        let r2 = radius_m * radius_m;
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                let pts = self.cell_points(ix, iy);
                if pts.is_empty() {
                    continue;
                }
                let (lo, hi) = self.cell_bounds(ix, iy);
                let nearest = [center[0].clamp(lo[0], hi[0]), center[1].clamp(lo[1], hi[1])];
                let (dx, dy) = (nearest[0] - center[0], nearest[1] - center[1]);
                if dx * dx + dy * dy > r2 {
                    continue;
                }
                let hit = pts.iter().any(|p| {
                    let (dx, dy) = (f64::from(p[0]) - center[0], f64::from(p[1]) - center[1]);
                    dx * dx + dy * dy <= r2
                });
                if hit {
                    return true;
                }
            }
        }
        false
    }

    /// True when a point lies inside or on the convex polygon.
    pub(crate) fn any_in_polygon(&self, polygon: &ConvexPolygon) -> bool {
        let Some((min, max)) = polygon.bounds() else {
            return false;
        };
        let Some([x0, x1, y0, y1]) = self.cell_range(min, max) else {
            return false;
        };
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                let pts = self.cell_points(ix, iy);
                if pts.is_empty() {
                    continue;
                }
                let (lo, hi) = self.cell_bounds(ix, iy);
                if polygon.misses_box(lo, hi) {
                    continue;
                }
                if pts
                    .iter()
                    .any(|p| polygon.contains([f64::from(p[0]), f64::from(p[1])]))
                {
                    return true;
                }
            }
        }
        false
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn scattered() -> Vec<[f32; 3]> {
        (0..2000)
            .map(|i| {
                let a = (i * 7919 % 1000) as f32 / 1000.0;
                let b = (i * 104_729 % 997) as f32 / 997.0;
                [a * 1.5 - 0.2, b * 1.2 - 0.6, 0.8]
            })
            .collect()
    }

    #[test]
    fn disk_queries_agree_with_a_scan() {
        let pts = scattered();
        let grid = ObstacleGrid::build(&pts, [-1.0, -1.0], [2.0, 1.0], 0.025);
        assert_eq!(grid.len(), pts.len());
        for k in 0..200 {
            let c = [(k % 20) as f64 * 0.07 - 0.1, (k / 20) as f64 * 0.1 - 0.5];
            let r = 0.005 + (k % 7) as f64 * 0.004;
            let scan = pts
                .iter()
                .any(|p| (f64::from(p[0]) - c[0]).hypot(f64::from(p[1]) - c[1]) <= r);
            assert_eq!(grid.any_in_disk(c, r), scan, "centre {c:?} radius {r}");
        }
    }

    #[test]
    fn polygon_queries_agree_with_a_scan() {
        let pts = scattered();
        let grid = ObstacleGrid::build(&pts, [-1.0, -1.0], [2.0, 1.0], 0.03);
        for k in 0..100 {
            let o = [(k % 10) as f64 * 0.12, (k / 10) as f64 * 0.1 - 0.5];
            let s = 0.004 + (k % 5) as f64 * 0.003;
            let tri = ConvexPolygon::hull(vec![o, [o[0] + s, o[1]], [o[0], o[1] + 2.0 * s]]);
            let scan = pts
                .iter()
                .any(|p| tri.contains([f64::from(p[0]), f64::from(p[1])]));
            assert_eq!(grid.any_in_polygon(&tri), scan, "triangle at {o:?}");
        }
    }

    #[test]
    fn points_outside_the_region_are_dropped_and_empty_grids_answer_false() {
        let pts = vec![[5.0, 5.0, 0.8], [0.1, 0.1, 0.8]];
        let grid = ObstacleGrid::build(&pts, [-1.0, -1.0], [1.0, 1.0], 0.025);
        assert_eq!(grid.len(), 1);
        assert!(!grid.any_in_disk([5.0, 5.0], 0.5));
        let empty = ObstacleGrid::build(&[], [-1.0, -1.0], [1.0, 1.0], 0.025);
        assert!(!empty.any_in_disk([0.0, 0.0], 10.0));
    }

    #[test]
    fn a_huge_region_coarsens_the_cells() {
        let pts = vec![[0.1, 0.1, 0.8]];
        let grid = ObstacleGrid::build(&pts, [-1e4, -1e4], [1e4, 1e4], 0.025);
        assert!(grid.nx * grid.ny <= 2 * MAX_CELLS);
        assert!(grid.any_in_disk([0.1, 0.1], 0.01));
    }
}
