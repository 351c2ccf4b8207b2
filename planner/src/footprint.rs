//! Object properties (seed paper, Sec. V-B.1): the points projected into the horizontal plane,
//! their principal axes, the bounding box along the axes, the height above the support.
//!
//! The principal axes are those of the area of the projection's convex hull
//! ([`interfaces::ConvexHull::principal_axes`], the axes `mantis perceive` reports too).

use interfaces::ObjectProperties;

use crate::convex_polygon::ConvexPolygon;
use crate::error::PlanError;

/// Spread below which the projected points count as one spot, metres.
const COINCIDENT_SPREAD_M: f64 = 1e-4;

/// The object as the planner measures it, in the base frame (z up).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Footprint {
    /// Centre of the bounding box in the horizontal plane, metres.
    pub center_xy_m: [f64; 2],
    /// Principal axes, unit vectors; `axes[0]` the major one (x ≥ 0), `axes[1]` it turned +90°.
    pub axes: [[f64; 2]; 2],
    /// Bounding-box extents along `axes[0]` and `axes[1]`, metres.
    pub extents_m: [f64; 2],
    /// Highest point above the support, metres.
    pub height_m: f64,
    /// Height of the support plane, metres.
    pub support_z_m: f64,
    /// Convex hull of the horizontal projection.
    pub hull: ConvexPolygon,
    /// For a footprint that fills little of its box ([`Footprint::fills_little_of_its_box`]:
    /// curved or round) the horizontal projection of the points, one per cell of a
    /// [`LOCAL_CELL_M`] grid (the first in each), metres (for [`Footprint::local_axis`] and
    /// the jaws' contact of a side grasp, which run once per candidate); empty for any other.
    pub points_xy: Vec<[f64; 2]>,
}

/// Cell of the grid that thins a curved or round footprint's points: an even spread of a few hundred
/// points over a banana, where a 640x480 image gives thousands.
pub(crate) const LOCAL_CELL_M: f64 = 0.004;

/// A footprint whose minor extent is below this fraction of its major one is elongated.
const ELONGATED: f64 = 0.5;

/// Hull area over bounding-box area below which a footprint does not fill its box (a circle
/// fills π/4 ≈ 0.79 of its box, a rectangle all of it, a banana's crescent about ⅔).
const BOX_FILL: f64 = 0.9;

/// The second moment of the points near a spot along their main direction must be at least
/// this many times the one across it for them to run along a local axis (an axis ratio of 2).
const LOCAL_ELONGATION: f64 = 4.0;

/// Fewest points that define a local axis.
const LOCAL_MIN_POINTS: usize = 12;

impl Footprint {
    /// Measures an object from its points; `points` must be finite and at least three.
    ///
    /// Fails when the points coincide or are collinear in the horizontal plane, or do not
    /// rise above `support_z_m`.
    pub(crate) fn measure(points: &[[f32; 3]], support_z_m: f64) -> Result<Self, PlanError> {
        let hull = ConvexPolygon::hull_of_xy(points);
        let Some([major, minor]) = hull.principal_axes() else {
            let (x_lo, x_hi) = hull.extent_along([1.0, 0.0]);
            let (y_lo, y_hi) = hull.extent_along([0.0, 1.0]);
            let spread_m = (x_hi - x_lo).hypot(y_hi - y_lo);
            let shape = if spread_m < COINCIDENT_SPREAD_M {
                "coincident"
            } else {
                "collinear"
            };
            return Err(PlanError::DegenerateFootprint { shape, spread_m });
        };
        let (a_lo, a_hi) = hull.extent_along(major);
        let (b_lo, b_hi) = hull.extent_along(minor);
        let top_m = points
            .iter()
            .fold(f64::NEG_INFINITY, |t, p| t.max(f64::from(p[2])));
        if top_m <= support_z_m {
            return Err(PlanError::BelowSupport {
                top_m,
                support_m: support_z_m,
            });
        }
        let (a_mid, b_mid) = (0.5 * (a_lo + a_hi), 0.5 * (b_lo + b_hi));
        let extents_m = [a_hi - a_lo, b_hi - b_lo];
        // A curved footprint fills little of its box too (`is_curved`).
        let points_xy = if fills_little(&hull, extents_m) {
            one_per_cell(points, &hull)
        } else {
            Vec::new()
        };
        Ok(Self {
            center_xy_m: [
                a_mid * major[0] + b_mid * minor[0],
                a_mid * major[1] + b_mid * minor[1],
            ],
            axes: [major, minor],
            extents_m,
            height_m: top_m - support_z_m,
            support_z_m,
            hull,
            points_xy,
        })
    }

    /// Whether the hull fills less than [`BOX_FILL`] of the bounding box: round, or curved.
    pub(crate) fn fills_little_of_its_box(&self) -> bool {
        fills_little(&self.hull, self.extents_m)
    }

    /// Whether the footprint is curved: elongated, yet its hull fills little of its box (a
    /// banana's crescent; a straight long object, a pen or a box, fills it, a round one is
    /// not elongated).
    pub(crate) fn is_curved(&self) -> bool {
        is_curved(&self.hull, self.extents_m)
    }

    /// The direction the object runs along near `spot`: the main axis of its points within
    /// `radius_m` (their horizontal second moments), when they run along one — a curved
    /// object's own axis there, a banana's that turns along its length, or a narrow object's;
    /// `None` where they spread evenly (the inside of a box's top, a round object) or are too
    /// few. A unit vector, either sign.
    pub(crate) fn local_axis(&self, spot: [f64; 2], radius_m: f64) -> Option<[f64; 2]> {
        let r2 = radius_m * radius_m;
        let near = || {
            self.points_xy
                .iter()
                .filter(move |p| (p[0] - spot[0]).powi(2) + (p[1] - spot[1]).powi(2) <= r2)
        };
        let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
        for p in near() {
            n += 1;
            sx += p[0];
            sy += p[1];
        }
        if n < LOCAL_MIN_POINTS {
            return None;
        }
        let mean = [sx / n as f64, sy / n as f64];
        let (mut cxx, mut cyy, mut cxy) = (0.0, 0.0, 0.0);
        for p in near() {
            let (dx, dy) = (p[0] - mean[0], p[1] - mean[1]);
            cxx += dx * dx;
            cyy += dy * dy;
            cxy += dx * dy;
        }
        let half_sum = 0.5 * (cxx + cyy);
        let root = (0.25 * (cxx - cyy).powi(2) + cxy * cxy).sqrt();
        let (major, minor) = (half_sum + root, half_sum - root);
        // The points are finite, so are the moments: a spot of coincident points has none.
        if major <= 0.0 || major < LOCAL_ELONGATION * minor.max(0.0) {
            return None;
        }
        let angle = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
        Some([angle.cos(), angle.sin()])
    }

    /// Height of the object's top, metres.
    pub(crate) fn top_z_m(&self) -> f64 {
        self.support_z_m + self.height_m
    }

    /// The larger of the two horizontal extents, metres.
    pub(crate) fn largest_extent_m(&self) -> f64 {
        self.extents_m[0].max(self.extents_m[1])
    }

    /// Half the diagonal of the bounding box in the horizontal plane, metres.
    pub(crate) fn half_diagonal_m(&self) -> f64 {
        0.5 * self.extents_m[0].hypot(self.extents_m[1])
    }

    /// The properties as the plan reports them.
    pub(crate) fn properties(&self) -> ObjectProperties {
        ObjectProperties {
            center_m: [
                self.center_xy_m[0],
                self.center_xy_m[1],
                self.support_z_m + 0.5 * self.height_m,
            ],
            axes: self.axes,
            extents_m: [self.extents_m[0], self.extents_m[1], self.height_m],
        }
    }
}

/// Most cells of a grid over the bounds that [`one_per_cell`] marks in a bitmap (a 1.2 m
/// square at 4 mm); more, and the taken cells are kept in a set.
const MAX_BITMAP_CELLS: usize = 90_000;

/// The horizontal projections of `points`, the first of each cell of a [`LOCAL_CELL_M`] grid
/// over `hull`'s bounds. The taken cells are marked in a bitmap over the bounds when it is
/// small (an object's), else kept in a set: memory follows the points, whatever the
/// coordinates of a request.
fn one_per_cell(points: &[[f32; 3]], hull: &ConvexPolygon) -> Vec<[f64; 2]> {
    let Some((lo, hi)) = hull.bounds() else {
        return Vec::new();
    };
    // The last cell each way also takes the points a little beyond the bounds (the hull of
    // the points' horizontal projection may lie up to a millimetre inside them).
    let last = |span: f64| (span / LOCAL_CELL_M) as usize;
    let (last_column, last_row) = (last(hi[0] - lo[0]), last(hi[1] - lo[1]));
    let cell_of = |q: [f64; 2]| {
        (
            (((q[0] - lo[0]) / LOCAL_CELL_M) as usize).min(last_column),
            (((q[1] - lo[1]) / LOCAL_CELL_M) as usize).min(last_row),
        )
    };
    let xy = points.iter().map(|p| [f64::from(p[0]), f64::from(p[1])]);
    let columns = last_column.saturating_add(1);
    let cells = columns.saturating_mul(last_row.saturating_add(1));
    if cells <= MAX_BITMAP_CELLS {
        let mut taken = vec![false; cells];
        xy.filter(|&q| {
            let (i, j) = cell_of(q);
            !std::mem::replace(&mut taken[j * columns + i], true)
        })
        .collect()
    } else {
        let mut taken = std::collections::HashSet::new();
        xy.filter(|&q| taken.insert(cell_of(q))).collect()
    }
}

fn fills_little(hull: &ConvexPolygon, extents_m: [f64; 2]) -> bool {
    let box_m2 = extents_m[0] * extents_m[1];
    box_m2 <= 0.0 || hull.area_m2() < BOX_FILL * box_m2
}

fn is_curved(hull: &ConvexPolygon, extents_m: [f64; 2]) -> bool {
    extents_m[1] < ELONGATED * extents_m[0] && fills_little(hull, extents_m)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// A request's points may lie kilometres apart: the cells taken follow the points, no
    /// grid over the bounds is allocated (one over 10⁷ m each way would need 6 · 10¹⁸ bytes).
    #[test]
    fn points_far_apart_are_thinned_without_a_grid_over_their_bounds() {
        let points = [
            [0.0, 0.0, 1.0],
            [1e7, 0.0, 1.0],
            [0.0, 1e7, 1.0],
            [0.001, 0.001, 1.0],
        ];
        let hull = ConvexPolygon::hull_of_xy(&points);
        let kept = one_per_cell(&points, &hull);
        assert_eq!(kept.len(), 3, "{kept:?}");
    }

    /// An object's points are thinned through the bitmap, keeping the first of each cell in
    /// their order, as the set does.
    #[test]
    fn an_objects_points_keep_the_first_of_each_cell() {
        let points: Vec<[f32; 3]> = (0..400)
            .map(|i| {
                [
                    0.5 + 0.0011 * (i % 20) as f32,
                    -0.2 + 0.0013 * (i / 20) as f32,
                    0.8,
                ]
            })
            .collect();
        let hull = ConvexPolygon::hull_of_xy(&points);
        let kept = one_per_cell(&points, &hull);
        let (lo, _) = hull.bounds().unwrap();
        let mut seen = std::collections::HashSet::new();
        let expected: Vec<[f64; 2]> = points
            .iter()
            .map(|p| [f64::from(p[0]), f64::from(p[1])])
            .filter(|q| {
                let cell = (
                    ((q[0] - lo[0]) / LOCAL_CELL_M) as usize,
                    ((q[1] - lo[1]) / LOCAL_CELL_M) as usize,
                );
                seen.insert(cell)
            })
            .collect();
        assert!(kept.len() < points.len());
        assert_eq!(kept, expected);
    }

    /// A grid of points on the top of a `length × width` box of `height`, its long side at
    /// `yaw` about z, centred at `(cx, cy)`, on a support at z = 0.7.
    fn box_top(cx: f64, cy: f64, yaw: f64, length: f64, width: f64, height: f64) -> Vec<[f32; 3]> {
        let (s, c) = yaw.sin_cos();
        let mut pts = Vec::new();
        for i in 0..=20 {
            for j in 0..=10 {
                let u = (i as f64 / 20.0 - 0.5) * length;
                let v = (j as f64 / 10.0 - 0.5) * width;
                pts.push([
                    (cx + c * u - s * v) as f32,
                    (cy + s * u + c * v) as f32,
                    (0.7 + height) as f32,
                ]);
            }
        }
        pts
    }

    #[test]
    fn rotated_box_has_its_axes_extents_centre_and_height() {
        let yaw = 0.6_f64;
        let f = Footprint::measure(&box_top(0.5, -0.2, yaw, 0.2, 0.08, 0.1), 0.7).unwrap();
        assert!((f.axes[0][0] - yaw.cos()).abs() < 1e-6 && (f.axes[0][1] - yaw.sin()).abs() < 1e-6);
        assert!((f.extents_m[0] - 0.2).abs() < 1e-5 && (f.extents_m[1] - 0.08).abs() < 1e-5);
        assert!((f.center_xy_m[0] - 0.5).abs() < 1e-5 && (f.center_xy_m[1] + 0.2).abs() < 1e-5);
        assert!((f.height_m - 0.1).abs() < 1e-6);
        assert!((f.properties().center_m[2] - 0.75).abs() < 1e-6);
    }

    #[test]
    fn a_densely_sampled_side_wall_does_not_tilt_the_axes() {
        let mut pts = box_top(0.5, -0.2, 0.0, 0.135, 0.05, 0.15);
        // The front and the +y walls seen at a slant: dense lines at x = 0.4325 and y = −0.175,
        // an L that tilts the axes of the points by several degrees.
        pts.extend((0..2000).map(|i| [0.4325 + 0.135 * (i as f32 / 2000.0), -0.175, 0.8]));
        pts.extend((0..2000).map(|i| [0.4325, -0.225 + 0.05 * (i as f32 / 2000.0), 0.8]));
        let f = Footprint::measure(&pts, 0.7).unwrap();
        assert!(f.axes[0][1].abs() < 1e-9, "{:?}", f.axes);
    }

    #[test]
    fn major_axis_points_forward_whatever_the_yaw() {
        for yaw in [-1.4, -0.3, 2.0, 3.0] {
            let f = Footprint::measure(&box_top(0.5, 0.0, yaw, 0.2, 0.05, 0.05), 0.7).unwrap();
            assert!(f.axes[0][0] >= 0.0, "yaw {yaw}: {:?}", f.axes[0]);
        }
    }

    #[test]
    fn degenerate_inputs_are_named() {
        let line: Vec<[f32; 3]> = (0..5).map(|i| [0.5 + 0.01 * i as f32, 0.0, 0.8]).collect();
        let e = Footprint::measure(&line, 0.7).unwrap_err();
        assert!(
            matches!(
                e,
                PlanError::DegenerateFootprint {
                    shape: "collinear",
                    ..
                }
            ),
            "{e}"
        );
        let spot = vec![[0.5, 0.0, 0.8]; 4];
        let e = Footprint::measure(&spot, 0.7).unwrap_err();
        assert!(
            matches!(
                e,
                PlanError::DegenerateFootprint {
                    shape: "coincident",
                    ..
                }
            ),
            "{e}"
        );
        let below = box_top(0.5, 0.0, 0.0, 0.1, 0.1, -0.05);
        let e = Footprint::measure(&below, 0.7).unwrap_err();
        assert!(e.to_string().contains("support_height_m"), "{e}");
    }
}
