//! Kinect-like depth noise, deterministic per seed and frame.
//!
//! The Kinect measures disparity `d = f·b / z` (focal length `f` in full-resolution pixels,
//! baseline `b`) and quantises it to 1/8 pixel, so the depth error grows with z². This model
//! adds Gaussian disparity noise, quantises, converts back, and drops depth where the sensor
//! has none: outside its range, at grazing incidence, where the projector (`baseline_m` to the
//! camera's right, +x of the optical frame) cannot light the surface — the one-sided shadow
//! left of a near object's edge — and along depth discontinuities (the shadow band behind an
//! object's edge, and some pixels on the edge itself).

use rand::rngs::SmallRng;
use rand::{RngCore, SeedableRng};

use crate::render::RayImage;

/// Parameters of the depth noise: a scenario's `[sim.depth_noise]` table, each field optional
/// (the defaults are the Kinect's).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseModel {
    /// Focal length of the disparity image, full-resolution pixels.
    pub focal_px: f32,
    /// Projector–camera baseline, metres.
    pub baseline_m: f32,
    /// Standard deviation of the disparity noise, pixels.
    pub disparity_sigma_px: f32,
    /// Disparity quantisation step, pixels.
    pub disparity_step_px: f32,
    /// Nearest valid depth, metres.
    pub min_range_m: f32,
    /// Farthest valid depth, metres.
    pub max_range_m: f32,
    /// Incidence angles beyond this give no depth, degrees from the surface normal.
    pub grazing_deg: f32,
    /// A neighbour nearer by more than this fraction of the depth makes a pixel an edge.
    pub edge_jump_ratio: f32,
    /// Chance that a pixel behind an edge (in its shadow) has no depth.
    pub shadow_dropout: f32,
    /// Chance that a pixel on the near side of an edge has no depth.
    pub edge_dropout: f32,
    /// Whether pixels the projector cannot light (it stands `baseline_m` to the camera's
    /// right) get no depth: the band left of a near object's edge, as wide as the disparity
    /// step across it.
    pub projector_shadow: bool,
}

impl Default for NoiseModel {
    fn default() -> Self {
        NoiseModel {
            focal_px: 580.0,
            baseline_m: 0.075,
            disparity_sigma_px: 0.07,
            disparity_step_px: 0.125,
            min_range_m: 0.5,
            max_range_m: 4.0,
            grazing_deg: 80.0,
            edge_jump_ratio: 0.04,
            shadow_dropout: 0.8,
            edge_dropout: 0.25,
            projector_shadow: true,
        }
    }
}

impl NoiseModel {
    /// No noise: exact depth, only the range limits applied.
    pub fn exact() -> Self {
        NoiseModel {
            disparity_sigma_px: 0.0,
            disparity_step_px: 0.0,
            grazing_deg: 90.0,
            shadow_dropout: 0.0,
            edge_dropout: 0.0,
            projector_shadow: false,
            ..Self::default()
        }
    }

    /// The standard deviation of the depth at `z_m` the model predicts, metres:
    /// `z² / (f·b) · sqrt(σ_d² + step²/12)`.
    pub fn depth_sigma_m(&self, z_m: f32) -> f32 {
        let sd = (self.disparity_sigma_px.powi(2) + self.disparity_step_px.powi(2) / 12.0).sqrt();
        z_m * z_m / (self.focal_px * self.baseline_m) * sd
    }

    /// Noisy depth in millimetres (0 = no reading) of a ray image whose focal length is
    /// `fx_px`, deterministic in `(seed, sequence)`.
    pub fn apply(&self, img: &RayImage, fx_px: f32, seed: u64, sequence: u64) -> Vec<u16> {
        let shadow = if self.projector_shadow {
            self.projector_shadow_mask(img, fx_px)
        } else {
            Vec::new()
        };
        let mut rng = SmallRng::seed_from_u64(seed ^ sequence.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let (w, h) = (img.width as usize, img.height as usize);
        let fb = self.focal_px * self.baseline_m;
        let cos_min = self.grazing_deg.to_radians().cos();
        let inv_step = if self.disparity_step_px > 0.0 {
            1.0 / self.disparity_step_px
        } else {
            0.0
        };
        let mut out = vec![0u16; w * h];
        for v in 0..h {
            for u in 0..w {
                let k = v * w + u;
                let z = img.depth_m[k];
                let noise_bits = rng.next_u64();
                if !(z >= self.min_range_m && z <= self.max_range_m)
                    || img.cos_incidence[k] < cos_min
                    || shadow.get(k).copied().unwrap_or(false)
                {
                    continue;
                }
                let (shadow, edge) = self.edge_kind(img, u, v, z);
                if shadow || edge {
                    let p = if shadow {
                        self.shadow_dropout
                    } else {
                        self.edge_dropout
                    };
                    if (rng.next_u32() as f32) < p * u32::MAX as f32 {
                        continue;
                    }
                }
                let mut d = fb / z + self.disparity_sigma_px * gaussian(noise_bits);
                if self.disparity_step_px > 0.0 {
                    // Positive values: truncating `x + 0.5` rounds without a libm call.
                    d = ((d * inv_step + 0.5) as i32) as f32 * self.disparity_step_px;
                }
                if d <= 0.0 {
                    continue;
                }
                let z_noisy = fb / d;
                if z_noisy >= self.min_range_m && z_noisy <= self.max_range_m {
                    out[k] = (z_noisy * 1000.0 + 0.5) as u16;
                }
            }
        }
        out
    }

    /// The pixels the projector cannot light, row-major. The projector stands `baseline_m` to
    /// the camera's right, so a surface point at column u and depth z appears to it at column
    /// `u − fx·b/z` of the same row; scanning each row from the projector's side, a point whose
    /// projector column is not left of every nearer-to-the-projector point's is hidden from
    /// it by them.
    pub fn projector_shadow_mask(&self, img: &RayImage, fx_px: f32) -> Vec<bool> {
        let (w, h) = (img.width as usize, img.height as usize);
        let fb = fx_px * self.baseline_m;
        let mut mask = vec![false; w * h];
        for v in 0..h {
            let mut min_column = f32::INFINITY;
            for u in (0..w).rev() {
                let k = v * w + u;
                let z = img.depth_m[k];
                if !z.is_finite() || z <= 0.0 {
                    continue;
                }
                let column = u as f32 - fb / z;
                if column >= min_column {
                    mask[k] = true;
                } else {
                    min_column = column;
                }
            }
        }
        mask
    }

    /// Whether a pixel lies in the shadow behind an edge (a 4-neighbour is much nearer) or on
    /// the near side of one (a neighbour is much farther or empty).
    fn edge_kind(&self, img: &RayImage, u: usize, v: usize, z: f32) -> (bool, bool) {
        let (w, h) = (img.width as usize, img.height as usize);
        let jump = self.edge_jump_ratio * z;
        let (mut shadow, mut edge) = (false, false);
        let mut look = |k: usize| {
            let n = img.depth_m[k];
            if n < z - jump {
                shadow = true;
            } else if n > z + jump {
                edge = true;
            }
        };
        if u > 0 {
            look(v * w + u - 1);
        }
        if u + 1 < w {
            look(v * w + u + 1);
        }
        if v > 0 {
            look((v - 1) * w + u);
        }
        if v + 1 < h {
            look((v + 1) * w + u);
        }
        (shadow, edge)
    }
}

/// An approximately standard normal number from 64 random bits: the sum of four 16-bit
/// uniforms (Irwin–Hall), centred and scaled to unit variance.
pub(crate) fn gaussian(bits: u64) -> f32 {
    let s: u32 = (0..4).map(|i| ((bits >> (16 * i)) & 0xFFFF) as u32).sum();
    let sum = s as f32 / 65535.0;
    (sum - 2.0) * 3f32.sqrt()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_variance() {
        let mut rng = SmallRng::seed_from_u64(1);
        let xs: Vec<f32> = (0..200_000).map(|_| gaussian(rng.next_u64())).collect();
        let mean = xs.iter().sum::<f32>() / xs.len() as f32;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / xs.len() as f32;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.02,
            "{mean} {var}"
        );
    }

    /// A 100 × 4 image: a wall at 2 m with a block at 1 m over columns 40..60.
    fn block_before_a_wall() -> RayImage {
        let (w, h) = (100u32, 4u32);
        let depth_m: Vec<f32> = (0..w * h)
            .map(|k| {
                if (40..60).contains(&(k % w)) {
                    1.0
                } else {
                    2.0
                }
            })
            .collect();
        RayImage {
            width: w,
            height: h,
            cos_incidence: vec![1.0; depth_m.len()],
            ids: vec![1; depth_m.len()],
            depth_m,
        }
    }

    #[test]
    fn the_projector_shadow_lies_left_of_a_near_edge_and_is_the_disparity_step_wide() {
        let img = block_before_a_wall();
        // fx = 100 px, b = 0.075 m: disparity 7.5 px at 1 m, 3.75 px at 2 m; the wall behind
        // the block's left edge (projector column 40 − 7.5) hides the wall from the projector
        // where u − 3.75 ≥ 32.5: columns 37..=39, 3.75 px wide.
        let m = NoiseModel::default();
        let mask = m.projector_shadow_mask(&img, 100.0);
        for v in 0..4 {
            let row = &mask[v * 100..(v + 1) * 100];
            let shadowed: Vec<usize> = (0..100).filter(|&u| row[u]).collect();
            assert_eq!(shadowed, vec![37, 38, 39], "row {v}");
        }
        let exact = NoiseModel {
            projector_shadow: true,
            ..NoiseModel::exact()
        };
        let depth = exact.apply(&img, 100.0, 1, 0);
        assert!((37..40).all(|u| depth[u] == 0), "{:?}", &depth[30..45]);
        assert!(depth[36] == 2000 && depth[40] == 1000 && depth[60] == 2000);
        // Without it the wall keeps its depth there.
        let depth = NoiseModel::exact().apply(&img, 100.0, 1, 0);
        assert!((37..40).all(|u| depth[u] == 2000));
    }

    #[test]
    fn sigma_grows_with_square_of_depth() {
        let m = NoiseModel::default();
        let r = m.depth_sigma_m(2.0) / m.depth_sigma_m(1.0);
        assert!((r - 4.0).abs() < 1e-4);
        assert!(m.depth_sigma_m(1.0) > 0.001 && m.depth_sigma_m(1.0) < 0.01);
    }
}
