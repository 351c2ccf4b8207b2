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

impl Default for DepthNoise {
    fn default() -> Self {
        Self::KINECT
    }
}
