//! Unorganized clouds (a PCD of `HEIGHT 1`: a filtered, cropped or merged cloud) become an
//! organized image, so the pipeline's image-based stages run on them unchanged.
//!
//! Each point with `z > 0` (camera optical frame: x right, y down, z forward) is projected
//! through a pinhole camera at the origin, `u = f·x/z + cx`, `v = f·y/z + cy`; a pixel keeps its
//! nearest point (a z-buffer), pixels without a point are holes. The image spans the points'
//! angular extent. A cloud from which only the invalid points were removed still lies on its
//! camera's pixel grid: its `x/z` (and `y/z`) take one value per column (row), `1/f` apart, and
//! the image gets that grid back exactly, in a frame of at least a 640x480-class camera of
//! that focal length centred on the optical axis. Any other cloud (voxel-filtered, merged) gets a
//! Kinect-class depth camera's focal length, [`SENSOR_FOCAL_PX`], lowered so that the points
//! cover at least half the pixels of their extent (a coarser image without holes between its
//! points). Neither side exceeds [`MAX_SIDE_PX`].

use crate::cloud::{CloudError, OrganizedCloud};

/// Focal length of the re-projected image at most, pixels: a 640x480 Kinect-class camera's.
pub const SENSOR_FOCAL_PX: f64 = 525.0;
/// Largest side of the re-projected image, pixels.
pub const MAX_SIDE_PX: usize = 2048;
/// Fewest points per pixel of the image's extent (the focal length is lowered to reach it).
const MIN_FILL: f64 = 0.5;

/// The points of an unorganized cloud, with their optional colour and labels (same length).
#[derive(Debug, Clone, Copy)]
pub struct UnorganizedPoints<'a> {
    /// x, metres, camera optical frame.
    pub x: &'a [f32],
    /// y, metres.
    pub y: &'a [f32],
    /// z, metres (points with `z <= 0` or a non-finite coordinate are left out).
    pub z: &'a [f32],
    /// Colour per point.
    pub rgb: Option<&'a [[u8; 3]]>,
    /// Ground-truth label per point.
    pub labels: Option<&'a [u32]>,
}

/// Re-projects `points` into an organized image (module docs). Errors when no point lies in
/// front of the camera.
pub fn reproject(points: UnorganizedPoints<'_>) -> Result<OrganizedCloud, CloudError> {
    let UnorganizedPoints { x, y, z, .. } = points;
    let n = x.len().min(y.len()).min(z.len());
    let valid = |i: usize| x[i].is_finite() && y[i].is_finite() && z[i].is_finite() && z[i] > 0.0;
    let (mut u0, mut u1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut count = 0usize;
    for i in (0..n).filter(|&i| valid(i)) {
        let (u, v) = (f64::from(x[i] / z[i]), f64::from(y[i] / z[i]));
        (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
        count += 1;
    }
    if count == 0 {
        return Err(CloudError::NoPointInFront { points: n });
    }
    // Extent in tangent units, at least one sensor pixel each way.
    let (span_u, span_v) = (
        (u1 - u0).max(1.0 / SENSOR_FOCAL_PX),
        (v1 - v0).max(1.0 / SENSOR_FOCAL_PX),
    );
    let by_side = (MAX_SIDE_PX - 1) as f64 / span_u.max(span_v);
    let mut tangents: Vec<f32> = (0..n).filter(|&i| valid(i)).map(|i| x[i] / z[i]).collect();
    let grid_u = grid_focal(&mut tangents, count);
    tangents.clear();
    tangents.extend((0..n).filter(|&i| valid(i)).map(|i| y[i] / z[i]));
    let grid_v = grid_focal(&mut tangents, count);
    // Per axis: focal length, image side and the tangent of the first pixel.
    let (fu, fv, width, height, t0_u, t0_v) = match (grid_u, grid_v) {
        (Some(fu), Some(fv)) => {
            // The camera's own image: at least a 640x480-class frame of that focal length,
            // centred on the optical axis (a depth camera's principal point lies near its
            // image centre), so the pipeline's window sizes are those of the capture.
            let (fu, fv) = (fu.min(by_side), fv.min(by_side));
            let side = |f: f64, lo: f64, hi: f64, sensor_px: f64| {
                let needed = (2.0 * lo.abs().max(hi.abs()) * f).ceil() as usize + 2;
                let side = needed
                    .max((sensor_px * f / SENSOR_FOCAL_PX).round() as usize)
                    .clamp(2, MAX_SIDE_PX);
                // The first point's column: the axis at the centre, the points on whole pixels.
                let pad = ((side - 1) as f64 / 2.0 + lo * f).round().max(0.0);
                (side, lo - pad / f)
            };
            let (w, tu) = side(fu, u0, u1, 640.0);
            let (h, tv) = side(fv, v0, v1, 480.0);
            (fu, fv, w, h, tu, tv)
        }
        _ => {
            let by_fill = (count as f64 / (MIN_FILL * span_u * span_v)).sqrt();
            let f = SENSOR_FOCAL_PX.min(by_fill).min(by_side).max(1.0);
            let w = ((span_u * f).round() as usize + 1).clamp(1, MAX_SIDE_PX);
            let h = ((span_v * f).round() as usize + 1).clamp(2, MAX_SIDE_PX);
            (f, f, w, h, u0, v0)
        }
    };
    let pixels = width * height;
    let (mut ox, mut oy, mut oz) = (
        vec![f32::NAN; pixels],
        vec![f32::NAN; pixels],
        vec![f32::NAN; pixels],
    );
    let mut source = vec![u32::MAX; pixels];
    for i in (0..n).filter(|&i| valid(i)) {
        let c = ((f64::from(x[i] / z[i]) - t0_u) * fu).round().max(0.0) as usize;
        let r = ((f64::from(y[i] / z[i]) - t0_v) * fv).round().max(0.0) as usize;
        let p = r.min(height - 1) * width + c.min(width - 1);
        if oz[p].is_nan() || z[i] < oz[p] {
            // An empty pixel (NaN) or a farther point: this one is seen.
            (ox[p], oy[p], oz[p]) = (x[i], y[i], z[i]);
            source[p] = i as u32;
        }
    }
    let mut cloud = OrganizedCloud::from_xyz(width, height, ox, oy, oz)?;
    let pick = |s: u32| (s != u32::MAX).then_some(s as usize);
    if let Some(rgb) = points.rgb {
        let colours = source
            .iter()
            .map(|&s| {
                pick(s)
                    .and_then(|i| rgb.get(i).copied())
                    .unwrap_or([0, 0, 0])
            })
            .collect();
        cloud = cloud.with_rgb(colours)?;
    }
    if let Some(labels) = points.labels {
        let values = source
            .iter()
            .map(|&s| pick(s).and_then(|i| labels.get(i).copied()).unwrap_or(0))
            .collect();
        cloud = cloud.with_labels(values)?;
    }
    Ok(cloud)
}

/// The focal length of the pixel grid the tangents `t` (one per point, `x/z` or `y/z`) lie on,
/// when they do: far fewer distinct values than points, evenly spaced by `1/f` (the median gap
/// between neighbouring distinct values), each gap a whole number of `1/f` within a tenth.
fn grid_focal(t: &mut [f32], points: usize) -> Option<f64> {
    t.sort_unstable_by(f32::total_cmp);
    let mut distinct: Vec<f64> = Vec::new();
    for &v in t.iter() {
        let v = f64::from(v);
        // Float rounding of x/z on one column stays far below a pixel's tangent.
        if distinct.last().is_none_or(|&last| v - last > 1e-5) {
            distinct.push(v);
        }
    }
    if distinct.len() < 3 || distinct.len() * 4 > points {
        return None;
    }
    let mut gaps: Vec<f64> = distinct.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_unstable_by(f64::total_cmp);
    let step = gaps[gaps.len() / 2];
    let whole = gaps.iter().all(|g| {
        let k = g / step;
        (k - k.round()).abs() < 0.1
    });
    (step > 0.0 && whole).then(|| 1.0 / step)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_dense_grid_keeps_its_pixels_and_the_nearest_point() {
        // A 100 x 80 grid of directions at the sensor's pixel angle, 1 m away, with a second,
        // nearer point along one ray: a 640x480 image of that focal length, one pixel per
        // direction.
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for r in 0..80 {
            for c in 0..100 {
                x.push(c as f32 / SENSOR_FOCAL_PX as f32);
                y.push(r as f32 / SENSOR_FOCAL_PX as f32);
                z.push(1.0);
            }
        }
        x.push(0.5 * 10.0 / SENSOR_FOCAL_PX as f32);
        y.push(0.5 * 10.0 / SENSOR_FOCAL_PX as f32);
        z.push(0.5);
        let cloud = reproject(UnorganizedPoints {
            x: &x,
            y: &y,
            z: &z,
            rgb: None,
            labels: None,
        })
        .unwrap();
        assert_eq!((cloud.width(), cloud.height()), (640, 480));
        let valid: Vec<f32> = cloud.z().iter().copied().filter(|z| !z.is_nan()).collect();
        assert_eq!(valid.len(), 100 * 80);
        assert_eq!(valid.iter().filter(|&&z| z == 0.5).count(), 1);
    }

    #[test]
    fn a_sparse_cloud_becomes_a_coarser_image_and_nothing_in_front_is_an_error() {
        // 20 x 20 points off any grid (jittered by up to 3 sensor pixels) spread over the angle
        // 200 x 200 sensor pixels cover.
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        let jitter = |k: usize| ((k as f32 * 0.618_034).fract() - 0.5) * 6.0;
        for r in 0..20 {
            for c in 0..20 {
                let k = r * 20 + c;
                x.push((c as f32 * 10.0 + jitter(k)) / SENSOR_FOCAL_PX as f32);
                y.push((r as f32 * 10.0 + jitter(k + 7)) / SENSOR_FOCAL_PX as f32);
                z.push(1.0);
            }
        }
        let points = UnorganizedPoints {
            x: &x,
            y: &y,
            z: &z,
            rgb: None,
            labels: None,
        };
        let cloud = reproject(points).unwrap();
        let valid = cloud.z().iter().filter(|z| !z.is_nan()).count();
        assert!(cloud.width() < 40, "{}", cloud.width());
        assert!(2 * valid >= cloud.width() * cloud.height() / 2, "{valid}");
        let behind = vec![-1.0f32; z.len()];
        let err = reproject(UnorganizedPoints {
            z: &behind,
            ..points
        })
        .unwrap_err();
        assert!(err.to_string().contains("in front of the camera"), "{err}");
    }
}
