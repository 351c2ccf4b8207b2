//! The depth sensor's noise, measured on the support plane: `σ(z) = k · z²`, the form of a
//! triangulating sensor (structured light, active stereo), whose depth error grows with the
//! square of the depth.
//!
//! A point of the plane at camera depth `z` with depth error `δz` lies off the plane by
//! `h = δz · |n · p| / z` (it moves along its ray; `n · p` is the plane's distance from the
//! camera along its normal, the same for every inlier). So each inlier's residual gives one
//! sample of `δz / z² = h / (z · |n · p|)`, and `k` is their robust standard deviation
//! (1.4826 × the median absolute value). The residuals also hold the plane's own unevenness and
//! the sensor's quantisation, so `k` is an upper estimate of the random noise: what thresholds
//! separating surfaces need.
//!
//! Before there is a plane, [`DepthNoise::from_image`] measures the same `k` on the image
//! itself, from second differences along rows (see there): what the normals' edge test needs to
//! tell a depth discontinuity from a noisy surface on a sensor noisier than the Kinect.

use crate::base_frame::BaseFrame;
use crate::cloud::OrganizedCloud;
use crate::plane::PlaneFit;
use crate::tabletop::height_function;

/// Most inliers sampled for the estimate (evenly spread over the inlier list).
const SAMPLES: usize = 2048;
/// Fewest inliers for an estimate.
const MIN_SAMPLES: usize = 64;

/// Depth noise `σ(z) = sigma_per_m2 · z²`, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthNoise {
    /// `k` of `σ(z) = k z²`, 1/metres.
    pub sigma_per_m2: f32,
}

impl DepthNoise {
    /// A Kinect-class structured-light sensor: σ ≈ 1.4 mm at 1 m (the figure the tabletop band
    /// was first set from).
    pub const KINECT: DepthNoise = DepthNoise {
        sigma_per_m2: 1.4e-3,
    };
    /// Smallest `k` an estimate may return (a plane fitted to very few, very clean points
    /// should not make every threshold vanish).
    pub const MIN_SIGMA_PER_M2: f32 = 0.5e-3;
    /// Largest `k` an estimate may return (a warped or cluttered "plane" should not open every
    /// threshold).
    pub const MAX_SIGMA_PER_M2: f32 = 8e-3;

    /// The standard deviation of a depth reading at depth `z_m`, metres.
    #[inline]
    pub fn sigma_m(&self, z_m: f32) -> f32 {
        self.sigma_per_m2 * z_m * z_m
    }

    /// Estimates the noise from the residuals of `plane`'s inliers (see the module docs),
    /// clamped to [`Self::MIN_SIGMA_PER_M2`]..=[`Self::MAX_SIGMA_PER_M2`]; `None` with fewer
    /// than 64 usable inliers.
    pub fn from_plane(cloud: &OrganizedCloud, base: &BaseFrame, plane: &PlaneFit) -> Option<Self> {
        let (w, w0) = height_function(base, plane);
        let inliers = &plane.inlier_pixels;
        let step = (inliers.len() / SAMPLES).max(1);
        let (xs, ys, zs) = (cloud.x(), cloud.y(), cloud.z());
        let mut samples: Vec<f32> = Vec::with_capacity(SAMPLES + 1);
        for &p in inliers.iter().step_by(step) {
            let i = p as usize;
            let (Some(&x), Some(&y), Some(&z)) = (xs.get(i), ys.get(i), zs.get(i)) else {
                continue;
            };
            let h = w[0] * x + w[1] * y + w[2] * z + w0;
            // n · p = h − w0: the camera's distance from the plane, seen from this point.
            let reach = (h - w0).abs() * z;
            if h.is_finite() && reach > 1e-6 {
                samples.push(h.abs() / reach);
            }
        }
        if samples.len() < MIN_SAMPLES {
            return None;
        }
        let mid = samples.len() / 2;
        let (_, median, _) = samples.select_nth_unstable_by(mid, f32::total_cmp);
        let k = (1.4826 * *median).clamp(Self::MIN_SIGMA_PER_M2, Self::MAX_SIGMA_PER_M2);
        Some(DepthNoise { sigma_per_m2: k })
    }
}

/// Rows sampled by [`DepthNoise::from_image`] (evenly spread over the image).
const IMAGE_ROWS: usize = 32;
/// Pixel triples [`DepthNoise::from_image`] samples, about (evenly spread over those rows).
const IMAGE_SAMPLES: usize = 512;

/// Largest `k` [`DepthNoise::from_image`] returns: σ 25 mm at 1 m, far noisier than any
/// table-top depth camera.
const MAX_IMAGE_SIGMA_PER_M2: f32 = 25e-3;

impl DepthNoise {
    /// Estimates the noise from the image alone: along rows, the second difference
    /// `z[c−1] − 2 z[c] + z[c+1]` of three valid pixels is zero on a plane (to first order,
    /// whatever its slant) and has standard deviation `√6 σ(z)` from the noise, so each triple
    /// gives one sample of `k` as `|Δ²z| / (√6 z²)`; the estimate is their robust standard
    /// deviation (1.4826 × the median), the few triples across depth discontinuities and
    /// creases being outliers the median ignores. A quantising sensor (the Kinect's 1/8-pixel
    /// disparity steps) gives mostly zero differences, so the estimate is low there: it is a
    /// floor for thresholds, never a replacement of [`DepthNoise::from_plane`]. `None` with
    /// fewer than 64 triples; at most 25 mm at 1 m.
    pub fn from_image(cloud: &OrganizedCloud) -> Option<Self> {
        let (width, height) = (cloud.width(), cloud.height());
        if width < 3 || height == 0 {
            return None;
        }
        let zs = cloud.z();
        let row_step = (height / IMAGE_ROWS).max(1);
        let column_step = (width * IMAGE_ROWS.min(height) / IMAGE_SAMPLES).max(1);
        let mut samples: Vec<f32> = Vec::with_capacity(2 * IMAGE_SAMPLES);
        for r in (row_step / 2..height).step_by(row_step) {
            let Some(row) = zs.get(r * width..(r + 1) * width) else {
                break;
            };
            for c in (1..width - 1).step_by(column_step) {
                let (a, z, b) = (row[c - 1], row[c], row[c + 1]);
                // NaN (a hole) fails the comparison.
                if !(a > 0.0 && z > 0.0 && b > 0.0) {
                    continue;
                }
                let second = (a - 2.0 * z + b).abs();
                samples.push(second / (6f32.sqrt() * z * z));
            }
        }
        if samples.len() < MIN_SAMPLES {
            return None;
        }
        let mid = samples.len() / 2;
        let (_, median, _) = samples.select_nth_unstable_by(mid, f32::total_cmp);
        let k = (1.4826 * *median).min(MAX_IMAGE_SIGMA_PER_M2);
        Some(DepthNoise { sigma_per_m2: k })
    }
}

impl Default for DepthNoise {
    fn default() -> Self {
        Self::KINECT
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
pub(crate) mod tests {
    use super::*;
    use interfaces::Intrinsics;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A `width × height` image of a slanted plane 1–1.9 m away (with `steps`, every 20
    /// columns alternately 0.2 m farther), with Gaussian depth noise `σ = k z²` (`k` in 1/m)
    /// rounded to `step_m`, through Kinect-like intrinsics.
    pub(crate) fn noisy_plane(
        (width, height): (usize, usize),
        steps: bool,
        k: f32,
        step_m: f32,
    ) -> OrganizedCloud {
        let intr = Intrinsics::kinect(width as u32, height as u32);
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let (mut xs, mut ys, mut zs) = (Vec::new(), Vec::new(), Vec::new());
        for r in 0..height {
            for c in 0..width {
                let (u, v) = (c as f32 / width as f32, r as f32 / height as f32);
                let step = if steps && (c / 20) % 2 == 1 { 0.2 } else { 0.0 };
                let z = 1.0 + 0.5 * u + 0.2 * v + step;
                // Box–Muller.
                let (a, b): (f32, f32) = (rng.random_range(1e-7..1.0), rng.random());
                let gauss = (-2.0 * a.ln()).sqrt() * (std::f32::consts::TAU * b).cos();
                let mut z = z + gauss * k * z * z;
                if step_m > 0.0 {
                    z = (z / step_m).round() * step_m;
                }
                xs.push((c as f32 - intr.cx as f32) * z / intr.fx as f32);
                ys.push((r as f32 - intr.cy as f32) * z / intr.fy as f32);
                zs.push(z);
            }
        }
        OrganizedCloud::from_xyz(width, height, xs, ys, zs).unwrap()
    }

    #[test]
    fn from_image_measures_a_slanted_planes_noise_through_depth_steps() {
        for (width, height) in [(160, 120), (640, 480)] {
            for k in [1.5e-3f32, 5e-3, 12e-3] {
                let cloud = noisy_plane((width, height), true, k, 0.0);
                let measured = DepthNoise::from_image(&cloud).unwrap().sigma_per_m2;
                assert!(
                    (measured / k - 1.0).abs() < 0.15,
                    "{width}x{height}: k {k} measured {measured}"
                );
            }
        }
    }

    #[test]
    fn from_image_is_low_on_a_quantising_sensor_and_none_without_depth() {
        let cloud = noisy_plane((160, 120), true, 0.5e-3, 0.005);
        let measured = DepthNoise::from_image(&cloud).unwrap().sigma_per_m2;
        assert!(measured < DepthNoise::KINECT.sigma_per_m2, "{measured}");
        let empty =
            OrganizedCloud::from_xyz(4, 4, vec![0.0; 16], vec![0.0; 16], vec![0.0; 16]).unwrap();
        assert_eq!(DepthNoise::from_image(&empty), None);
    }
}
