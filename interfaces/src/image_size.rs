//! The size of an image or organized cloud read from a file or a message, checked before
//! anything is allocated for it.
//!
//! A side is at most [`MAX_SIDE`] pixels and an image at most a pixel budget
//! ([`ImageLimits::max_pixels`], by default [`DEFAULT_MAX_PIXELS`]); the products are computed
//! with checked arithmetic, so a header declaring 4e9 × 4e9 pixels is an error, not a wrapped
//! size or an allocation of exabytes.
//!
//! ```
//! use interfaces::image_size::{ImageLimits, ImageSizeError};
//!
//! let limits = ImageLimits::default();
//! assert_eq!(limits.pixels(640, 480), Ok(307_200));
//! assert!(matches!(limits.pixels(100_000, 1), Err(ImageSizeError::Side { .. })));
//! assert_eq!(limits.bytes(640, 480, 2), Ok(614_400));
//! ```

/// The largest width or height, pixels (PCL's and PNG readers' 16-bit sides).
pub const MAX_SIDE: u64 = 65_535;

/// The default pixel budget: 16,777,216 pixels (4096 × 4096, 55 Kinect frames).
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 24;

/// The largest image a reader accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageLimits {
    /// The largest width or height, pixels (at most [`MAX_SIDE`]).
    pub max_side: u64,
    /// The largest width × height.
    pub max_pixels: u64,
}

impl Default for ImageLimits {
    fn default() -> Self {
        ImageLimits {
            max_side: MAX_SIDE,
            max_pixels: DEFAULT_MAX_PIXELS,
        }
    }
}

/// A declared image size beyond the limits.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ImageSizeError {
    /// A side is zero or longer than the limit.
    #[error("{width}x{height} pixels: each side must be 1 to {max_side}")]
    Side {
        /// Declared width.
        width: u64,
        /// Declared height.
        height: u64,
        /// The limit, pixels.
        max_side: u64,
    },
    /// The pixel count exceeds the budget.
    #[error("{width}x{height} = {pixels} pixels is more than the budget of {max_pixels}")]
    Pixels {
        /// Declared width.
        width: u64,
        /// Declared height.
        height: u64,
        /// width × height.
        pixels: u64,
        /// The budget.
        max_pixels: u64,
    },
    /// An unorganized cloud's point count exceeds the budget.
    #[error("{points} points (an unorganized cloud) are more than the budget of {max_pixels}")]
    Points {
        /// Declared points.
        points: u64,
        /// The budget.
        max_pixels: u64,
    },
    /// The byte count of `pixels × bytes per pixel` does not fit in memory's address range.
    #[error("{width}x{height} pixels of {bytes_per_pixel} bytes do not fit in memory")]
    Bytes {
        /// Declared width.
        width: u64,
        /// Declared height.
        height: u64,
        /// Bytes per pixel (a point's stride).
        bytes_per_pixel: u64,
    },
}

impl ImageLimits {
    /// width × height when both sides and the product are within the limits.
    pub fn pixels(&self, width: u64, height: u64) -> Result<usize, ImageSizeError> {
        let max_side = self.max_side.min(MAX_SIDE);
        if width == 0 || height == 0 || width > max_side || height > max_side {
            return Err(ImageSizeError::Side {
                width,
                height,
                max_side,
            });
        }
        // Both sides are below 2^16, so the product fits in a u64.
        let pixels = width * height;
        if pixels > self.max_pixels {
            return Err(ImageSizeError::Pixels {
                width,
                height,
                pixels,
                max_pixels: self.max_pixels,
            });
        }
        usize::try_from(pixels).map_err(|_| ImageSizeError::Bytes {
            width,
            height,
            bytes_per_pixel: 1,
        })
    }

    /// The point count of an unorganized cloud (one row, re-projected into an image within the
    /// side limit), checked against the pixel budget alone.
    pub fn points(&self, points: u64) -> Result<usize, ImageSizeError> {
        let too_many = ImageSizeError::Points {
            points,
            max_pixels: self.max_pixels,
        };
        if points == 0 || points > self.max_pixels {
            return Err(too_many);
        }
        usize::try_from(points).map_err(|_| too_many)
    }

    /// width × height × `bytes_per_pixel`, checked as [`ImageLimits::pixels`] and for overflow.
    pub fn bytes(
        &self,
        width: u64,
        height: u64,
        bytes_per_pixel: u64,
    ) -> Result<usize, ImageSizeError> {
        let pixels = self.pixels(width, height)?;
        usize::try_from(bytes_per_pixel)
            .ok()
            .and_then(|b| pixels.checked_mul(b))
            .ok_or(ImageSizeError::Bytes {
                width,
                height,
                bytes_per_pixel,
            })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn sizes_beyond_the_limits_are_errors_before_any_product_overflows() {
        let l = ImageLimits::default();
        assert!(matches!(l.pixels(0, 10), Err(ImageSizeError::Side { .. })));
        assert!(matches!(
            l.pixels(u64::MAX, u64::MAX),
            Err(ImageSizeError::Side { .. })
        ));
        assert!(matches!(
            l.pixels(65_535, 65_535),
            Err(ImageSizeError::Pixels { .. })
        ));
        assert_eq!(l.pixels(4096, 4096), Ok(1 << 24));
        assert!(matches!(
            l.bytes(10, 10, u64::MAX),
            Err(ImageSizeError::Bytes { .. })
        ));
        let small = ImageLimits {
            max_pixels: 100,
            ..ImageLimits::default()
        };
        assert!(small.pixels(11, 10).is_err());
        assert_eq!(small.pixels(10, 10), Ok(100));
    }
}
