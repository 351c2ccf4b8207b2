//! Euclidean clustering: the connected components of the graph that links every two points at
//! most `tolerance_m` apart — textbook single-linkage clustering cut at the tolerance — computed
//! with a voxel hash instead of `O(n²)` pair tests or a kd-tree.
//!
//! Space is cut into cubic cells of side `s` just under `tolerance / √3`, so that any two
//! points in one cell are closer than the tolerance: a cell's points are connected from the
//! start, and the union-find runs over cells, not points. Two points at most the tolerance apart
//! lie in cells whose indices differ by at most 2 along each axis (`tolerance / s < 2`), so each
//! cell is compared with the 62 cells ahead of it in its 5×5×5 neighbourhood. A pair of cells
//! is skipped when the union-find already joins them or when their bounding boxes are farther
//! apart than the tolerance; otherwise their points are compared until one pair is close enough.
//! Face, edge and corner neighbours are visited in a first sweep, the outer shell in a second, by
//! which time most cells of one object are already joined. The cost is linear in the number of
//! points for the bounded density of a depth image.
//!
//! The cells are found in a dense grid over the points' bounding box when that box holds at most
//! about a million cells beyond a few per point (the points above a table: one array load per
//! neighbour, and only the touched cells are reset afterwards), else in an open-addressing hash
//! of packed cell keys. Both give the same cells, numbered in order of first appearance.
//!
//! The tolerance is the gap that separates two objects. The seed paper warns that it must be
//! chosen with care: too small, and an object whose surface is broken by its own occlusion
//! shadow or by missing depth (the rim of a mug, a thin handle) falls apart into several
//! clusters; too large, and objects standing close together merge into one.

/// Why points could not be clustered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ClusterError {
    /// The tolerance is not a positive finite distance.
    #[error("cluster tolerance {0} m is not usable; give a positive distance such as 0.02")]
    Tolerance(f32),
    /// The points span more cells than the voxel hash can index.
    #[error(
        "the points span {span_m:.1} m, more than {max_cells} cells of {cell_m} m along one axis"
    )]
    Extent {
        /// Largest extent along one axis, metres.
        span_m: f32,
        /// Cell size, metres.
        cell_m: f32,
        /// Cells the key can index per axis.
        max_cells: u32,
    },
    /// The coordinate slices differ in length or hold a non-finite value.
    #[error("coordinates must be finite and x, y, z of equal length ({x}, {y}, {z} given)")]
    Points {
        /// Length of x.
        x: usize,
        /// Length of y.
        y: usize,
        /// Length of z.
        z: usize,
    },
}

/// True when `a` and `b` are at most `sqrt(tolerance_sq)` apart; the one distance test both the
/// clustering and its brute-force reference use.
#[inline]
pub(crate) fn within(a: [f32; 3], b: [f32; 3], tolerance_sq: f32) -> bool {
    let (dx, dy, dz) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    dx * dx + dy * dy + dz * dz <= tolerance_sq
}

/// Bits per axis of a cell key.
const AXIS_BITS: u32 = 21;
const EMPTY: u64 = u64::MAX;
const NO_CELL: u32 = u32::MAX;
/// Most components `mark_isolated_components` compares (beyond, every cell takes the outer sweep).
const MAX_COMPARED_COMPONENTS: usize = 4096;
/// Most cells of the dense grid beyond the few per point that are always allowed (4 MiB).
const DENSE_CELLS: usize = 1 << 20;

/// Euclidean clustering with reusable buffers.
#[derive(Debug, Default)]
pub struct EuclideanClusterer {
    cell_of_point: Vec<u32>,
    keys: Vec<u64>,
    table_keys: Vec<u64>,
    table_cells: Vec<u32>,
    /// Dense grid of cell ids (`NO_CELL` where empty) when the points' box holds few enough
    /// cells; all `NO_CELL` between calls.
    grid: Vec<u32>,
    /// Grid sides along y and z when the dense grid is in use (keys are then linear indices).
    dense: Option<(u64, u64)>,
    compact: Vec<u32>,
    /// Tests: always use the hash.
    #[cfg(test)]
    force_hash: bool,
    cell_start: Vec<u32>,
    order: Vec<u32>,
    sx: Vec<f32>,
    sy: Vec<f32>,
    sz: Vec<f32>,
    boxes: Vec<[f32; 6]>,
    /// Per cell: its component is isolated after the first sweep (see `link_cells`).
    isolated: Vec<bool>,
    /// The lowest corner of the cells and the inverse of their side.
    grid_origin: ([f32; 3], f32),
    parent: Vec<u32>,
    labels: Vec<u32>,
    components: usize,
}

impl EuclideanClusterer {
    /// A new clusterer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Clusters the points `(x[i], y[i], z[i])` (metres) at `tolerance_m` and returns one label per
    /// point: components are numbered 0, 1, … in the order of their first point.
    pub fn cluster(
        &mut self,
        x: &[f32],
        y: &[f32],
        z: &[f32],
        tolerance_m: f32,
    ) -> Result<&[u32], ClusterError> {
        cluster_dispatched(self, x, y, z, tolerance_m)?;
        Ok(&self.labels)
    }

    /// The labels of the last call.
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    #[inline(always)]
    fn run(
        &mut self,
        x: &[f32],
        y: &[f32],
        z: &[f32],
        tolerance_m: f32,
    ) -> Result<(), ClusterError> {
        if !(tolerance_m.is_finite() && tolerance_m > 0.0) {
            return Err(ClusterError::Tolerance(tolerance_m));
        }
        let n = x.len();
        let finite = |v: &[f32]| v.iter().fold(true, |ok, v| ok & v.is_finite());
        if y.len() != n || z.len() != n || !(finite(x) & finite(y) & finite(z)) {
            return Err(ClusterError::Points {
                x: x.len(),
                y: y.len(),
                z: z.len(),
            });
        }
        self.labels.clear();
        self.components = 0;
        if n == 0 {
            return Ok(());
        }
        let cell_m = tolerance_m / 3f32.sqrt() * (1.0 - 1e-4);
        self.assign_cells(x, y, z, cell_m)?;
        self.sort_points_by_cell(x, y, z);
        self.link_cells(tolerance_m * tolerance_m);
        self.clear_grid();
        self.label_points();
        Ok(())
    }

    /// Number of components of the last call.
    pub fn component_count(&self) -> usize {
        self.components
    }

    /// Computes each point's cell key and gives every distinct cell an id, in order of first
    /// appearance (open addressing over the keys).
    fn assign_cells(
        &mut self,
        x: &[f32],
        y: &[f32],
        z: &[f32],
        cell_m: f32,
    ) -> Result<(), ClusterError> {
        let n = x.len();
        let ((x0, x1), (y0, y1), (z0, z1)) = (bounds(x), bounds(y), bounds(z));
        let origin = [x0, y0, z0];
        let span_m = (x1 - x0).max(y1 - y0).max(z1 - z0);
        let max_cells = (1u32 << AXIS_BITS) - 8;
        if span_m / cell_m >= max_cells as f32 {
            return Err(ClusterError::Extent {
                span_m,
                cell_m,
                max_cells,
            });
        }
        let inv = 1.0 / cell_m;
        self.grid_origin = (origin, inv);
        // Indices start at 2 so that neighbour offsets of −2 stay non-negative. They are below
        // 2²¹ (checked above), so the conversion through `i32` (one instruction, where `u32`
        // takes several) is exact.
        let index = |v: f32, o: f32| (((v - o) * inv) as i32).max(0) as u64 + 2;
        // Sides of a grid with two empty cells beyond the last index along each axis.
        let sides = [index(x1, x0) + 3, index(y1, y0) + 3, index(z1, z0) + 3];
        let cells_in_box = sides[0].saturating_mul(sides[1]).saturating_mul(sides[2]);
        self.keys.clear();
        self.cell_of_point.clear();
        let mut cells = 0u32;
        #[cfg(test)]
        let cells_in_box = if self.force_hash {
            u64::MAX
        } else {
            cells_in_box
        };
        if cells_in_box <= (DENSE_CELLS + 8 * n) as u64 {
            // Dense grid: the key is the linear index of the cell.
            let (sy, sz) = (sides[1], sides[2]);
            self.dense = Some((sy, sz));
            if self.grid.len() < cells_in_box as usize {
                self.grid.resize(cells_in_box as usize, NO_CELL);
            }
            self.keys.extend((0..n).map(|i| {
                (index(x[i], origin[0]) * sy + index(y[i], origin[1])) * sz + index(z[i], origin[2])
            }));
            // Neighbouring pixels mostly share a cell: a run of equal keys looks up the grid once.
            let mut last = (u64::MAX, 0u32);
            for &key in &self.keys {
                if key != last.0 {
                    let slot = &mut self.grid[key as usize];
                    if *slot == NO_CELL {
                        *slot = cells;
                        cells += 1;
                    }
                    last = (key, *slot);
                }
                self.cell_of_point.push(last.1);
            }
        } else {
            self.dense = None;
            self.keys.extend((0..n).map(|i| {
                (index(x[i], origin[0]) << (2 * AXIS_BITS))
                    | (index(y[i], origin[1]) << AXIS_BITS)
                    | index(z[i], origin[2])
            }));
            let capacity = (2 * n).next_power_of_two().max(16);
            self.table_keys.clear();
            self.table_keys.resize(capacity, EMPTY);
            self.table_cells.clear();
            self.table_cells.resize(capacity, 0);
            for i in 0..n {
                let key = self.keys[i];
                let slot = self.probe(key);
                if self.table_keys[slot] == EMPTY {
                    self.table_keys[slot] = key;
                    self.table_cells[slot] = cells;
                    cells += 1;
                }
                self.cell_of_point.push(self.table_cells[slot]);
            }
        }
        self.parent.clear();
        self.parent.extend(0..cells);
        Ok(())
    }

    /// Empties the cells of the last call from the dense grid (keeps it all `NO_CELL`).
    fn clear_grid(&mut self) {
        if self.dense.is_some() {
            // The first point of each cell holds its key.
            for c in 0..self.parent.len() {
                let first = self.order[self.cell_start[c] as usize] as usize;
                self.grid[self.keys[first] as usize] = NO_CELL;
            }
        }
    }

    /// The slot holding `key`, or the empty slot where it would go.
    #[inline]
    fn probe(&self, key: u64) -> usize {
        let mask = self.table_keys.len() - 1;
        let bits = self.table_keys.len().trailing_zeros();
        let mut slot = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - bits)) as usize;
        loop {
            let k = self.table_keys[slot];
            if k == key || k == EMPTY {
                return slot;
            }
            slot = (slot + 1) & mask;
        }
    }

    /// The cell at `offset` cells from the cell whose hash key is `key`, if it holds points.
    fn neighbour(&self, key: u64, (dx, dy, dz): Offset) -> Option<u32> {
        let key = offset_key(key, dx, dy, dz);
        let slot = self.probe(key);
        (self.table_keys[slot] == key).then(|| self.table_cells[slot])
    }

    /// Counting sort of the points by cell: cell `c` owns `order[cell_start[c]..cell_start[c+1]]`,
    /// with its coordinates copied alongside and its bounding box.
    fn sort_points_by_cell(&mut self, x: &[f32], y: &[f32], z: &[f32]) {
        let cells = self.parent.len();
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for &c in &self.cell_of_point {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        let n = x.len();
        self.order.clear();
        self.order.resize(n, 0);
        for v in [&mut self.sx, &mut self.sy, &mut self.sz] {
            v.clear();
            v.resize(n, 0.0);
        }
        // Fill from the front using a moving cursor per cell (cell_start is restored below).
        for i in 0..n {
            let c = self.cell_of_point[i] as usize;
            let at = self.cell_start[c] as usize;
            self.cell_start[c] += 1;
            self.order[at] = i as u32;
            self.sx[at] = x[i];
            self.sy[at] = y[i];
            self.sz[at] = z[i];
        }
        for c in (1..=cells).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
        // Bounding boxes from each cell's contiguous coordinates.
        self.boxes.clear();
        self.boxes.extend((0..cells).map(|c| {
            let span = self.cell_start[c] as usize..self.cell_start[c + 1] as usize;
            let (lo_x, hi_x) = bounds(&self.sx[span.clone()]);
            let (lo_y, hi_y) = bounds(&self.sy[span.clone()]);
            let (lo_z, hi_z) = bounds(&self.sz[span]);
            [lo_x, lo_y, lo_z, hi_x, hi_y, hi_z]
        }));
    }

    fn find(&mut self, mut c: u32) -> u32 {
        while self.parent[c as usize] != c {
            let grand = self.parent[self.parent[c as usize] as usize];
            self.parent[c as usize] = grand;
            c = grand;
        }
        c
    }

    /// Joins neighbouring cells that hold a pair of points within the tolerance.
    ///
    /// After the first sweep (the 26 nearest cells), a component whose cell box, grown by two
    /// cells, meets no other component's box has no outer neighbour outside itself: its cells
    /// skip the second sweep. That is exact, and for objects standing apart it skips most of
    /// the 49 outer lookups per cell.
    fn link_cells(&mut self, tolerance_sq: f32) {
        let (inner, outer) = forward_offsets();
        self.sweep(&inner, tolerance_sq, false);
        self.mark_isolated_components();
        self.sweep(&outer, tolerance_sq, true);
    }

    /// One sweep over every cell and the given forward offsets; with `skip_isolated`, cells of
    /// the components `mark_isolated_components` found isolated are left out.
    fn sweep(&mut self, offsets: &[Offset], tolerance_sq: f32, skip_isolated: bool) {
        let cells = self.parent.len();
        // In the dense grid an offset is one signed step of the linear index.
        let steps: Vec<i64> = match self.dense {
            Some((sy, sz)) => offsets
                .iter()
                .map(|&(dx, dy, dz)| (dx * sy as i64 + dy) * sz as i64 + dz)
                .collect(),
            None => Vec::new(),
        };
        for a in 0..cells {
            if skip_isolated && self.isolated.get(a).copied().unwrap_or(false) {
                continue;
            }
            let key = self.cell_key(a);
            let mut ra = self.find(a as u32);
            for (k, &offset) in offsets.iter().enumerate() {
                let b = match steps.get(k) {
                    // Two empty cells pad every side: the index stays inside the grid.
                    Some(&step) => match self.grid[(key as i64 + step) as usize] {
                        NO_CELL => continue,
                        b => b,
                    },
                    None => match self.neighbour(key, offset) {
                        Some(b) => b,
                        None => continue,
                    },
                };
                let rb = self.find(b);
                if ra == rb || !self.boxes_within(a, b as usize, tolerance_sq) {
                    continue;
                }
                if self.cells_touch(a, b as usize, tolerance_sq) {
                    // The smaller root wins: labels do not depend on visiting order.
                    let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                    self.parent[hi as usize] = lo;
                    ra = lo;
                }
            }
        }
    }

    /// The key of cell `c`: that of its first point.
    fn cell_key(&self, c: usize) -> u64 {
        self.keys[self.order[self.cell_start[c] as usize] as usize]
    }

    /// The cell's indices along x, y and z (those of its first point; any point of a cell
    /// gives them).
    fn cell_index(&self, c: usize) -> [i64; 3] {
        let (origin, inv) = self.grid_origin;
        let first = self.cell_start[c] as usize;
        let index = |v: f32, o: f32| ((v - o) * inv) as i64;
        [
            index(self.sx[first], origin[0]),
            index(self.sy[first], origin[1]),
            index(self.sz[first], origin[2]),
        ]
    }

    /// Marks, per cell, whether its component (as joined so far) is isolated: its box of cell
    /// indices, grown by 2 along each axis, meets no other component's box. Beyond
    /// `MAX_COMPARED_COMPONENTS` components none is marked (speckle noise, where the sweep
    /// gains little).
    fn mark_isolated_components(&mut self) {
        let cells = self.parent.len();
        self.isolated.clear();
        self.isolated.resize(cells, false);
        // Per root: its slot among the components, then each component's box.
        let mut slot = std::mem::take(&mut self.compact);
        slot.clear();
        slot.resize(cells, u32::MAX);
        let mut boxes: Vec<([i64; 3], [i64; 3])> = Vec::new();
        for c in 0..cells {
            let root = self.find(c as u32) as usize;
            let index = self.cell_index(c);
            if slot[root] == u32::MAX {
                if boxes.len() == MAX_COMPARED_COMPONENTS {
                    self.compact = slot;
                    return;
                }
                slot[root] = boxes.len() as u32;
                boxes.push((index, index));
            }
            let (lo, hi) = &mut boxes[slot[root] as usize];
            for a in 0..3 {
                lo[a] = lo[a].min(index[a]);
                hi[a] = hi[a].max(index[a]);
            }
        }
        let near = |p: &([i64; 3], [i64; 3]), q: &([i64; 3], [i64; 3])| {
            (0..3).all(|a| p.0[a] - 2 <= q.1[a] && q.0[a] <= p.1[a] + 2)
        };
        // Sweep along x: boxes in order of their lowest x; a box can only be near the ones
        // that start within two cells of its end.
        let mut by_x: Vec<usize> = (0..boxes.len()).collect();
        by_x.sort_unstable_by_key(|&i| boxes[i].0[0]);
        let mut isolated = vec![true; boxes.len()];
        for (k, &i) in by_x.iter().enumerate() {
            for &j in &by_x[k + 1..] {
                if boxes[j].0[0] > boxes[i].1[0] + 2 {
                    break;
                }
                if near(&boxes[i], &boxes[j]) {
                    isolated[i] = false;
                    isolated[j] = false;
                }
            }
        }
        for c in 0..cells {
            let root = self.find(c as u32) as usize;
            self.isolated[c] = isolated[slot[root] as usize];
        }
        self.compact = slot;
    }

    fn boxes_within(&self, a: usize, b: usize, tolerance_sq: f32) -> bool {
        let (p, q) = (&self.boxes[a], &self.boxes[b]);
        let gap = |k: usize| (p[k] - q[k + 3]).max(q[k] - p[k + 3]).max(0.0);
        let (gx, gy, gz) = (gap(0), gap(1), gap(2));
        gx * gx + gy * gy + gz * gz <= tolerance_sq
    }

    fn cells_touch(&self, a: usize, b: usize, tolerance_sq: f32) -> bool {
        let (a0, a1) = (self.cell_start[a] as usize, self.cell_start[a + 1] as usize);
        let (b0, b1) = (self.cell_start[b] as usize, self.cell_start[b + 1] as usize);
        for i in a0..a1 {
            let p = [self.sx[i], self.sy[i], self.sz[i]];
            for j in b0..b1 {
                if within(p, [self.sx[j], self.sy[j], self.sz[j]], tolerance_sq) {
                    return true;
                }
            }
        }
        false
    }

    /// Labels points by component, numbered in the order of each component's first point.
    fn label_points(&mut self) {
        let cells = self.parent.len();
        let mut compact = std::mem::take(&mut self.compact);
        compact.clear();
        compact.resize(cells, u32::MAX);
        self.labels.clear();
        let mut next = 0u32;
        let mut last = (u32::MAX, 0u32);
        for i in 0..self.cell_of_point.len() {
            let cell = self.cell_of_point[i];
            if cell != last.0 {
                let root = self.find(cell) as usize;
                if compact[root] == u32::MAX {
                    compact[root] = next;
                    next += 1;
                }
                last = (cell, compact[root]);
            }
            self.labels.push(last.1);
        }
        self.compact = compact;
        self.components = next as usize;
    }
}

/// [`EuclideanClusterer::run`], compiled for AVX2 too.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn cluster_dispatched(
    clusterer: &mut EuclideanClusterer,
    x: &[f32],
    y: &[f32],
    z: &[f32],
    tolerance_m: f32,
) -> Result<(), ClusterError> {
    clusterer.run(x, y, z, tolerance_m)
}

/// Smallest and largest value of a non-empty slice of finite values.
fn bounds(v: &[f32]) -> (f32, f32) {
    v.iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

/// Adds a signed offset to each axis of a key (indices are at least 2, so this never wraps).
#[inline]
fn offset_key(key: u64, dx: i64, dy: i64, dz: i64) -> u64 {
    let mask = (1u64 << AXIS_BITS) - 1;
    let axis = |shift: u32, d: i64| (((key >> shift) & mask) as i64 + d) as u64 & mask;
    (axis(2 * AXIS_BITS, dx) << (2 * AXIS_BITS)) | (axis(AXIS_BITS, dy) << AXIS_BITS) | axis(0, dz)
}

/// A cell offset along x, y, z.
type Offset = (i64, i64, i64);

/// Offsets of the cells "ahead" of a cell in its 5×5×5 neighbourhood (each unordered pair of
/// cells is visited once): the 13 within one step, then the 49 of the outer shell.
fn forward_offsets() -> (Vec<Offset>, Vec<Offset>) {
    let (mut inner, mut outer) = (Vec::new(), Vec::new());
    for dx in -2i64..=2 {
        for dy in -2i64..=2 {
            for dz in -2i64..=2 {
                if (dx, dy, dz) <= (0, 0, 0) {
                    continue;
                }
                if dx.abs() <= 1 && dy.abs() <= 1 && dz.abs() <= 1 {
                    inner.push((dx, dy, dz));
                } else {
                    outer.push((dx, dy, dz));
                }
            }
        }
    }
    (inner, outer)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Textbook single linkage: flood fill over all pairs, components in order of first point.
    fn brute_force(x: &[f32], y: &[f32], z: &[f32], tolerance: f32) -> Vec<u32> {
        let n = x.len();
        let t2 = tolerance * tolerance;
        let mut labels = vec![u32::MAX; n];
        let mut next = 0;
        for seed in 0..n {
            if labels[seed] != u32::MAX {
                continue;
            }
            labels[seed] = next;
            let mut stack = vec![seed];
            while let Some(i) = stack.pop() {
                for j in 0..n {
                    if labels[j] == u32::MAX && within([x[i], y[i], z[i]], [x[j], y[j], z[j]], t2) {
                        labels[j] = next;
                        stack.push(j);
                    }
                }
            }
            next += 1;
        }
        labels
    }

    #[test]
    fn forward_offsets_cover_each_pair_once() {
        let (inner, outer) = forward_offsets();
        assert_eq!((inner.len(), outer.len()), (13, 49));
        for &(dx, dy, dz) in inner.iter().chain(&outer) {
            let back = (-dx, -dy, -dz);
            assert!(!inner.contains(&back) && !outer.contains(&back));
        }
    }

    #[test]
    fn equals_brute_force_single_linkage_on_random_sets() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut clusterer = EuclideanClusterer::new();
        // Most sets fit the dense grid; the hash gets every second trial.
        let mut dense_trials = 0;
        for trial in 0..300 {
            clusterer.force_hash = trial % 2 == 1;
            let n = rng.random_range(1..400);
            // Blobs of varying density in a box, so some sets are one component and some many.
            let extent = rng.random_range(0.05f32..1.0);
            let tolerance = rng.random_range(0.005f32..0.08);
            let centres: Vec<[f32; 3]> = (0..rng.random_range(1..8))
                .map(|_| {
                    [
                        rng.random_range(0.0..extent),
                        rng.random_range(0.0..extent),
                        rng.random_range(0.0..extent),
                    ]
                })
                .collect();
            let mut x = Vec::new();
            let mut y = Vec::new();
            let mut z = Vec::new();
            for _ in 0..n {
                let c = centres[rng.random_range(0..centres.len())];
                let spread = extent * 0.1;
                x.push(c[0] + rng.random_range(-spread..=spread) - 3.0);
                y.push(c[1] + rng.random_range(-spread..=spread) + 1.0);
                z.push(c[2] + rng.random_range(-spread..=spread));
            }
            let got = clusterer.cluster(&x, &y, &z, tolerance).unwrap().to_vec();
            dense_trials += usize::from(clusterer.dense.is_some());
            let want = brute_force(&x, &y, &z, tolerance);
            assert_eq!(got, want, "trial {trial}: n {n} tolerance {tolerance}");
            assert_eq!(
                clusterer.component_count(),
                *want.iter().max().unwrap() as usize + 1
            );
        }
        assert!(
            (100..=150).contains(&dense_trials),
            "{dense_trials} dense of 300"
        );
    }

    #[test]
    fn points_exactly_at_the_tolerance_are_linked() {
        let mut clusterer = EuclideanClusterer::new();
        // 0.25 is exact in binary: the distances are exactly the tolerance.
        let x = [0.0, 0.25, 0.5, 1.0];
        let labels = clusterer.cluster(&x, &[0.0; 4], &[0.0; 4], 0.25).unwrap();
        assert_eq!(labels, &[0, 0, 0, 1]);
    }

    #[test]
    fn bad_input_is_an_error() {
        let mut c = EuclideanClusterer::new();
        assert!(matches!(
            c.cluster(&[0.0], &[0.0], &[0.0], 0.0),
            Err(ClusterError::Tolerance(_))
        ));
        assert!(matches!(
            c.cluster(&[0.0, 1.0], &[0.0], &[0.0], 0.1),
            Err(ClusterError::Points { .. })
        ));
        assert!(matches!(
            c.cluster(&[f32::NAN], &[0.0], &[0.0], 0.1),
            Err(ClusterError::Points { .. })
        ));
        assert!(matches!(
            c.cluster(&[0.0, 1e6], &[0.0; 2], &[0.0; 2], 0.01),
            Err(ClusterError::Extent { .. })
        ));
        assert!(c.cluster(&[], &[], &[], 0.1).unwrap().is_empty());
    }
}
