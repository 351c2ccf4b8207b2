//! Surface normals from integral images (Holzer et al., as the seed paper uses them).
//!
//! For a pixel `(r, c)` and radius `R`, the horizontal tangent is the mean of the valid points in
//! the half window right of the pixel minus the mean of those left of it (rows `r-R..=r+R`); the
//! vertical tangent likewise below minus above. Each mean is a box sum of an integral image of
//! the points and of a validity count, four lookups whatever `R` is, so the cost is linear in the
//! number of pixels and independent of `R`. The normal is the cross product of the two tangents,
//! turned towards the camera (`n · p < 0`).
//!
//! A pixel gets no normal (NaN) when it is a hole, when its window holds too few valid points
//! or an empty half, or when its window crosses a depth discontinuity: an integral image of
//! edge marks (sharing one channel with the validity count) counts, per window, the pixels whose
//! depth differs from the previous valid pixel in their row or column by more than
//! `max_depth_change_factor × z × pixel angle × gap`, and by
//! more than [`EDGE_NOISE_SIGMAS`] of the sensor's noise when it is given ([`NormalParams::noise`]:
//! on a noisy sensor the first bound alone makes every pixel an edge). Gaps over holes count, so
//! the shadow band a Kinect leaves behind an object's edge does not hide the jump.
//!
//! Only `2R + 2` rows of the integral image are alive at a time (a ring buffer): the rows a
//! window needs are computed once, just before they are first needed, which keeps the working
//! set in cache. The sums are fixed point (50 µm units) in wrapping `i32` arithmetic: the
//! integral values themselves overflow, but a window sum, a difference of four of them, is exact
//! modulo 2³² and fits in `i32`, so every window sum is exact, and the integer lanes are twice
//! as wide in SIMD as `f64` ones would be. Coordinates beyond 90 m take no part. The validity
//! count and the edge marks are packed in one channel, 16 bits each: a window holds fewer
//! than 2¹⁵ pixels, so neither field of a window sum overflows into the other.

use crate::cloud::OrganizedCloud;
use crate::depth_noise::DepthNoise;

/// Parameters of the normal estimation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalParams {
    /// Half size of the averaging window: `(2R + 1)²` pixels.
    pub radius_px: usize,
    /// Largest depth change between neighbouring valid pixels that is still one surface, as a
    /// multiple of `z × pixel angle` (the lateral size of a pixel at that depth); 10 tolerates
    /// surfaces seen at grazing angles up to about 84° and Kinect quantisation.
    pub max_depth_change_factor: f32,
    /// Smallest fraction of valid pixels in the window.
    pub min_valid_fraction: f32,
    /// The sensor's depth noise measured on the frame ([`DepthNoise::from_image`]): a depth
    /// change within 5 standard deviations of the difference of two noisy depths is never an
    /// edge, so a sensor noisier than the Kinect does not mark every pixel an edge. `None`: the
    /// depth-change factor alone.
    pub noise: Option<DepthNoise>,
}

/// How many standard deviations of the difference of two noisy depths (`√2 σ(z)`) a depth
/// change must exceed to be an edge: 5 makes a false edge between two pixels of one surface
/// a one-in-a-million event.
pub const EDGE_NOISE_SIGMAS: f32 = 5.0;

impl NormalParams {
    /// Parameters for an image `width` pixels wide: a radius of `width / 80` pixels (8 at
    /// 640x480, 2 at 160x120), i.e. about the same patch of surface at every resolution.
    pub fn for_width(width: usize) -> Self {
        NormalParams {
            radius_px: (width / 80).clamp(1, 16),
            max_depth_change_factor: 10.0,
            min_valid_fraction: 0.3,
            noise: None,
        }
    }
}

/// One normal per pixel in the camera's optical frame, unit length, NaN where there is none.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Normals {
    width: usize,
    height: usize,
    nx: Vec<f32>,
    ny: Vec<f32>,
    nz: Vec<f32>,
}

impl Normals {
    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// x components, row-major, NaN without a normal.
    pub fn nx(&self) -> &[f32] {
        &self.nx
    }

    /// y components, row-major, NaN without a normal.
    pub fn ny(&self) -> &[f32] {
        &self.ny
    }

    /// z components, row-major, NaN without a normal.
    pub fn nz(&self) -> &[f32] {
        &self.nz
    }

    /// The normal at row-major pixel index `i`.
    pub fn get(&self, i: usize) -> Option<[f32; 3]> {
        let nx = *self.nx.get(i)?;
        if nx.is_nan() {
            None
        } else {
            Some([nx, self.ny[i], self.nz[i]])
        }
    }

    /// Number of pixels with a normal.
    pub fn count(&self) -> usize {
        self.nx.iter().filter(|v| !v.is_nan()).count()
    }

    /// Sizes the channels for an image; the estimator writes every pixel, so the values of the
    /// last image are not cleared.
    fn reset(&mut self, width: usize, height: usize) {
        self.width = width;
        self.height = height;
        for channel in [&mut self.nx, &mut self.ny, &mut self.nz] {
            channel.resize(width * height, f32::NAN);
        }
    }
}

/// Channels of the integral image: sums of x, y, z, and of the validity count and the edge
/// marks packed in one value (the count in the low 16 bits, the marks above them: a window
/// holds at most (2 `MAX_RADIUS` + 1)² < 2¹⁵ of either, so a window sum of the packed values is
/// the two window sums side by side, exactly, and never negative).
const CHANNELS: usize = 4;
/// The channel of the packed counts.
const COUNTS: usize = 3;
/// The value the packed channel adds for a usable pixel, and for an edge mark.
const ONE_VALID: i32 = 1;
const ONE_EDGE: i32 = 1 << 16;
const _: () = assert!((2 * MAX_RADIUS + 1).pow(2) < 1 << 15);

/// Which part of a window sum [`part`] takes: the whole value (x, y, z)...
const WHOLE: u8 = 0;
/// ...the valid count of the packed channel...
const VALID_COUNT: u8 = 1;
/// ...or its edge marks.
const EDGE_COUNT: u8 = 2;

/// The part `PART` of a window sum (any other value of `PART`: the whole sum).
#[inline(always)]
fn part<const PART: u8>(sum: i32) -> i32 {
    match PART {
        VALID_COUNT => sum & 0xFFFF,
        EDGE_COUNT => sum >> 16,
        _ => sum,
    }
}

/// Fixed-point unit of the coordinate sums, metres (50 µm, far below any depth sensor's noise).
const UNIT_M: f32 = 5e-5;
/// Points farther than this from the camera along any axis take no part (so that no window sum
/// can leave the `i32` range: 33² points × 90 m / 50 µm < 2³¹).
const MAX_COORD_M: f32 = 90.0;
/// Largest radius the fixed-point bound above allows (it also bounds the packed counts).
const MAX_RADIUS: usize = 16;

/// Integral-image normal estimator; keeps its buffers between frames (no allocation per frame
/// once warmed up).
///
/// The ring holds `2R + 2` integral-image rows, channel-major per row. For each image row the
/// estimator forms three bands of column prefix sums (the full window height, the rows above the
/// pixel, the rows below); the four half-window sums of every pixel are differences of shifted
/// slices of them, which the branch-free per-pixel loop takes as it goes (no intermediate
/// arrays).
#[derive(Debug, Default)]
pub struct IntegralNormals {
    ring: Vec<i32>,
    ring_rows: usize,
    /// Values before and after each integral row's `width + 1` prefix sums (the window radius
    /// `R`): the first sum (0) repeated before, the last after. A window clamped to the image
    /// is then a window of the padded row, so every column, the border ones too, goes through
    /// the one vectorised kernel.
    pad: usize,
    /// Depth of the last valid pixel of each column, for vertical edge marks.
    column_last_z: Vec<f32>,
    /// The rows since each column's last valid pixel plus one (as a float: the factor of the
    /// jump threshold); its length is the image width.
    column_gap: Vec<f32>,
    /// The row being built writes every column's updated depth here, then the two swap: a
    /// store that may write back the value it just read compiles to a masked store even when
    /// the value is selected by bit mask (slow on some processors: an AMD EPYC).
    column_next_z: Vec<f32>,
    /// Per pixel of the row being built, per channel: fixed-point x, y, z (0 when not usable)
    /// and the packed count (`ONE_VALID` when usable, plus `ONE_EDGE` on an edge).
    quantised: [Vec<i32>; CHANNELS],
    /// Per pixel of the row being built: a depth jump from the last valid pixel above, then
    /// also one from its left neighbour when that is valid (the row's edge marks but those
    /// after a hole).
    column_jump: Vec<bool>,
    /// Per pixel of the row being built: 1 when it is usable and its left neighbour is not
    /// (0 for the first column).
    after_hole: Vec<u8>,
    /// Per pixel of the row being built: the jump threshold at its depth per pixel of gap,
    /// and the noise's floor under it.
    threshold: Vec<f32>,
    noise_floor: Vec<f32>,
    /// Column prefix sums, `CHANNELS × (width + 1 + 2R)`, of the window band, above and below.
    strip: Vec<i32>,
    upper: Vec<i32>,
    lower: Vec<i32>,
}

/// Integral-image rows bounding the window of image row `centre`.
#[derive(Debug, Clone, Copy)]
struct WindowRows {
    top: usize,
    centre: usize,
    bottom: usize,
}

impl IntegralNormals {
    /// A new estimator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Estimates the normals of `cloud` into `out`.
    pub fn estimate(&mut self, cloud: &OrganizedCloud, params: &NormalParams, out: &mut Normals) {
        estimate_dispatched(self, cloud, params, out);
    }

    /// Sizes and clears the buffers for `cloud` at window radius `radius`; returns the edge
    /// test and whether the noise's floor takes part in it (inlined into the estimation, so
    /// that its pass over the depths has the estimation's vector extensions).
    #[inline(always)]
    fn begin(
        &mut self,
        cloud: &OrganizedCloud,
        params: &NormalParams,
        radius: usize,
    ) -> (EdgeTest, bool) {
        let width = cloud.width();
        self.pad = radius;
        let w = width + 1 + 2 * radius;
        self.ring_rows = 2 * radius + 2;
        reset(&mut self.ring, self.ring_rows * CHANNELS * w, 0);
        reset(&mut self.column_last_z, width, f32::NAN);
        reset(&mut self.column_next_z, width, f32::NAN);
        reset(&mut self.column_gap, width, 1.0);
        for channel in &mut self.quantised {
            reset(channel, width, 0);
        }
        reset(&mut self.column_jump, width, false);
        reset(&mut self.after_hole, width, 0);
        reset(&mut self.threshold, width, 0.0);
        reset(&mut self.noise_floor, width, 0.0);
        for band in [&mut self.strip, &mut self.upper, &mut self.lower] {
            reset(band, CHANNELS * w, 0);
        }
        let edge = EdgeTest {
            factor: params.max_depth_change_factor * cloud.pixel_angle_rad(),
            noise_per_m2: params.noise.map_or(0.0, |n| {
                EDGE_NOISE_SIGMAS * std::f32::consts::SQRT_2 * n.sigma_per_m2
            }),
        };
        // The noise's floor is above the depth-change threshold (at one pixel of gap) only
        // beyond `factor / noise_per_m2`: on a Kinect-class sensor farther than any pixel, so
        // the edge test runs without it.
        let noise_floor =
            edge.noise_per_m2 > 0.0 && edge.noise_per_m2 * farthest(cloud.z()) > edge.factor;
        (edge, noise_floor)
    }

    /// Computes integral row `row + 1` from row `row` and image row `row`, marking edges.
    #[inline(always)]
    fn build_row<const NOISE_FLOOR: bool>(
        &mut self,
        cloud: &OrganizedCloud,
        row: usize,
        edge: EdgeTest,
    ) {
        let width = cloud.width();
        let pad = self.pad;
        let w = width + 1 + 2 * pad;
        let start = row * width;
        let (xs, ys, zs) = (
            &cloud.x()[start..start + width],
            &cloud.y()[start..start + width],
            &cloud.z()[start..start + width],
        );
        let row_len = CHANNELS * w;
        let (above_slot, here_slot) = (row % self.ring_rows, (row + 1) % self.ring_rows);
        // Two different slots of the ring: the previous integral row and the one to write.
        let (above, here): (&[i32], &mut [i32]) = if above_slot < here_slot {
            let (lo, hi) = self.ring.split_at_mut(here_slot * row_len);
            (
                &lo[above_slot * row_len..above_slot * row_len + row_len],
                &mut hi[..row_len],
            )
        } else {
            let (lo, hi) = self.ring.split_at_mut(above_slot * row_len);
            (
                &hi[..row_len],
                &mut lo[here_slot * row_len..here_slot * row_len + row_len],
            )
        };
        let mut here_ch = here.chunks_exact_mut(w);
        let (Some(hx), Some(hy), Some(hz), Some(hn)) = (
            here_ch.next(),
            here_ch.next(),
            here_ch.next(),
            here_ch.next(),
        ) else {
            return;
        };
        let mut above_ch = above.chunks_exact(w);
        let (Some(ax), Some(ay), Some(az), Some(an)) = (
            above_ch.next(),
            above_ch.next(),
            above_ch.next(),
            above_ch.next(),
        ) else {
            return;
        };
        let (col_z, next_z, col_gap) = (
            &self.column_last_z[..width],
            &mut self.column_next_z[..width],
            &mut self.column_gap[..width],
        );
        let to_units = 1.0 / UNIT_M;
        // Per pixel and independent of its row neighbours (a loop that vectorises): whether it
        // is usable, its fixed-point coordinates (0 when not usable), and whether its depth
        // jumps from the last valid pixel above it, updating each column's last valid pixel.
        let [qx, qy, qz, qn] = &mut self.quantised;
        let (qx, qy, qz, qn) = (
            &mut qx[..width],
            &mut qy[..width],
            &mut qz[..width],
            &mut qn[..width],
        );
        let jump_of = &mut self.column_jump[..width];
        let threshold_of = &mut self.threshold[..width];
        let floor_of = &mut self.noise_floor[..width];
        for c in 0..width {
            let (x, y, z) = (xs[c], ys[c], zs[c]);
            // NaN fails the comparison: holes and far points take no part.
            let usable =
                (x.abs() < MAX_COORD_M) & (y.abs() < MAX_COORD_M) & (z.abs() < MAX_COORD_M);
            // Comparisons with NaN are false: no previous valid pixel, no edge.
            let threshold = edge.factor * z;
            let jump = if NOISE_FLOOR {
                let floor = edge.noise_per_m2 * z * z;
                floor_of[c] = floor;
                (z - col_z[c]).abs() > (threshold * col_gap[c]).max(floor)
            } else {
                (z - col_z[c]).abs() > threshold * col_gap[c]
            };
            threshold_of[c] = threshold;
            qn[c] = ONE_VALID * i32::from(usable);
            jump_of[c] = usable & jump;
            // Selections by a bit mask rather than `if`, which the compiler turns into masked
            // stores here (slow on some processors: a tenth of the estimate on an AMD EPYC);
            // for the column's depth the mask is not enough (see `column_next_z`).
            let keep = 0u32.wrapping_sub(u32::from(usable));
            let pick = |a: u32, b: u32| (a & keep) | (b & !keep);
            qx[c] = to_fixed(x * to_units) & keep as i32;
            qy[c] = to_fixed(y * to_units) & keep as i32;
            qz[c] = to_fixed(z * to_units) & keep as i32;
            next_z[c] = f32::from_bits(pick(z.to_bits(), col_z[c].to_bits()));
            col_gap[c] = f32::from_bits(pick(1.0f32.to_bits(), (col_gap[c] + 1.0).to_bits()));
        }
        std::mem::swap(&mut self.column_last_z, &mut self.column_next_z);
        // Along the row: the edge marks, from the jump to the last valid pixel to the left or
        // above (`jump_of` holds the latter). The last valid pixel to the left is almost always
        // the left neighbour: one vectorised pass takes that case and notes the first usable
        // pixel after each hole; a second goes back over the holes for those only.
        let jump = |z: f32, last_z: f32, threshold: f32, floor: f32, gap: f32| {
            // Comparisons with NaN are false: no previous valid pixel, no edge.
            if NOISE_FLOOR {
                (z - last_z).abs() > (threshold * gap).max(floor)
            } else {
                (z - last_z).abs() > threshold * gap
            }
        };
        let after_hole = &mut self.after_hole[..width];
        if let Some(first) = after_hole.first_mut() {
            *first = 0;
        }
        if width > 1 {
            let n = width - 1;
            let (left_q, q) = (&qn[..n], &qn[1..]);
            let (left_z, z) = (&zs[..n], &zs[1..]);
            let (thresholds, floors) = (&threshold_of[1..], &floor_of[1..]);
            let (edges, starts) = (&mut jump_of[1..], &mut after_hole[1..]);
            for i in 0..n {
                let (usable, left_usable) = (q[i] != 0, left_q[i] != 0);
                let row_jump = jump(z[i], left_z[i], thresholds[i], floors[i], 1.0);
                edges[i] |= usable & left_usable & row_jump;
                starts[i] = u8::from(usable & !left_usable);
            }
        }
        for (q, &edge) in qn.iter_mut().zip(&*jump_of) {
            *q += ONE_EDGE * i32::from(edge);
        }
        const GROUP: usize = 16;
        for (g, group) in after_hole.chunks(GROUP).enumerate() {
            if group.iter().fold(0, |any, &s| any | s) == 0 {
                continue;
            }
            for (j, _) in group.iter().enumerate().filter(|&(_, &s)| s != 0) {
                let c = g * GROUP + j;
                // Back over the hole (each hole is walked once): the last usable pixel.
                let Some(k) = (0..c).rev().find(|&k| qn[k] != 0) else {
                    continue;
                };
                if jump(zs[c], zs[k], threshold_of[c], floor_of[c], (c - k) as f32) {
                    qn[c] |= ONE_EDGE;
                }
            }
        }
        // The running sums along the row plus the integral row above, one channel at a time: a
        // serial chain of one add each (the four chains in one loop need more registers than
        // the processor has). The padding before the row repeats its first sum (0), after it
        // its last.
        for ((integral, integral_above), values) in [hx, hy, hz, hn]
            .into_iter()
            .zip([ax, ay, az, an])
            .zip([&*qx, &*qy, &*qz, &*qn])
        {
            let (before, rest) = integral.split_at_mut(pad + 1);
            let (sums, after) = rest.split_at_mut(width);
            before.fill(0);
            let mut run = 0i32;
            for ((h, &a), &v) in sums.iter_mut().zip(&integral_above[pad + 1..]).zip(values) {
                run = run.wrapping_add(v);
                *h = run.wrapping_add(a);
            }
            for (h, &a) in after.iter_mut().zip(&integral_above[pad + 1 + width..]) {
                *h = run.wrapping_add(a);
            }
        }
    }

    /// Fills the three bands of column prefix sums for one image row (padded as the integral
    /// rows are, see `pad`).
    #[inline(always)]
    fn bands(&mut self, rows: WindowRows) {
        let w = self.column_gap.len() + 1 + 2 * self.pad;
        let row_len = CHANNELS * w;
        let slot = |k: usize| (k % self.ring_rows) * row_len;
        let ring = &self.ring[..];
        let t = &ring[slot(rows.top)..slot(rows.top) + row_len];
        let m0 = &ring[slot(rows.centre)..slot(rows.centre) + row_len];
        let m1 = &ring[slot(rows.centre + 1)..slot(rows.centre + 1) + row_len];
        let b = &ring[slot(rows.bottom)..slot(rows.bottom) + row_len];
        // Slices of one length, walked together: no bounds checks, so the loops vectorise.
        let (strip, upper, lower) = (
            &mut self.strip[..row_len],
            &mut self.upper[..row_len],
            &mut self.lower[..row_len],
        );
        for ((s, &b), &t) in strip.iter_mut().zip(b).zip(t) {
            *s = b.wrapping_sub(t);
        }
        for ((u, &m0), &t) in upper.iter_mut().zip(m0).zip(t) {
            *u = m0.wrapping_sub(t);
        }
        for ((d, &b), &m1) in lower.iter_mut().zip(b).zip(m1) {
            *d = b.wrapping_sub(m1);
        }
    }

    /// Normals of one image row: a vectorisable loop over its columns (the padded bands make
    /// every window one of them).
    #[inline(always)]
    fn row_normals(
        &mut self,
        cloud: &OrganizedCloud,
        r: usize,
        radius: usize,
        min_valid: f32,
        out: &mut Normals,
    ) {
        let width = cloud.width();
        let start = r * width;
        let span = start..start + width;
        let centre = Centre {
            x: &cloud.x()[span.clone()],
            y: &cloud.y()[span.clone()],
            z: &cloud.z()[span.clone()],
        };
        let sums = self.window_sums(radius, width);
        row_kernel(
            &sums,
            &centre,
            min_valid,
            [
                &mut out.nx[span.clone()],
                &mut out.ny[span.clone()],
                &mut out.nz[span],
            ],
        );
    }

    /// Half-window sums of the `n` pixels of a row as pairs of shifted slices of the padded
    /// bands (the kernel takes their differences as it goes): pixel `c`'s prefix sum `S[k]`
    /// is the padded band's value `k + R`, its window's left end `S[c − R]` the value `c`.
    #[inline(always)]
    fn window_sums<'a>(&'a self, radius: usize, n: usize) -> WindowSums<'a> {
        let w = self.column_gap.len() + 1 + 2 * self.pad;
        let (strip, upper, lower) = (&self.strip[..], &self.upper[..], &self.lower[..]);
        let shifted = |band: &'a [i32], ch: usize, hi: usize, lo: usize| {
            let channel = &band[ch * w..(ch + 1) * w];
            Shifted {
                hi: &channel[hi..hi + n],
                lo: &channel[lo..lo + n],
            }
        };
        let quad = |ch: usize| {
            [
                shifted(strip, ch, radius, 0),                  // left: S[c] − S[c−R]
                shifted(strip, ch, 2 * radius + 1, radius + 1), // right: S[c+R+1] − S[c+1]
                shifted(upper, ch, 2 * radius + 1, 0),          // up
                shifted(lower, ch, 2 * radius + 1, 0),          // down
            ]
        };
        WindowSums {
            x: quad(0),
            y: quad(1),
            z: quad(2),
            n: quad(COUNTS),
            full: shifted(strip, COUNTS, 2 * radius + 1, 0),
        }
    }
}

/// The estimation, compiled for the CPU's vector extensions (AVX2 and FMA where the processor
/// has them, chosen at run time) with every per-row step inlined into it.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn estimate_dispatched(
    est: &mut IntegralNormals,
    cloud: &OrganizedCloud,
    params: &NormalParams,
    out: &mut Normals,
) {
    let (width, height) = (cloud.width(), cloud.height());
    let radius = params.radius_px.clamp(1, MAX_RADIUS);
    out.reset(width, height);
    let (edge, noise_floor) = est.begin(cloud, params, radius);
    let side = (2 * radius + 1) as f32;
    let min_valid = (params.min_valid_fraction * side * side).ceil().max(3.0);
    // Integral row k covers image rows 0..k; row 0 is zero (the ring starts zeroed).
    let mut built = 0usize;
    for r in 0..height {
        let bottom = (r + radius + 1).min(height);
        while built < bottom {
            if noise_floor {
                est.build_row::<true>(cloud, built, edge);
            } else {
                est.build_row::<false>(cloud, built, edge);
            }
            built += 1;
        }
        est.bands(WindowRows {
            top: r.saturating_sub(radius),
            centre: r,
            bottom,
        });
        est.row_normals(cloud, r, radius, min_valid, out);
    }
}

/// `v` rounded to the nearest integer, for `|v| < 2²²` (coordinates within `MAX_COORD_M`):
/// adding 1.5 · 2²³ leaves the integer in the low mantissa bits. A float add and an integer
/// subtraction, which vectorise, where `as i32` needs saturation fix-ups.
#[inline(always)]
fn to_fixed(v: f32) -> i32 {
    const MAGIC: f32 = 12_582_912.0;
    ((v + MAGIC).to_bits() as i32).wrapping_sub(MAGIC.to_bits() as i32)
}

/// The largest of `zs` (0 when none is positive; NaN ignored), in lanes of eight that vectorise.
#[inline(always)]
fn farthest(zs: &[f32]) -> f32 {
    let mut lanes = [0.0f32; 8];
    let chunks = zs.chunks_exact(8);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (m, &z) in lanes.iter_mut().zip(chunk) {
            // NaN fails the comparison.
            *m = if z > *m { z } else { *m };
        }
    }
    rest.iter()
        .chain(&lanes)
        .fold(0.0, |m, &z| if z > m { z } else { m })
}

/// When a depth change between neighbouring valid pixels is an edge: beyond `factor × z` per
/// pixel of gap and beyond `noise_per_m2 × z²`.
#[derive(Debug, Clone, Copy)]
struct EdgeTest {
    factor: f32,
    noise_per_m2: f32,
}

fn reset<T: Copy>(buffer: &mut Vec<T>, len: usize, value: T) {
    buffer.clear();
    buffer.resize(len, value);
}

/// A window sum per pixel of a run, as the difference `hi[i] − lo[i]` of wrapped integral
/// values (exact: see the module docs).
#[derive(Debug, Clone, Copy)]
struct Shifted<'a> {
    hi: &'a [i32],
    lo: &'a [i32],
}

impl Shifted<'_> {
    #[inline(always)]
    fn at<const PART: u8>(&self, i: usize) -> f32 {
        part::<PART>(self.hi[i].wrapping_sub(self.lo[i])) as f32
    }

    /// The first `n` pixels.
    fn cut(self, n: usize) -> Self {
        Shifted {
            hi: &self.hi[..n],
            lo: &self.lo[..n],
        }
    }
}

/// The centre points of a run of pixels.
#[derive(Debug, Clone, Copy)]
struct Centre<'a> {
    x: &'a [f32],
    y: &'a [f32],
    z: &'a [f32],
}

/// Half-window sums of a run of pixels: per channel `[left, right, up, down]`.
#[derive(Debug, Clone, Copy)]
struct WindowSums<'a> {
    x: [Shifted<'a>; 4],
    y: [Shifted<'a>; 4],
    z: [Shifted<'a>; 4],
    /// The packed counts.
    n: [Shifted<'a>; 4],
    /// The packed counts of the whole window.
    full: Shifted<'a>,
}

#[inline(always)]
fn row_kernel(sums: &WindowSums<'_>, centre: &Centre<'_>, min_valid: f32, out: [&mut [f32]; 3]) {
    let [nx, ny, nz] = out;
    let n = nx.len();
    // Equal lengths let the compiler drop the bounds checks and vectorise the loop.
    let (ny, nz) = (&mut ny[..n], &mut nz[..n]);
    let (px, py, pz) = (&centre.x[..n], &centre.y[..n], &centre.z[..n]);
    let (sx, sy, sz, sn) = (
        cut(sums.x, n),
        cut(sums.y, n),
        cut(sums.z, n),
        cut(sums.n, n),
    );
    let full = sums.full.cut(n);
    // Blocks of `LANES` pixels in fixed-size arrays, which the compiler keeps in SIMD registers.
    // A run that is not a whole number of blocks ends with a block overlapping the one before
    // (its pixels are computed twice, to the same values); a run shorter than a block goes one
    // by one.
    let starts = (0..n / LANES).map(|b| b * LANES);
    let last = (n % LANES != 0 && n > LANES).then(|| n - LANES);
    for at in starts.chain(last) {
        let (hx, hy, hz, hn) = (
            block_quad::<WHOLE>(&sx, at),
            block_quad::<WHOLE>(&sy, at),
            block_quad::<WHOLE>(&sz, at),
            block_quad::<VALID_COUNT>(&sn, at),
        );
        let (cx, cy, cz) = (block_load(px, at), block_load(py, at), block_load(pz, at));
        let (fv, fe) = (
            block_sum::<VALID_COUNT>(&full, at),
            block_sum::<EDGE_COUNT>(&full, at),
        );
        let mut out = [[0.0f32; LANES]; 3];
        for l in 0..LANES {
            let halves = [
                [hx[0][l], hx[1][l], hx[2][l], hx[3][l]],
                [hy[0][l], hy[1][l], hy[2][l], hy[3][l]],
                [hz[0][l], hz[1][l], hz[2][l], hz[3][l]],
                [hn[0][l], hn[1][l], hn[2][l], hn[3][l]],
            ];
            let ok = fe[l] == 0.0 && fv[l] >= min_valid;
            let v = normal_kernel(halves, [cx[l], cy[l], cz[l]], ok);
            out[0][l] = v[0];
            out[1][l] = v[1];
            out[2][l] = v[2];
        }
        nx[at..at + LANES].copy_from_slice(&out[0]);
        ny[at..at + LANES].copy_from_slice(&out[1]);
        nz[at..at + LANES].copy_from_slice(&out[2]);
    }
    let one_by_one = if n < LANES { n } else { 0 };
    for i in 0..one_by_one {
        let quad = |a: [Shifted<'_>; 4]| {
            [
                a[0].at::<WHOLE>(i),
                a[1].at::<WHOLE>(i),
                a[2].at::<WHOLE>(i),
                a[3].at::<WHOLE>(i),
            ]
        };
        let counts = |a: [Shifted<'_>; 4]| {
            [
                a[0].at::<VALID_COUNT>(i),
                a[1].at::<VALID_COUNT>(i),
                a[2].at::<VALID_COUNT>(i),
                a[3].at::<VALID_COUNT>(i),
            ]
        };
        let halves = [quad(sx), quad(sy), quad(sz), counts(sn)];
        let ok = full.at::<EDGE_COUNT>(i) == 0.0 && full.at::<VALID_COUNT>(i) >= min_valid;
        let v = normal_kernel(halves, [px[i], py[i], pz[i]], ok);
        nx[i] = v[0];
        ny[i] = v[1];
        nz[i] = v[2];
    }
}

/// Pixels per block of the vectorised kernel.
const LANES: usize = 8;

/// `LANES` values of `s` from `at`, as a fixed-size array (kept in SIMD registers; a helper
/// function rather than a closure so that it is always inlined).
#[inline(always)]
fn block_load(s: &[f32], at: usize) -> [f32; LANES] {
    let mut a = [0.0; LANES];
    a.copy_from_slice(&s[at..at + LANES]);
    a
}

/// The window sums of `LANES` pixels from `at`.
#[inline(always)]
fn block_sum<const PART: u8>(s: &Shifted<'_>, at: usize) -> [f32; LANES] {
    let (hi, lo) = (&s.hi[at..at + LANES], &s.lo[at..at + LANES]);
    let mut a = [0.0; LANES];
    for l in 0..LANES {
        a[l] = part::<PART>(hi[l].wrapping_sub(lo[l])) as f32;
    }
    a
}

/// The four half-window sums of `LANES` pixels from `at`.
#[inline(always)]
fn block_quad<const PART: u8>(q: &[Shifted<'_>; 4], at: usize) -> [[f32; LANES]; 4] {
    [
        block_sum::<PART>(&q[0], at),
        block_sum::<PART>(&q[1], at),
        block_sum::<PART>(&q[2], at),
        block_sum::<PART>(&q[3], at),
    ]
}

/// The first `n` pixels of each of four sums.
fn cut(a: [Shifted<'_>; 4], n: usize) -> [Shifted<'_>; 4] {
    a.map(|s| s.cut(n))
}

/// The unit normal of one pixel from its half-window sums `[channel][left, right, up, down]`
/// (channels x, y, z, count), oriented towards the camera at the origin; NaN when `ok` is
/// false, the centre is a hole, a half window is empty or the tangents are parallel.
///
/// The tangents are the differences of the half-window means, each scaled by the product of
/// the two counts (`right·n_left − left·n_right`): same direction, no division. Branch-free,
/// so the loop over a row vectorises.
#[inline(always)]
fn normal_kernel(h: [[f32; 4]; 4], point: [f32; 3], ok: bool) -> [f32; 3] {
    let [cl, cr, cu, cd] = h[3];
    let th = [0, 1, 2].map(|k| h[k][1] * cl - h[k][0] * cr);
    let tv = [0, 1, 2].map(|k| h[k][3] * cu - h[k][2] * cd);
    let n = [
        th[1] * tv[2] - th[2] * tv[1],
        th[2] * tv[0] - th[0] * tv[2],
        th[0] * tv[1] - th[1] * tv[0],
    ];
    let norm_sq = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    let facing = n[0] * point[0] + n[1] * point[1] + n[2] * point[2];
    let inv = 1.0 / norm_sq.sqrt();
    let scale = if facing > 0.0 { -inv } else { inv };
    // `point[2] >= 0.0` is false for a hole (NaN).
    let keep =
        ok && point[2] >= 0.0 && cl > 0.0 && cr > 0.0 && cu > 0.0 && cd > 0.0 && norm_sq > 1e-30;
    let scale = if keep { scale } else { f32::NAN };
    [n[0] * scale, n[1] * scale, n[2] * scale]
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use crate::cloud::DepthRange;
    use interfaces::Intrinsics;

    /// A window sum of the packed channel is a difference of two wrapped integral values; its
    /// fields decode exactly for the largest window full of valid pixels and edges, and for
    /// none, wherever the integral values wrap.
    #[test]
    fn packed_counts_decode_exactly_from_wrapped_integral_values() {
        let side = (2 * MAX_RADIUS + 1) as i32;
        for (valid, edges) in [(side * side, side * side), (side * side, 0), (0, 0), (7, 3)] {
            let window = valid * ONE_VALID + edges * ONE_EDGE;
            for lo in [0, 1, i32::MAX - 5, i32::MAX, i32::MIN, -1, -123_456_789] {
                let hi = lo.wrapping_add(window);
                let sum = hi.wrapping_sub(lo);
                assert_eq!(part::<VALID_COUNT>(sum), valid, "{lo}");
                assert_eq!(part::<EDGE_COUNT>(sum), edges, "{lo}");
                assert_eq!(part::<WHOLE>(sum), window, "{lo}");
            }
        }
    }

    /// The padded integral rows give every pixel, the image's border ones too, the normal of
    /// its window clamped to the image: compared, bit for bit, with the window sums taken
    /// pixel by pixel and the edge marks found by walking each row and column back to the last
    /// valid pixel, for every radius, images narrower than a window and one-row images, on a
    /// gently sloped surface with depth steps and holes (runs of them too), with and without
    /// the noise's floor under the edge threshold.
    #[test]
    fn every_pixel_gets_the_normal_of_its_window_clamped_to_the_image() {
        let mut state = 12345u32;
        let mut draw = move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            state >> 28
        };
        let (mut with_normal, mut without) = (0, 0);
        for (width, height) in [(1, 1), (3, 2), (7, 5), (17, 9), (40, 12), (5, 40)] {
            let n = width * height;
            let (mut x, mut y, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let mut hole_run = 0;
            for i in 0..n {
                let (r, c) = ((i / width) as f32, (i % width) as f32);
                // A step of 10 cm across blocks of the image, a gentle slope elsewhere.
                let step = if (i % width / 12 + i / width / 10) % 3 == 0 {
                    0.1
                } else {
                    0.0
                };
                let depth = 1.0 + 0.001 * c + 0.002 * r + step;
                // Single holes and runs of up to four.
                if hole_run == 0 && draw() == 0 {
                    hole_run = 1 + draw() as usize % 4;
                }
                let hole = hole_run > 0;
                hole_run = hole_run.saturating_sub(1);
                (x[i], y[i], z[i]) = if hole {
                    (f32::NAN, f32::NAN, f32::NAN)
                } else {
                    ((c - 10.0) * 0.004 * depth, (r - 6.0) * 0.004 * depth, depth)
                };
            }
            let cloud = OrganizedCloud::from_xyz(width, height, x, y, z).unwrap();
            // The steps are edges where they are nearer than about 1.08 m with the noisy
            // sensor (see `EDGE_TEST_NOISES`).
            for noise in EDGE_TEST_NOISES {
                let edges = checked_edges(&cloud, noise);
                for radius in 1..=MAX_RADIUS {
                    let params = NormalParams {
                        radius_px: radius,
                        noise,
                        ..NormalParams::for_width(width)
                    };
                    let mut normals = Normals::default();
                    IntegralNormals::new().estimate(&cloud, &params, &mut normals);
                    let side = (2 * radius + 1) as f32;
                    let min_valid = (params.min_valid_fraction * side * side).ceil().max(3.0);
                    let to_units = 1.0 / UNIT_M;
                    // [x, y, z, count, edges] summed over rows `rows` and columns `cols`.
                    let sum = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| {
                        let mut s = [0i32; 5];
                        for r in rows {
                            for c in cols.clone() {
                                let Some(p) = cloud.point(r * width + c) else {
                                    continue;
                                };
                                for k in 0..3 {
                                    s[k] = s[k].wrapping_add(to_fixed(p[k] * to_units));
                                }
                                s[3] += 1;
                                s[4] += i32::from(edges[r * width + c]);
                            }
                        }
                        s
                    };
                    for r in 0..height {
                        for c in 0..width {
                            let (top, bottom) =
                                (r.saturating_sub(radius), (r + radius + 1).min(height));
                            let (l, rr) = (c.saturating_sub(radius), (c + radius + 1).min(width));
                            let quads = [
                                sum(top..bottom, l..c),
                                sum(top..bottom, c + 1..rr),
                                sum(top..r, l..rr),
                                sum(r + 1..bottom, l..rr),
                            ];
                            let halves = [0, 1, 2, 3].map(|ch| quads.map(|q| q[ch] as f32));
                            let full = sum(top..bottom, l..rr);
                            let ok = full[3] as f32 >= min_valid && full[4] == 0;
                            let i = r * width + c;
                            let centre = [cloud.x()[i], cloud.y()[i], cloud.z()[i]];
                            let want = normal_kernel(halves, centre, ok);
                            let got = [normals.nx()[i], normals.ny()[i], normals.nz()[i]];
                            with_normal += usize::from(!got[0].is_nan());
                            without +=
                                usize::from(got[0].is_nan() && !centre[2].is_nan() && full[4] > 0);
                            assert_eq!(
                                got.map(f32::to_bits),
                                want.map(f32::to_bits),
                                "{width}x{height}, radius {radius}, noise {noise:?}, pixel \
                                 ({r}, {c}): {got:?} {want:?}"
                            );
                        }
                    }
                }
            }
        }
        // Neither case is rare: most small windows hold a normal, many hold an edge.
        assert!(with_normal > 2500, "{with_normal} pixels with a normal");
        assert!(without > 10_000, "{without} pixels without one for an edge");
    }

    /// On random depths with many holes, where whether a jump is an edge depends on the gap
    /// back to the last valid pixel, the estimator's edge marks are those of the definition,
    /// with and without the noise's floor.
    #[test]
    fn edge_marks_look_back_across_holes_to_the_last_valid_pixel() {
        let mut state = 99u32;
        let mut draw = move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            state >> 8
        };
        let (width, height) = (67, 23);
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..width * height {
            // A third of the pixels holes; depths 1–1.3 m, jumps of up to 30 cm against a
            // threshold of about 4 cm per pixel of gap: whether one is an edge depends on the gap.
            let hole = draw() % 3 == 0;
            let depth = 1.0 + 0.3 * (draw() % 1000) as f32 / 1000.0;
            let (r, c) = ((i / width) as f32, (i % width) as f32);
            x.push(if hole {
                f32::NAN
            } else {
                (c - 33.0) * 0.004 * depth
            });
            y.push((r - 11.0) * 0.004 * depth);
            z.push(depth);
        }
        let cloud = OrganizedCloud::from_xyz(width, height, x, y, z).unwrap();
        let mut across_holes = [0usize; 2];
        for noise in EDGE_TEST_NOISES {
            let edges = checked_edges(&cloud, noise);
            // Valid pixels after a hole, with and without a mark.
            for i in (1..width * height).filter(|&i| i % width > 0) {
                if !cloud.z()[i].is_nan() && cloud.z()[i - 1].is_nan() {
                    across_holes[usize::from(edges[i])] += 1;
                }
            }
        }
        // Both outcomes many times over.
        assert!(across_holes.iter().all(|&n| n > 50), "{across_holes:?}");
    }

    /// The noises the edge-mark tests run with: none, and one whose floor (5√2 σ, σ = k z²:
    /// 8.5 cm at 1 m) lies above the depth-change threshold (10 × 4 mm per metre of depth and
    /// pixel of gap where the intrinsics fit, as on all but the smallest test images).
    const EDGE_TEST_NOISES: [Option<DepthNoise>; 2] = [
        None,
        Some(DepthNoise {
            sigma_per_m2: 12e-3,
        }),
    ];

    /// The edge marks of `cloud` with `noise` by their definition, asserted equal to the
    /// estimator's.
    fn checked_edges(cloud: &OrganizedCloud, noise: Option<DepthNoise>) -> Vec<bool> {
        let params = NormalParams {
            noise,
            ..NormalParams::for_width(cloud.width())
        };
        let edges = direct_edges(cloud, &params);
        assert_eq!(
            estimated_edges(cloud, &params),
            edges,
            "{}x{}, noise {noise:?}: edge marks",
            cloud.width(),
            cloud.height()
        );
        edges
    }

    /// The edge marks the estimator packs into the count channel, row by row.
    fn estimated_edges(cloud: &OrganizedCloud, params: &NormalParams) -> Vec<bool> {
        let mut est = IntegralNormals::new();
        let (edge, noise_floor) = est.begin(cloud, params, params.radius_px.clamp(1, MAX_RADIUS));
        let mut marks = Vec::new();
        for row in 0..cloud.height() {
            if noise_floor {
                est.build_row::<true>(cloud, row, edge);
            } else {
                est.build_row::<false>(cloud, row, edge);
            }
            let counts = &est.quantised[COUNTS][..cloud.width()];
            marks.extend(counts.iter().map(|&q| part::<EDGE_COUNT>(q) != 0));
        }
        marks
    }

    /// The edge marks of the module docs, pixel by pixel: a usable pixel whose depth differs
    /// from the last valid pixel to its left or above by more than the threshold times the
    /// gap (and than the noise's floor).
    fn direct_edges(cloud: &OrganizedCloud, params: &NormalParams) -> Vec<bool> {
        let (width, height) = (cloud.width(), cloud.height());
        let factor = params.max_depth_change_factor * cloud.pixel_angle_rad();
        let floor_per_m2 = params.noise.map_or(0.0, |n| {
            EDGE_NOISE_SIGMAS * std::f32::consts::SQRT_2 * n.sigma_per_m2
        });
        let z = |r: usize, c: usize| cloud.z()[r * width + c];
        let jumps = |here: f32, last: f32, gap: usize| {
            let threshold = (factor * here * gap as f32).max(floor_per_m2 * here * here);
            (here - last).abs() > threshold
        };
        let mut edges = vec![false; width * height];
        for r in 0..height {
            for c in 0..width {
                let here = z(r, c);
                if here.is_nan() {
                    continue;
                }
                let left = (0..c).rev().find(|&k| !z(r, k).is_nan());
                let up = (0..r).rev().find(|&k| !z(k, c).is_nan());
                edges[r * width + c] = left.is_some_and(|k| jumps(here, z(r, k), c - k))
                    || up.is_some_and(|k| jumps(here, z(k, c), r - k));
            }
        }
        edges
    }

    #[test]
    fn farthest_ignores_holes_and_reads_the_remainder() {
        let mut zs = vec![f32::NAN; 19];
        zs[3] = 1.5;
        assert_eq!(farthest(&zs), 1.5);
        zs[18] = 2.5;
        assert_eq!(farthest(&zs), 2.5);
        assert_eq!(farthest(&[]), 0.0);
    }

    /// A plane as noisy as a RealSense-class camera (σ 6 mm at 1 m): with the Kinect's
    /// depth-change threshold alone nearly every window holds an edge and gets no normal; with
    /// the noise measured on the image, nearly every pixel gets one.
    #[test]
    fn a_noisy_sensor_gets_normals_when_the_edge_test_knows_its_noise() {
        let cloud = crate::depth_noise::tests::noisy_plane((640, 480), false, 6e-3, 0.0);
        let with = |noise: Option<DepthNoise>| {
            let params = NormalParams {
                noise,
                ..NormalParams::for_width(640)
            };
            let mut out = Normals::default();
            IntegralNormals::new().estimate(&cloud, &params, &mut out);
            out.nx().iter().filter(|v| v.is_finite()).count() as f64 / cloud.len() as f64
        };
        let blind = with(None);
        let knowing = with(DepthNoise::from_image(&cloud));
        assert!(blind < 0.2, "{blind}");
        assert!(knowing > 0.7, "{knowing}");
    }

    fn plane_cloud(
        width: usize,
        height: usize,
        depth: impl Fn(usize, usize) -> f64,
    ) -> OrganizedCloud {
        let intr = Intrinsics::kinect(width as u32, height as u32);
        let d: Vec<u16> = (0..width * height)
            .map(|i| depth(i / width, i % width).round() as u16)
            .collect();
        OrganizedCloud::from_depth(width, height, &d, 1000.0, &intr, DepthRange::default()).unwrap()
    }

    fn estimate(cloud: &OrganizedCloud, radius: usize) -> Normals {
        let mut out = Normals::default();
        let params = NormalParams {
            radius_px: radius,
            ..NormalParams::for_width(cloud.width())
        };
        IntegralNormals::new().estimate(cloud, &params, &mut out);
        out
    }

    /// Depth (mm) of the plane `n · p = d` along the ray of pixel (row, col).
    fn plane_depth(n: [f64; 3], d: f64, intr: &Intrinsics, row: usize, col: usize) -> f64 {
        let ray = [
            (col as f64 - intr.cx) / intr.fx,
            (row as f64 - intr.cy) / intr.fy,
            1.0,
        ];
        1000.0 * d / (n[0] * ray[0] + n[1] * ray[1] + n[2] * ray[2])
    }

    #[test]
    fn fronto_parallel_plane_faces_the_camera() {
        let cloud = plane_cloud(64, 48, |_, _| 1500.0);
        let normals = estimate(&cloud, 3);
        let n = normals.get(24 * 64 + 32).unwrap();
        assert!((n[2] + 1.0).abs() < 1e-6, "{n:?}");
        // Border pixels whose half windows are empty get none.
        assert!(normals.get(24 * 64).is_none());
    }

    #[test]
    fn tilted_plane_normal_is_recovered_at_every_radius() {
        let intr = Intrinsics::kinect(80, 60);
        let true_n = {
            let v = [0.0f64, -0.8, -0.6];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / l, v[1] / l, v[2] / l]
        };
        // Plane through (0, 0, 1.2) with that normal: n · p = n_z · 1.2.
        let d = true_n[2] * 1.2;
        let cloud = plane_cloud(80, 60, |r, c| plane_depth(true_n, d, &intr, r, c));
        for radius in [1, 2, 4, 7] {
            let normals = estimate(&cloud, radius);
            let n = normals.get(30 * 80 + 40).unwrap();
            let dot: f64 = (0..3).map(|k| f64::from(n[k]) * true_n[k]).sum();
            // Millimetre quantisation tilts small windows more.
            let tol = if radius == 1 { 0.985 } else { 0.998 };
            assert!(dot > tol, "radius {radius}: {n:?} · {true_n:?} = {dot}");
        }
    }

    #[test]
    fn depth_discontinuity_and_holes_give_no_normal() {
        // Left part at 1 m, right part at 1.5 m, a band of holes between.
        let cloud = plane_cloud(320, 40, |_, c| match c {
            0..=149 => 1000.0,
            150..=151 => 0.0,
            _ => 1500.0,
        });
        let normals = estimate(&cloud, 3);
        let row = 20 * 320;
        // Windows reaching across the hole band to the other side have no normal.
        for c in 149..=152 {
            assert!(normals.get(row + c).is_none(), "col {c}");
        }
        assert!(normals.get(row + 145).is_some());
        assert!(normals.get(row + 160).is_some());
        // Without the band, the jump alone is caught too.
        let step = plane_cloud(320, 40, |_, c| if c < 150 { 1000.0 } else { 1500.0 });
        let normals = estimate(&step, 3);
        for c in 147..=152 {
            assert!(normals.get(row + c).is_none(), "col {c}");
        }
        assert!(normals.get(row + 140).is_some() && normals.get(row + 160).is_some());
    }

    #[test]
    fn too_few_valid_pixels_give_no_normal() {
        // Only every third pixel valid: 1/9 of the window, below the 0.3 minimum.
        let cloud = plane_cloud(40, 40, |r, c| {
            if r % 3 == 0 && c % 3 == 0 {
                1000.0
            } else {
                0.0
            }
        });
        let normals = estimate(&cloud, 3);
        assert_eq!(normals.count(), 0);
    }

    #[test]
    fn small_and_large_radius_agree_on_a_plane() {
        let cloud = plane_cloud(160, 120, |r, _| 900.0 + r as f64 * 2.0);
        let a = estimate(&cloud, 2);
        let b = estimate(&cloud, 12);
        let (na, nb) = (a.get(60 * 160 + 80).unwrap(), b.get(60 * 160 + 80).unwrap());
        let dot: f32 = (0..3).map(|k| na[k] * nb[k]).sum();
        assert!(dot > 0.999, "{na:?} {nb:?}");
    }
}
