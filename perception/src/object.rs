//! Per-object properties: centroid, height above the plane, principal axes of the horizontal
//! footprint, the bounding box along them, mean colour.
//!
//! The principal axes are those of the area of the horizontal projection's convex hull
//! ([`ConvexHull::principal_axes`]), the axes the grasp planner measures too; not those of the
//! points themselves, since a depth camera samples the faces it sees unevenly (a side face
//! seen edge-on projects onto a dense line).

use interfaces::ConvexHull;

use crate::plane::PlaneFit;
use crate::tabletop::PointsAbove;

/// One segmented object, base frame (z up), metres.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentedObject {
    /// Mean of the points.
    pub centroid_m: [f64; 3],
    /// Centre of the bounding box: along the axes in x-y, halfway between plane and top in z.
    pub box_center_m: [f64; 3],
    /// `[length along axes[0], width along axes[1], height]`.
    pub extents_m: [f64; 3],
    /// Principal axes of the footprint; `axes[0]` the major one, `axes[1]` it turned +90°.
    pub axes: [[f64; 2]; 2],
    /// Height of the top above the plane.
    pub height_m: f64,
    /// The points.
    pub points_base: Vec<[f32; 3]>,
    /// Their row-major pixel indices, same order.
    pub pixels: Vec<u32>,
    /// Mean colour of the pixels of the object's dominant chromaticity, when the image had
    /// colour (so what an object contains or stands in front of does not tint it).
    pub mean_rgb: Option<[u8; 3]>,
}

/// Chromaticity bins per axis of the dominant-colour histogram.
const CHROMA_BINS: usize = 8;

/// Accumulates colours by chromaticity (r and g over r+g+b), so shading does not split one
/// surface's colour over several bins.
#[derive(Debug)]
struct ColourHistogram {
    count: [u32; CHROMA_BINS * CHROMA_BINS],
    sum: [[u64; 3]; CHROMA_BINS * CHROMA_BINS],
}

impl ColourHistogram {
    fn new() -> Self {
        ColourHistogram {
            count: [0; CHROMA_BINS * CHROMA_BINS],
            sum: [[0; 3]; CHROMA_BINS * CHROMA_BINS],
        }
    }

    fn add(&mut self, c: [u8; 3]) {
        let total = u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
        // ⌊8v / (total + 1)⌋ without two integer divisions: numerator and denominator are
        // integers below 6200, so a quotient that is not whole lies at least 1/766 below the
        // next integer, while the product with the rounded inverse is off by less than 1e-6;
        // adding 1e-4 lifts a whole quotient that rounded down and moves no other across an
        // integer, so the floor is exact.
        let inverse = 1.0 / (total + 1) as f32;
        let bin =
            |v: u8| -> usize { (f32::from(v) * CHROMA_BINS as f32 * inverse + 1e-4) as usize };
        let i = bin(c[0]) * CHROMA_BINS + bin(c[1]);
        self.count[i] += 1;
        for (s, v) in self.sum[i].iter_mut().zip(c) {
            *s += u64::from(v);
        }
    }

    /// The mean colour of the fullest bin.
    fn dominant(&self) -> Option<[u8; 3]> {
        let (i, &n) = self.count.iter().enumerate().max_by_key(|(_, n)| **n)?;
        (n > 0).then(|| self.sum[i].map(|s| (s as f64 / f64::from(n)).round() as u8))
    }
}

/// Describes the object made of the points `members` (indices into `points`).
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
pub fn describe(
    points: &PointsAbove,
    members: &[u32],
    plane: &PlaneFit,
    rgb: Option<&[[u8; 3]]>,
) -> SegmentedObject {
    // Gathered by exact-size collects, then each quantity in its own loop: no capacity check
    // or colour lookup in the loops that only add.
    let points_base: Vec<[f32; 3]> = members
        .iter()
        .map(|&k| {
            let k = k as usize;
            [points.x[k], points.y[k], points.z[k]]
        })
        .collect();
    let pixels: Vec<u32> = members.iter().map(|&k| points.pixel[k as usize]).collect();
    let mut sum = [0.0f64; 3];
    for p in &points_base {
        for a in 0..3 {
            sum[a] += f64::from(p[a]);
        }
    }
    let top = members.iter().fold(0.0f64, |top, &k| {
        larger(top, f64::from(points.height[k as usize]))
    });
    let mut colour = ColourHistogram::new();
    if let Some(rgb) = rgb {
        for &pixel in &pixels {
            if let Some(c) = rgb.get(pixel as usize) {
                colour.add(*c);
            }
        }
    }
    let count = members.len().max(1) as f64;
    let centroid_m = sum.map(|s| s / count);
    let axes = ConvexHull::of_xy(points_base.iter().map(|p| [p[0], p[1]]))
        .principal_axes()
        .unwrap_or([[1.0, 0.0], [0.0, 1.0]]);
    let (lo, hi) = extent_along(&points_base, &axes);
    let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let cx = axes[0][0] * mid[0] + axes[1][0] * mid[1];
    let cy = axes[0][1] * mid[0] + axes[1][1] * mid[1];
    let mean_rgb = rgb.and_then(|_| colour.dominant());
    SegmentedObject {
        centroid_m,
        box_center_m: [cx, cy, plane.z_at(cx, cy) + top / 2.0],
        extents_m: [hi[0] - lo[0], hi[1] - lo[1], top],
        axes,
        height_m: top,
        points_base,
        pixels,
        mean_rgb,
    }
}

/// The smaller of two finite values: one comparison (`f64::min`'s NaN handling costs several
/// instructions in these per-point loops; the points are finite).
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// The larger of two finite values (see [`smaller`]).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// Smallest and largest coordinate of the points along each axis.
fn extent_along(points: &[[f32; 3]], axes: &[[f64; 2]; 2]) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        let (x, y) = (f64::from(p[0]), f64::from(p[1]));
        for a in 0..2 {
            let t = axes[a][0] * x + axes[a][1] * y;
            lo[a] = smaller(lo[a], t);
            hi[a] = larger(hi[a], t);
        }
    }
    if points.is_empty() {
        return ([0.0; 2], [0.0; 2]);
    }
    (lo, hi)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn chromaticity_bins_equal_integer_division() {
        // Every total 0..=765 and every channel value up to it.
        for total in 0u32..=765 {
            for v in 0..=total.min(255) {
                let mut h = ColourHistogram::new();
                let rest = total - v;
                let (g, b) = (rest.min(255), rest.saturating_sub(255).min(255));
                if v + g + b != total {
                    continue;
                }
                let c = [v as u8, g as u8, b as u8];
                h.add(c);
                let bin = |x: u32| (x * CHROMA_BINS as u32 / (total + 1)) as usize;
                let want = bin(u32::from(c[0])) * CHROMA_BINS + bin(u32::from(c[1]));
                assert_eq!(h.count[want], 1, "{c:?}");
            }
        }
    }

    /// The visible surface of a box `l × w × h` standing on z = 0, turned by `yaw`: its top and
    /// one dense side face, sampled on a 2 mm grid.
    fn box_points(l: f64, w: f64, h: f64, yaw: f64, centre: [f64; 2]) -> PointsAbove {
        let mut out = PointsAbove::default();
        let (s, c) = yaw.sin_cos();
        let mut push = |u: f64, v: f64, z: f64| {
            out.x.push((centre[0] + c * u - s * v) as f32);
            out.y.push((centre[1] + s * u + c * v) as f32);
            out.z.push(z as f32);
            out.height.push(z as f32);
            out.pixel.push(out.pixel.len() as u32);
        };
        let steps =
            |len: f64| (0..=(len / 0.002) as usize).map(move |k| k as f64 * 0.002 - len / 2.0);
        for u in steps(l) {
            for v in steps(w) {
                push(u, v, h);
            }
        }
        // A side face seen edge-on: many points on one line of the footprint.
        for u in steps(l) {
            for k in 0..((h / 0.001) as usize) {
                push(u, -w / 2.0, k as f64 * 0.001);
            }
        }
        out
    }

    fn flat_plane() -> PlaneFit {
        PlaneFit {
            normal: [0.0, 0.0, 1.0],
            offset_m: 0.0,
            inlier_pixels: vec![],
            candidates: 0,
        }
    }

    #[test]
    fn box_extents_axes_and_centre() {
        for yaw in [0.0f64, 0.4, 1.2, -0.7] {
            let pts = box_points(0.16, 0.08, 0.1, yaw, [0.5, -0.2]);
            let members: Vec<u32> = (0..pts.len() as u32).collect();
            let o = describe(&pts, &members, &flat_plane(), None);
            let e = o.extents_m;
            assert!(
                (e[0] - 0.16).abs() < 0.003 && (e[1] - 0.08).abs() < 0.003,
                "yaw {yaw}: {e:?}"
            );
            assert!((e[2] - 0.1).abs() < 1e-6 && (o.height_m - 0.1).abs() < 1e-6);
            // The major axis is the box's long side (up to sign).
            let dot = o.axes[0][0] * yaw.cos() + o.axes[0][1] * yaw.sin();
            assert!(dot.abs() > 0.999, "yaw {yaw}: {:?}", o.axes);
            assert!(
                (o.box_center_m[0] - 0.5).abs() < 0.002 && (o.box_center_m[1] + 0.2).abs() < 0.002
            );
            assert!((o.box_center_m[2] - 0.05).abs() < 1e-6);
            assert_eq!(o.pixels.len(), o.points_base.len());
            assert!(o.mean_rgb.is_none());
        }
    }

    #[test]
    fn colour_of_the_dominant_chromaticity() {
        // A brown basket seen at two shadings, with a green box inside on 40 % of the pixels:
        // the colour is the basket's, whatever the shading, not a brown-green mix.
        let pts = box_points(0.02, 0.02, 0.02, 0.0, [0.0, 0.0]);
        let members: Vec<u32> = (0..pts.len() as u32).collect();
        let rgb: Vec<[u8; 3]> = (0..pts.len())
            .map(|i| match i % 5 {
                0 | 1 => [40, 170, 60],
                2 => [120, 70, 30],
                _ => [60, 35, 15],
            })
            .collect();
        let o = describe(&pts, &members, &flat_plane(), Some(&rgb));
        let [r, g, b] = o.mean_rgb.unwrap();
        // Both brown shadings fall into one chromaticity bin: their mean, (120 + 2·60) / 3 …
        assert!((r, g, b) == (80, 47, 20), "{r} {g} {b}");
    }
}
