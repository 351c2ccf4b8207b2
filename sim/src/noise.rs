//! Kinect-like depth noise, deterministic per seed and frame.
//!
//! The Kinect measures disparity `d = f·b / z` (focal length `f` in full-resolution pixels,
//! baseline `b`) and quantises it to 1/8 pixel, so the depth error grows with z². This model
//! adds Gaussian disparity noise, quantises, converts back, and drops depth where the sensor
//! has none: outside its range, at grazing incidence, where the projector (`baseline_m` to the
//! camera's right, +x of the optical frame) cannot light the surface — the one-sided shadow
//! left of a near object's edge — and along depth discontinuities (the shadow band behind an
//! object's edge, and some pixels on the edge itself). On top of the per-pixel noise a smooth,
//! low-frequency disparity offset, drawn afresh for every frame, shifts neighbouring pixels
//! alike: the spatially correlated error of structured-light sensors.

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
    /// Standard deviation of the spatially correlated disparity offset, pixels (0: none).
    pub correlated_sigma_px: f32,
    /// Spacing of the correlated offset's grid of independent values, in pixels of a
    /// 640-column image (scaled with the image width, so the same angle at every
    /// resolution); between grid points the offset is interpolated.
    pub correlated_cell_px: f32,
}

/// Mixed into the frame's seed for the correlated offset's grid, so it does not share the
/// per-pixel stream.
const CORRELATED_STREAM: u64 = 0xC022_E1A7_ED00_5E5D;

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
            correlated_sigma_px: 0.04,
            correlated_cell_px: 40.0,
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
            correlated_sigma_px: 0.0,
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
        let offsets = self.correlated_offsets(img.width, img.height, seed, sequence);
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
                let mut d = fb / z
                    + self.disparity_sigma_px * gaussian(noise_bits)
                    + offsets.get(k).copied().unwrap_or(0.0);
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

    /// The correlated disparity offset of frame `sequence` at every pixel of a `width ×
    /// height` image, row-major, pixels (empty when `correlated_sigma_px` is 0): independent
    /// Gaussian values of standard deviation `correlated_sigma_px` on a grid `correlated_cell_px`
    /// (at 640 columns) apart, interpolated bilinearly and divided by the root of the sum of the
    /// squared weights, so every pixel's offset has the configured variance while neighbours
    /// within a cell share most of it. Deterministic in `(seed, sequence)`.
    pub fn correlated_offsets(
        &self,
        width: u32,
        height: u32,
        seed: u64,
        sequence: u64,
    ) -> Vec<f32> {
        if self.correlated_sigma_px <= 0.0 || width == 0 || height == 0 {
            return Vec::new();
        }
        let (w, h) = (width as usize, height as usize);
        let cell = (self.correlated_cell_px * width as f32 / 640.0).max(1.0);
        let (gw, gh) = (
            (w as f32 / cell).ceil() as usize + 2,
            (h as f32 / cell).ceil() as usize + 2,
        );
        let mut rng = SmallRng::seed_from_u64(
            (seed ^ CORRELATED_STREAM) ^ sequence.wrapping_mul(0xD1B5_4A32_D192_ED03),
        );
        let grid: Vec<f32> = (0..gw * gh).map(|_| gaussian(rng.next_u64())).collect();
        let mut out = Vec::with_capacity(w * h);
        for v in 0..h {
            let gy = v as f32 / cell;
            let (j, fy) = (gy as usize, gy.fract());
            for u in 0..w {
                let gx = u as f32 / cell;
                let (i, fx) = (gx as usize, gx.fract());
                let weights = [
                    (1.0 - fx) * (1.0 - fy),
                    fx * (1.0 - fy),
                    (1.0 - fx) * fy,
                    fx * fy,
                ];
                let values = [
                    grid[j * gw + i],
                    grid[j * gw + i + 1],
                    grid[(j + 1) * gw + i],
                    grid[(j + 1) * gw + i + 1],
                ];
                let sum: f32 = weights.iter().zip(values).map(|(a, b)| a * b).sum();
                let norm = weights.iter().map(|a| a * a).sum::<f32>().sqrt();
                out.push(self.correlated_sigma_px * sum / norm);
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

    /// The correlated offset: the configured variance at every pixel, neighbours nearly equal,
    /// pixels several cells apart independent, the same per (seed, frame) and new per frame.
    #[test]
    fn correlated_offsets_have_the_configured_variance_and_correlation_length() {
        let m = NoiseModel {
            correlated_sigma_px: 0.05,
            correlated_cell_px: 40.0,
            ..NoiseModel::default()
        };
        let (w, h) = (160u32, 120u32);
        // At 160 columns a cell is 10 px. Pixel pairs: (a, neighbour), (a, 6 cells away).
        let a = 55 * 160 + 73;
        let (near, far) = (a + 1, a + 60);
        let (mut xs, mut ns, mut fs) = (Vec::new(), Vec::new(), Vec::new());
        let mut all = Vec::new();
        for frame in 0..2000u64 {
            let o = m.correlated_offsets(w, h, 11, frame);
            assert_eq!(o.len(), (w * h) as usize);
            xs.push(o[a]);
            ns.push(o[near]);
            fs.push(o[far]);
            if frame < 40 {
                all.extend(o.iter().step_by(7).copied());
            }
        }
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
        let var = |v: &[f32]| {
            let m = mean(v);
            v.iter().map(|x| (x - m).powi(2)).sum::<f32>() / v.len() as f32
        };
        let corr = |x: &[f32], y: &[f32]| {
            let (mx, my) = (mean(x), mean(y));
            let c: f32 = x
                .iter()
                .zip(y)
                .map(|(a, b)| (a - mx) * (b - my))
                .sum::<f32>()
                / x.len() as f32;
            c / (var(x) * var(y)).sqrt()
        };
        let sd = var(&xs).sqrt();
        assert!((sd - 0.05).abs() < 0.004, "σ at one pixel {sd}");
        let sd_all = var(&all).sqrt();
        assert!((sd_all - 0.05).abs() < 0.003, "σ over the image {sd_all}");
        let (cn, cf) = (corr(&xs, &ns), corr(&xs, &fs));
        assert!(cn > 0.9, "neighbours correlate: {cn}");
        assert!(cf.abs() < 0.1, "pixels 6 cells apart do not: {cf}");
        assert_eq!(
            m.correlated_offsets(w, h, 11, 5),
            m.correlated_offsets(w, h, 11, 5)
        );
        assert_ne!(
            m.correlated_offsets(w, h, 11, 5),
            m.correlated_offsets(w, h, 11, 6)
        );
        assert!(
            NoiseModel::exact()
                .correlated_offsets(w, h, 11, 5)
                .is_empty()
        );
    }

    /// Through `apply`: on a flat wall without per-pixel noise the depth error is the offset's,
    /// so neighbouring pixels err alike and far ones do not.
    #[test]
    fn correlated_offsets_shift_neighbouring_depths_alike() {
        let m = NoiseModel {
            correlated_sigma_px: 0.1,
            disparity_step_px: 0.0,
            ..NoiseModel::exact()
        };
        let (w, h) = (160u32, 4u32);
        let img = RayImage {
            width: w,
            height: h,
            cos_incidence: vec![1.0; (w * h) as usize],
            ids: vec![1; (w * h) as usize],
            depth_m: vec![1.5; (w * h) as usize],
        };
        let (mut near, mut far, mut total) = (0.0f64, 0.0f64, 0.0f64);
        for frame in 0..300u64 {
            let d = m.apply(&img, 130.0, 3, frame);
            let e = |u: usize| f64::from(d[160 + u]) - 1500.0;
            near += (e(20) - e(21)).powi(2);
            far += (e(20) - e(140)).powi(2);
            total += e(20).powi(2);
        }
        // z²/(f·b)·σ_d = 2.25 / 43.5 · 0.1 m = 5.2 mm at 1.5 m.
        let sd = (total / 300.0).sqrt();
        assert!((sd - 5.2).abs() < 0.8, "σ_z {sd} mm");
        assert!(near < far / 10.0, "neighbours {near}, far {far}");
    }

    #[test]
    fn sigma_grows_with_square_of_depth() {
        let m = NoiseModel::default();
        let r = m.depth_sigma_m(2.0) / m.depth_sigma_m(1.0);
        assert!((r - 4.0).abs() < 1e-4);
        assert!(m.depth_sigma_m(1.0) > 0.001 && m.depth_sigma_m(1.0) < 0.01);
    }
}
