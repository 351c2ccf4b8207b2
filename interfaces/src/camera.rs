//! Depth frames as the robot driver publishes them.

use serde::{Deserialize, Serialize};

use crate::Bytes;
use crate::geometry::{Pose, Pose2};

/// Pinhole intrinsics in pixels, for the image the frame carries.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
}

/// The intrinsics file beside a depth image (`intrinsics.toml`, `<image stem>.toml`, or JSON):
/// the pinhole, the depth units, and the image size it belongs to when the file says.
/// `mantis sim --snapshot` writes it; `mantis perceive` reads it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntrinsicsFile {
    /// Image width, pixels; when given, the image must have it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    /// Image height, pixels; when given, the image must have it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<u32>,
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Depth units per metre (1000 for millimetres, 5000 for TUM).
    pub depth_scale: f64,
}

impl IntrinsicsFile {
    /// The pinhole part.
    pub fn pinhole(&self) -> Intrinsics {
        Intrinsics {
            fx: self.fx,
            fy: self.fy,
            cx: self.cx,
            cy: self.cy,
        }
    }
}

impl Intrinsics {
    /// Kinect-like intrinsics for a `width × height` image (525 px focal length at 640x480, scaled).
    pub fn kinect(width: u32, height: u32) -> Self {
        let s = f64::from(width) / 640.0;
        Intrinsics {
            fx: 525.0 * s,
            fy: 525.0 * s,
            cx: f64::from(width) / 2.0 - 0.5,
            cy: f64::from(height) / 2.0 - 0.5,
        }
    }

    /// Checks that the focal lengths are finite and positive and the principal point finite.
    pub fn validate(&self) -> Result<(), FrameError> {
        for (name, v) in [("fx", self.fx), ("fy", self.fy)] {
            if !v.is_finite() || v <= 0.0 {
                return Err(FrameError::Intrinsics {
                    field: name,
                    value: v,
                });
            }
        }
        for (name, v) in [("cx", self.cx), ("cy", self.cy)] {
            if !v.is_finite() {
                return Err(FrameError::Intrinsics {
                    field: name,
                    value: v,
                });
            }
        }
        Ok(())
    }
}

/// One depth image: `width × height` depths in millimetres (0 = no reading), row-major.
///
/// Depth is `u16` little-endian in `depth_mm_le`. The camera frame is the optical frame
/// (x right, y down, z forward); `t_base_camera` places it in the robot base frame (z up),
/// `t_map_base` places the base in the map.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthFrame {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// `2 × width × height` bytes: depth in millimetres as little-endian `u16`, 0 where invalid.
    /// Shared: cloning a frame or encoding it with
    /// [`codec::encode_zbytes`](crate::codec::encode_zbytes) does not copy it.
    #[serde(with = "crate::byte_string::shared")]
    pub depth_mm_le: Bytes,
    /// Pinhole intrinsics.
    pub intrinsics: Intrinsics,
    /// Pose of the camera's optical frame in the base frame.
    pub t_base_camera: Pose,
    /// Pose of the base in the map, as the robot's localisation believes it.
    pub t_map_base: Pose2,
    /// Capture time on the robot's clock, seconds.
    pub stamp_s: f64,
    /// Frame counter, increasing by one per published frame.
    pub sequence: u64,
    /// Optional colour image registered to the depth: `3 × width × height` bytes, RGB, row-major.
    #[serde(default, with = "crate::byte_string::shared::option")]
    pub rgb: Option<Bytes>,
}

impl std::fmt::Debug for DepthFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DepthFrame")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("bytes", &self.depth_mm_le.len())
            .field("intrinsics", &self.intrinsics)
            .field("stamp_s", &self.stamp_s)
            .field("sequence", &self.sequence)
            .finish()
    }
}

impl DepthFrame {
    /// Builds a frame from depths in millimetres.
    pub fn from_depth_mm(
        width: u32,
        height: u32,
        depth_mm: &[u16],
        intrinsics: Intrinsics,
        t_base_camera: Pose,
    ) -> Self {
        let mut depth_mm_le = Vec::with_capacity(depth_mm.len() * 2);
        for d in depth_mm {
            depth_mm_le.extend_from_slice(&d.to_le_bytes());
        }
        DepthFrame {
            width,
            height,
            depth_mm_le: depth_mm_le.into(),
            intrinsics,
            t_base_camera,
            t_map_base: Pose2::default(),
            stamp_s: 0.0,
            sequence: 0,
            rgb: None,
        }
    }

    /// Checks the buffer size against the dimensions, the intrinsics and the poses.
    pub fn validate(&self) -> Result<(), FrameError> {
        let limits = crate::image_size::ImageLimits::default();
        let (width, height) = (u64::from(self.width), u64::from(self.height));
        let expected = limits
            .bytes(width, height, 2)
            .map_err(FrameError::Dimensions)?;
        if self.depth_mm_le.len() != expected {
            return Err(FrameError::Size {
                width: self.width,
                height: self.height,
                bytes: self.depth_mm_le.len(),
            });
        }
        if let Some(rgb) = &self.rgb
            && Some(rgb.len()) != expected.checked_div(2).and_then(|p| p.checked_mul(3))
        {
            return Err(FrameError::ColourSize {
                width: self.width,
                height: self.height,
                bytes: rgb.len(),
            });
        }
        self.intrinsics.validate()?;
        if !self.t_base_camera.is_finite() {
            return Err(FrameError::Pose {
                field: "t_base_camera",
            });
        }
        if !self.t_map_base.is_finite() {
            return Err(FrameError::Pose {
                field: "t_map_base",
            });
        }
        Ok(())
    }

    /// Decodes the depths in millimetres (validate first; a short buffer yields fewer values).
    pub fn depth_mm(&self) -> Vec<u16> {
        self.depth_mm_le
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect()
    }
}

/// A depth frame that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// The buffer does not hold `width × height` 16-bit depths.
    #[error(
        "depth frame of {width}x{height} needs {} bytes in `depth_mm_le` (2 per pixel), found {bytes}",
        2 * u128::from(*width) * u128::from(*height)
    )]
    Size {
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// Bytes found.
        bytes: usize,
    },
    /// The colour image does not hold `width × height` RGB pixels.
    #[error(
        "colour image of {width}x{height} needs {} bytes in `rgb` (3 per pixel), found {bytes}",
        3 * u128::from(*width) * u128::from(*height)
    )]
    ColourSize {
        /// Declared width.
        width: u32,
        /// Declared height.
        height: u32,
        /// Bytes found.
        bytes: usize,
    },
    /// The declared width or height is zero or beyond the readers' limits
    /// ([`ImageLimits`](crate::image_size::ImageLimits)).
    #[error("depth frame: {0}")]
    Dimensions(crate::image_size::ImageSizeError),
    /// An intrinsic is zero, negative or not finite.
    #[error(
        "intrinsics field `{field}` is {value}; focal lengths must be finite and > 0, the principal point finite"
    )]
    Intrinsics {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A pose holds a NaN or infinity.
    #[error("pose field `{field}` holds a non-finite number")]
    Pose {
        /// The field.
        field: &'static str,
    },
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn wrong_size_is_named() {
        let mut f =
            DepthFrame::from_depth_mm(4, 3, &[0; 12], Intrinsics::kinect(4, 3), Pose::IDENTITY);
        assert!(f.validate().is_ok());
        f.depth_mm_le.truncate(f.depth_mm_le.len() - 1);
        let e = f.validate().unwrap_err().to_string();
        assert!(
            e.contains("4x3") && e.contains("24") && e.contains("23"),
            "{e}"
        );
    }

    #[test]
    fn nan_intrinsics_rejected() {
        let mut i = Intrinsics::kinect(640, 480);
        i.fy = f64::NAN;
        assert!(i.validate().unwrap_err().to_string().contains("fy"));
        i.fy = 0.0;
        assert!(i.validate().is_err());
    }
}
