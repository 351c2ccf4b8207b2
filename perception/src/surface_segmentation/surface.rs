//! The per-pixel tests of the organized segmentation: whether two neighbouring pixels are one
//! surface, and whether a pixel lies on a concave crease (see the parent module's docs); and
//! the union-find the segments are linked with.

use crate::depth_noise::DepthNoise;

/// The thresholds of the crease test.
#[derive(Debug, Clone, Copy)]
pub(super) struct CreaseTest {
    pub(super) min_concavity: f32,
    pub(super) fold_ratio: f32,
}

/// Everything the per-pixel tests read, borrowed once.
#[derive(Clone, Copy)]
pub(super) struct Surface<'a> {
    pub(super) x: &'a [f32],
    pub(super) y: &'a [f32],
    pub(super) z: &'a [f32],
    pub(super) nx: &'a [f32],
    pub(super) ny: &'a [f32],
    pub(super) nz: &'a [f32],
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) jump_per_m: f32,
    pub(super) jump_sigmas: f32,
    pub(super) plane_sigmas: f32,
    pub(super) plane_normal_cos: f32,
    pub(super) noise: DepthNoise,
}

impl Surface<'_> {
    /// True when pixels `p` and `q` (both valid points) are one surface (module docs).
    #[inline(always)]
    pub(super) fn continuous(&self, p: usize, q: usize) -> bool {
        let (zp, zq) = (self.z[p], self.z[q]);
        let near = if zp < zq { zp } else { zq };
        let sigma = self.noise.sigma_m(near);
        if (zp - zq).abs() <= self.jump_per_m * near + self.jump_sigmas * sigma {
            return true;
        }
        let (n, m) = (
            [self.nx[p], self.ny[p], self.nz[p]],
            [self.nx[q], self.ny[q], self.nz[q]],
        );
        // Without a normal (NaN) there is no tangent plane.
        let agree = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
        if agree.is_nan() || agree < self.plane_normal_cos {
            return false;
        }
        let d = [self.x[q] - self.x[p], self.y[q] - self.y[p], zq - zp];
        (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]).abs() <= self.plane_sigmas * sigma
    }

    /// Concavity of the normals at `a` and `b`: `(n_b − n_a) · (p_b − p_a)` and `|p_b − p_a|`;
    /// `None` when either has no normal.
    #[inline(always)]
    pub(super) fn concavity(&self, a: usize, b: usize) -> Option<(f32, f32)> {
        let dn = [
            self.nx[b] - self.nx[a],
            self.ny[b] - self.ny[a],
            self.nz[b] - self.nz[a],
        ];
        let d = [
            self.x[b] - self.x[a],
            self.y[b] - self.y[a],
            self.z[b] - self.z[a],
        ];
        let dot = dn[0] * d[0] + dn[1] * d[1] + dn[2] * d[2];
        // NaN (no normal or no point) fails the comparison.
        if !dot.is_finite() {
            return None;
        }
        Some((dot, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()))
    }

    /// Whether pixel `p` (at row `r`, column `c`) lies on a concave fold at `stride` pixels,
    /// and its bend along the row (the normalised concavity `stride` pixels to either side,
    /// NaN where there is none). On a fold the normals `stride` pixels to either side (along
    /// the row or the column) turn towards each other by more than `crease.min_concavity`, and
    /// those `2 × stride` away by not much more (a fold's normals are those of its two faces at
    /// any distance; on a smoothly curved concave surface, the inside of a bowl, the turn grows
    /// with the distance).
    #[inline(always)]
    pub(super) fn crease_and_bend(
        &self,
        p: usize,
        r: usize,
        c: usize,
        stride: usize,
        crease: &CreaseTest,
    ) -> (bool, f32) {
        let (right, below) = (self.width - 1 - c, self.height - 1 - r);
        let along_row = (c.min(right) >= stride)
            .then(|| self.concavity(p - stride, p + stride))
            .flatten()
            .map(normalised);
        let bend = along_row.unwrap_or(f32::NAN);
        let on_crease = along_row
            .is_some_and(|near| self.folded(near, p, stride, c.min(right) >= 2 * stride, crease))
            || (r.min(below) >= stride
                && self
                    .concavity(p - stride * self.width, p + stride * self.width)
                    .is_some_and(|near| {
                        self.folded(
                            normalised(near),
                            p,
                            stride * self.width,
                            r.min(below) >= 2 * stride,
                            crease,
                        )
                    }));
        (on_crease, bend)
    }

    /// Whether the normalised concavity `near` at pixel `p`, measured `step` indices to either
    /// side, is a fold: beyond the threshold, and not much less than the concavity at twice
    /// the step when `wide_fits` (a crease near the image's edge has no wider measure).
    #[inline(always)]
    fn folded(
        &self,
        near: f32,
        p: usize,
        step: usize,
        wide_fits: bool,
        crease: &CreaseTest,
    ) -> bool {
        if near >= -crease.min_concavity {
            return false;
        }
        let wide = if wide_fits {
            self.concavity(p - 2 * step, p + 2 * step)
        } else {
            None
        };
        wide.is_none_or(|wide| near <= crease.fold_ratio * normalised(wide))
    }
}

/// A concavity `(dot, length)` divided by its length.
#[inline(always)]
fn normalised((dot, len): (f32, f32)) -> f32 {
    dot / len.max(1e-6)
}

pub(super) fn find(parent: &mut [u32], mut a: u32) -> u32 {
    while parent[a as usize] != a {
        let up = parent[parent[a as usize] as usize];
        parent[a as usize] = up;
        a = up;
    }
    a
}

pub(super) fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index is the root: components keep the order of their first point.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi as usize] = lo;
    }
}
