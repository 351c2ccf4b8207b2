//! The organized point cloud: one 3-D point per pixel, in the camera's optical frame.
//!
//! Points are stored as a structure of arrays (`x`, `y`, `z`), row-major, so the hot loops of
//! the later stages run over flat `f32` slices. A pixel without a reading is a *hole*: all three
//! coordinates are NaN. A hole is never a point at the origin.

use interfaces::{DepthFrame, FrameError, Intrinsics};

/// Depths kept when a cloud is built from a depth image; readings outside become holes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthRange {
    /// Nearest depth kept, metres (Kinect-like sensors see nothing below about 0.4 m).
    pub min_m: f32,
    /// Farthest depth kept, metres.
    pub max_m: f32,
}

impl Default for DepthRange {
    fn default() -> Self {
        DepthRange {
            min_m: 0.2,
            max_m: 6.0,
        }
    }
}

/// A cloud that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CloudError {
    /// The depth frame itself is inconsistent (size, intrinsics, pose).
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// A buffer does not hold one value per pixel.
    #[error("`{what}` holds {len} values, but a {width}x{height} cloud needs {expected}")]
    Length {
        /// The buffer.
        what: &'static str,
        /// Values found.
        len: usize,
        /// Image width.
        width: usize,
        /// Image height.
        height: usize,
        /// Values needed.
        expected: usize,
    },
    /// Width or height is zero, or a dimension is too large to index with `u32`.
    #[error("a cloud of {width}x{height} is not usable; both sides must be between 1 and 65535")]
    Dimensions {
        /// Image width.
        width: usize,
        /// Image height.
        height: usize,
    },
    /// The depth scale is zero, negative or not finite.
    #[error(
        "depth scale {0} is not usable; give depth units per metre (1000 for mm, 5000 for TUM)"
    )]
    DepthScale(f64),
    /// The subsampling step is zero.
    #[error("subsampling step must be at least 1")]
    Step,
    /// An unorganized cloud has no point in front of the camera to re-project.
    #[error(
        "none of the {points} points of the unorganized cloud lies in front of the camera (z > 0, \
         camera optical frame: x right, y down, z forward); give the cloud in the camera's frame"
    )]
    NoPointInFront {
        /// Points in the cloud.
        points: usize,
    },
}

/// An organized cloud of `width × height` points in the camera optical frame (x right, y down,
/// z forward), metres, NaN at holes; with optional per-pixel colour and ground-truth labels.
#[derive(Clone, PartialEq)]
pub struct OrganizedCloud {
    width: usize,
    height: usize,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    rgb: Option<Vec<[u8; 3]>>,
    labels: Option<Vec<u32>>,
    intrinsics: Option<Intrinsics>,
}

impl std::fmt::Debug for OrganizedCloud {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OrganizedCloud")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("valid", &self.valid_count())
            .field("rgb", &self.rgb.is_some())
            .field("labels", &self.labels.is_some())
            .finish()
    }
}

fn check_dimensions(width: usize, height: usize) -> Result<usize, CloudError> {
    if width == 0 || height == 0 || width > 65535 || height > 65535 {
        return Err(CloudError::Dimensions { width, height });
    }
    Ok(width * height)
}

fn check_length(
    what: &'static str,
    len: usize,
    width: usize,
    height: usize,
) -> Result<(), CloudError> {
    let expected = width * height;
    if len == expected {
        Ok(())
    } else {
        Err(CloudError::Length {
            what,
            len,
            width,
            height,
            expected,
        })
    }
}

impl OrganizedCloud {
    /// Builds a cloud from coordinate arrays; any pixel with a non-finite coordinate or
    /// `z <= 0` becomes a hole.
    pub fn from_xyz(
        width: usize,
        height: usize,
        mut x: Vec<f32>,
        mut y: Vec<f32>,
        mut z: Vec<f32>,
    ) -> Result<Self, CloudError> {
        check_dimensions(width, height)?;
        check_length("x", x.len(), width, height)?;
        check_length("y", y.len(), width, height)?;
        check_length("z", z.len(), width, height)?;
        for ((px, py), pz) in x.iter_mut().zip(y.iter_mut()).zip(z.iter_mut()) {
            let valid = px.is_finite() && py.is_finite() && pz.is_finite() && *pz > 0.0;
            if !valid {
                *px = f32::NAN;
                *py = f32::NAN;
                *pz = f32::NAN;
            }
        }
        let mut cloud = OrganizedCloud {
            width,
            height,
            x,
            y,
            z,
            rgb: None,
            labels: None,
            intrinsics: None,
        };
        cloud.intrinsics = cloud.fitted_intrinsics();
        Ok(cloud)
    }

    /// Back-projects a depth image through pinhole intrinsics.
    ///
    /// `depth` holds raw sensor units, `units_per_m` of them per metre (1000 for millimetres,
    /// 5000 for the TUM RGB-D convention); 0 and depths outside `range` become holes.
    pub fn from_depth(
        width: usize,
        height: usize,
        depth: &[u16],
        units_per_m: f64,
        intrinsics: &Intrinsics,
        range: DepthRange,
    ) -> Result<Self, CloudError> {
        let n = check_dimensions(width, height)?;
        check_length("depth", depth.len(), width, height)?;
        if !units_per_m.is_finite() || units_per_m <= 0.0 {
            return Err(CloudError::DepthScale(units_per_m));
        }
        intrinsics.validate()?;
        let metres_per_unit = (1.0 / units_per_m) as f32;
        let (inv_fx, inv_fy) = ((1.0 / intrinsics.fx) as f32, (1.0 / intrinsics.fy) as f32);
        let (cx, cy) = (intrinsics.cx as f32, intrinsics.cy as f32);
        let mut x = vec![f32::NAN; n];
        let mut y = vec![f32::NAN; n];
        let mut z = vec![f32::NAN; n];
        for row in 0..height {
            let ray_y = (row as f32 - cy) * inv_fy;
            let start = row * width;
            let depth_row = &depth[start..start + width];
            let (xr, yr, zr) = (
                &mut x[start..start + width],
                &mut y[start..start + width],
                &mut z[start..start + width],
            );
            for (col, &d) in depth_row.iter().enumerate() {
                let depth_m = f32::from(d) * metres_per_unit;
                if d == 0 || depth_m < range.min_m || depth_m > range.max_m {
                    continue;
                }
                xr[col] = (col as f32 - cx) * inv_fx * depth_m;
                yr[col] = ray_y * depth_m;
                zr[col] = depth_m;
            }
        }
        Ok(OrganizedCloud {
            width,
            height,
            x,
            y,
            z,
            rgb: None,
            labels: None,
            intrinsics: Some(*intrinsics),
        })
    }

    /// Builds the cloud of a robot depth frame (millimetres), after validating the frame;
    /// the frame's colour image, when present, becomes the cloud's colour.
    pub fn from_frame(frame: &DepthFrame, range: DepthRange) -> Result<Self, CloudError> {
        frame.validate()?;
        let depth_mm = frame.depth_mm();
        let cloud = Self::from_depth(
            frame.width as usize,
            frame.height as usize,
            &depth_mm,
            1000.0,
            &frame.intrinsics,
            range,
        )?;
        match &frame.rgb {
            Some(rgb) => {
                let colours = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
                cloud.with_rgb(colours)
            }
            None => Ok(cloud),
        }
    }

    /// Attaches one colour per pixel.
    pub fn with_rgb(mut self, rgb: Vec<[u8; 3]>) -> Result<Self, CloudError> {
        check_length("rgb", rgb.len(), self.width, self.height)?;
        self.rgb = Some(rgb);
        Ok(self)
    }

    /// Attaches one ground-truth label per pixel (as mOSD files carry).
    pub fn with_labels(mut self, labels: Vec<u32>) -> Result<Self, CloudError> {
        check_length("labels", labels.len(), self.width, self.height)?;
        self.labels = Some(labels);
        Ok(self)
    }

    /// Keeps every `step`-th pixel of every `step`-th row (the 160x120 figures of the paper and
    /// of PCL come from 640x480 this way, with `step = 4`).
    pub fn subsample(&self, step: usize) -> Result<Self, CloudError> {
        if step == 0 {
            return Err(CloudError::Step);
        }
        let width = self.width.div_ceil(step);
        let height = self.height.div_ceil(step);
        let pick = |values: &[f32]| -> Vec<f32> {
            (0..height)
                .flat_map(|r| (0..width).map(move |c| (r * step) * self.width + c * step))
                .map(|i| values[i])
                .collect()
        };
        let indices = |r: usize, c: usize| (r * step) * self.width + c * step;
        let rgb = self.rgb.as_ref().map(|rgb| {
            (0..height)
                .flat_map(|r| (0..width).map(move |c| rgb[indices(r, c)]))
                .collect()
        });
        let labels = self.labels.as_ref().map(|labels| {
            (0..height)
                .flat_map(|r| (0..width).map(move |c| labels[indices(r, c)]))
                .collect()
        });
        Ok(OrganizedCloud {
            width,
            height,
            x: pick(&self.x),
            y: pick(&self.y),
            z: pick(&self.z),
            rgb,
            labels,
            intrinsics: self.intrinsics.map(|i| {
                let s = step as f64;
                Intrinsics {
                    fx: i.fx / s,
                    fy: i.fy / s,
                    cx: i.cx / s,
                    cy: i.cy / s,
                }
            }),
        })
    }

    /// The pinhole intrinsics of the image: those it was back-projected with, or for clouds
    /// read as points (PCD) a least-squares fit; `None` when no fit was possible.
    pub fn intrinsics(&self) -> Option<Intrinsics> {
        self.intrinsics
    }

    /// Angle subtended by one pixel, radians (`1 / fx`); for a cloud without intrinsics, that of
    /// a Kinect-like camera of the same width.
    pub fn pixel_angle_rad(&self) -> f32 {
        let fx = self
            .intrinsics
            .map_or(525.0 * self.width as f64 / 640.0, |i| i.fx);
        (1.0 / fx) as f32
    }

    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of pixels (`width × height`).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the cloud has no pixels (never, for a constructed cloud).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// x coordinates, metres, row-major, NaN at holes.
    pub fn x(&self) -> &[f32] {
        &self.x
    }

    /// y coordinates, metres, row-major, NaN at holes.
    pub fn y(&self) -> &[f32] {
        &self.y
    }

    /// z coordinates (depth along the optical axis), metres, row-major, NaN at holes.
    pub fn z(&self) -> &[f32] {
        &self.z
    }

    /// Per-pixel colour, when the source had it.
    pub fn rgb(&self) -> Option<&[[u8; 3]]> {
        self.rgb.as_deref()
    }

    /// Per-pixel ground-truth labels, when the source had them.
    pub fn labels(&self) -> Option<&[u32]> {
        self.labels.as_deref()
    }

    /// The point at row-major pixel index `i`, or `None` at a hole or out of range.
    pub fn point(&self, i: usize) -> Option<[f32; 3]> {
        let z = *self.z.get(i)?;
        if z.is_nan() {
            None
        } else {
            Some([self.x[i], self.y[i], z])
        }
    }

    /// Number of pixels that hold a point.
    pub fn valid_count(&self) -> usize {
        self.z.iter().filter(|z| !z.is_nan()).count()
    }

    /// Least-squares pinhole intrinsics of the points (`col = fx·x/z + cx`, `row = fy·y/z + cy`),
    /// for projecting results back into the image; `None` with fewer than 16 points or a
    /// degenerate fit.
    pub fn fitted_intrinsics(&self) -> Option<Intrinsics> {
        let mut sx = LineFit::default();
        let mut sy = LineFit::default();
        for i in 0..self.len() {
            let Some([x, y, z]) = self.point(i) else {
                continue;
            };
            let (row, col) = ((i / self.width) as f64, (i % self.width) as f64);
            sx.add(f64::from(x / z), col);
            sy.add(f64::from(y / z), row);
        }
        let (fx, cx) = sx.solve()?;
        let (fy, cy) = sy.solve()?;
        let intrinsics = Intrinsics { fx, fy, cx, cy };
        intrinsics.validate().ok().map(|()| intrinsics)
    }
}

/// Running sums for the least-squares line `v = a·u + b`.
#[derive(Debug, Default)]
struct LineFit {
    n: f64,
    su: f64,
    sv: f64,
    suu: f64,
    suv: f64,
}

impl LineFit {
    fn add(&mut self, u: f64, v: f64) {
        self.n += 1.0;
        self.su += u;
        self.sv += v;
        self.suu += u * u;
        self.suv += u * v;
    }

    fn solve(&self) -> Option<(f64, f64)> {
        if self.n < 16.0 {
            return None;
        }
        let det = self.n * self.suu - self.su * self.su;
        if det.abs() < 1e-12 {
            return None;
        }
        let a = (self.n * self.suv - self.su * self.sv) / det;
        let b = (self.sv - a * self.su) / self.n;
        Some((a, b))
    }
}

/// Row and column of row-major pixel indices, cheap for pixels met in increasing order (the
/// pixels of a plane or an object): it remembers the row of the last pixel and steps on from
/// there, dividing only after a jump back or of more than one row.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowMajor {
    width: usize,
    row: usize,
    row_start: usize,
}

impl RowMajor {
    /// Indexing of an image `width` pixels wide (at least 1).
    pub(crate) fn new(width: usize) -> Self {
        RowMajor {
            width: width.max(1),
            row: 0,
            row_start: 0,
        }
    }

    /// `(row, column)` of `pixel`.
    #[inline]
    pub(crate) fn row_col(&mut self, pixel: u32) -> (usize, usize) {
        let p = pixel as usize;
        if p >= self.row_start + self.width && p < self.row_start + 2 * self.width {
            self.row += 1;
            self.row_start += self.width;
        } else if p < self.row_start || p >= self.row_start + self.width {
            self.row = p / self.width;
            self.row_start = self.row * self.width;
        }
        (self.row, p - self.row_start)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn row_major_split_equals_division() {
        for width in [1usize, 3, 7, 160, 640, 641, 1920] {
            let mut split = RowMajor::new(width);
            let increasing = (0..2_000_000u32).step_by(97);
            let scattered = (0..5000u32).map(|k| k.wrapping_mul(2_654_435_761) % 3_000_000);
            for pixel in increasing.chain(scattered).chain([0, 1, u32::MAX / 2]) {
                let (r, c) = split.row_col(pixel);
                assert_eq!((r, c), (pixel as usize / width, pixel as usize % width));
            }
        }
    }

    #[test]
    fn invalid_depth_stays_a_hole_not_the_origin() {
        let intr = Intrinsics::kinect(4, 2);
        let depth = [0u16, 1000, 65535, 100, 2000, 0, 1500, 1000];
        let cloud =
            OrganizedCloud::from_depth(4, 2, &depth, 1000.0, &intr, DepthRange::default()).unwrap();
        assert!(cloud.point(0).is_none(), "0 is no reading");
        assert!(cloud.point(2).is_none(), "65.5 m is beyond range");
        assert!(cloud.point(3).is_none(), "0.1 m is below range");
        assert!(cloud.point(5).is_none());
        assert_eq!(cloud.valid_count(), 4);
        let p = cloud.point(4).unwrap();
        assert!((p[2] - 2.0).abs() < 1e-6);
        // Pixel (1, 0): u = 0 lies left of the principal point.
        assert!(p[0] < 0.0 && p[1] > 0.0);
    }

    #[test]
    fn back_projection_matches_pinhole() {
        let intr = Intrinsics {
            fx: 500.0,
            fy: 400.0,
            cx: 1.0,
            cy: 0.5,
        };
        let cloud =
            OrganizedCloud::from_depth(3, 2, &[5000; 6], 5000.0, &intr, DepthRange::default())
                .unwrap();
        let p = cloud.point(5).unwrap(); // row 1, col 2
        assert!((p[0] - 1.0 / 500.0).abs() < 1e-7);
        assert!((p[1] - 0.5 / 400.0).abs() < 1e-7);
        assert!((p[2] - 1.0).abs() < 1e-7);
    }

    #[test]
    fn bad_scale_and_sizes_are_errors() {
        let intr = Intrinsics::kinect(2, 2);
        let r = DepthRange::default();
        assert!(matches!(
            OrganizedCloud::from_depth(2, 2, &[1; 3], 1000.0, &intr, r),
            Err(CloudError::Length { .. })
        ));
        assert!(matches!(
            OrganizedCloud::from_depth(2, 2, &[1; 4], f64::NAN, &intr, r),
            Err(CloudError::DepthScale(_))
        ));
        let mut bad = intr;
        bad.fx = 0.0;
        let e = OrganizedCloud::from_depth(2, 2, &[1; 4], 1000.0, &bad, r).unwrap_err();
        assert!(e.to_string().contains("fx"), "{e}");
        assert!(matches!(
            OrganizedCloud::from_xyz(0, 0, vec![], vec![], vec![]),
            Err(CloudError::Dimensions { .. })
        ));
    }

    #[test]
    fn non_finite_coordinates_become_holes() {
        let c = OrganizedCloud::from_xyz(
            3,
            1,
            vec![0.0, f32::NAN, 0.1],
            vec![0.0, 0.0, f32::INFINITY],
            vec![0.0, 1.0, 1.0],
        )
        .unwrap();
        assert_eq!(c.valid_count(), 0);
        assert!(c.x().iter().all(|v| v.is_nan()));
    }

    #[test]
    fn subsample_and_fitted_intrinsics() {
        let intr = Intrinsics::kinect(64, 48);
        let depth: Vec<u16> = (0..64 * 48).map(|i| 800 + (i % 7) as u16).collect();
        let cloud =
            OrganizedCloud::from_depth(64, 48, &depth, 1000.0, &intr, DepthRange::default())
                .unwrap();
        let fit = cloud.fitted_intrinsics().unwrap();
        assert!((fit.fx - intr.fx).abs() < 1e-2 && (fit.cy - intr.cy).abs() < 1e-2);
        let small = cloud.subsample(4).unwrap();
        assert_eq!((small.width(), small.height()), (16, 12));
        assert_eq!(small.point(17), cloud.point(4 * 64 + 4));
        let fit = small.fitted_intrinsics().unwrap();
        assert!((fit.fx - intr.fx / 4.0).abs() < 1e-2);
    }
}
