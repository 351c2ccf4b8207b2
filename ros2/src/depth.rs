//! ROS 2 depth input as mantis's types: a `sensor_msgs/Image` with its `CameraInfo` as a
//! [`DepthFrame`], a `sensor_msgs/PointCloud2` as coordinate arrays.
//!
//! A `16UC1` little-endian image whose rows are unpadded is the frame's depth buffer as it
//! stands: the frame shares the payload's bytes (no copy). Other images cost one copy: rows
//! with padding are packed, big-endian depths swapped, `32FC1` metres rounded to millimetres
//! (NaN, infinities, zero and negative depths become 0, no reading).

use bytes::Bytes;
use interfaces::{DepthFrame, Intrinsics, Pose, Pose2};

use crate::cdr::{self, CdrError};
use crate::msg::sensor_msgs::{CameraInfo, Image, PointCloud2, PointField};

/// Why a ROS 2 message cannot be used as depth input.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DepthError {
    /// The payload is not a CDR encoding of the message.
    #[error(transparent)]
    Cdr(#[from] CdrError),
    /// An image encoding other than the depth encodings.
    #[error(
        "image encoding `{0}` is not depth; give 16UC1 (millimetres, also `mono16`) or 32FC1 (metres)"
    )]
    Encoding(String),
    /// `step`, `width`, `height` and the data length disagree.
    #[error(
        "{what} of {width}x{height} with a row of {step} bytes needs {needed} bytes of data, has {len}"
    )]
    Size {
        /// Image or point cloud.
        what: &'static str,
        /// Width, pixels or points.
        width: u32,
        /// Height, rows.
        height: u32,
        /// Bytes per row.
        step: u64,
        /// Bytes needed.
        needed: u64,
        /// Bytes present.
        len: usize,
    },
    /// An image without pixels.
    #[error("the image is {width}x{height}; a depth image has at least one pixel")]
    Empty {
        /// Width, pixels.
        width: u32,
        /// Height, rows.
        height: u32,
    },
    /// A row is shorter than its pixels.
    #[error("row step {step} bytes is shorter than {width} pixels of {bytes_per_pixel} bytes")]
    Step {
        /// Bytes per row.
        step: u32,
        /// Width, pixels.
        width: u32,
        /// Bytes per pixel of the encoding.
        bytes_per_pixel: u32,
    },
    /// The camera info belongs to an image of another size.
    #[error(
        "camera info is for {info_width}x{info_height} but the image is {width}x{height}; give the \
         camera info topic of the same camera and resolution"
    )]
    CameraInfoSize {
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// Camera info width.
        info_width: u32,
        /// Camera info height.
        info_height: u32,
    },
    /// The intrinsic matrix `k` is not a usable pinhole.
    #[error(
        "camera info k = {k:?} is not a pinhole: fx = k[0] and fy = k[4] must be positive, cx = k[2] and cy = k[5] finite"
    )]
    Intrinsics {
        /// The matrix.
        k: [f64; 9],
    },
    /// A point cloud without float `x`, `y`, `z` fields.
    #[error(
        "point cloud field `{name}` {problem}; give x, y and z as FLOAT32 (7) or FLOAT64 (8) fields"
    )]
    Field {
        /// The field's name.
        name: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The depth buffer the frame would get is not valid (size limits).
    #[error(transparent)]
    Frame(#[from] interfaces::FrameError),
}

/// The pinhole intrinsics of `info` (`k`), checked.
pub fn intrinsics(info: &CameraInfo) -> Result<Intrinsics, DepthError> {
    let k = info.k;
    let intrinsics = Intrinsics {
        fx: k[0],
        fy: k[4],
        cx: k[2],
        cy: k[5],
    };
    intrinsics
        .validate()
        .map_err(|_| DepthError::Intrinsics { k })?;
    Ok(intrinsics)
}

/// A depth image from a CDR `sensor_msgs/Image` payload and its camera's `info`: the frame's
/// depth shares `payload`'s bytes for unpadded little-endian `16UC1`, else is one copy
/// (module docs). The frame has the image's stamp; its camera pose is the identity and its
/// sequence 0 (the caller knows the camera's pose and the frame count).
pub fn depth_frame(payload: &Bytes, info: &CameraInfo) -> Result<DepthFrame, DepthError> {
    let image: Image<'_> = cdr::decode(payload)?;
    let intrinsics = intrinsics(info)?;
    if (info.width, info.height) != (image.width, image.height) {
        return Err(DepthError::CameraInfoSize {
            width: image.width,
            height: image.height,
            info_width: info.width,
            info_height: info.height,
        });
    }
    let depth_mm_le = depth_mm_le(&image, payload)?;
    let frame = DepthFrame {
        width: image.width,
        height: image.height,
        depth_mm_le,
        intrinsics,
        t_base_camera: Pose::IDENTITY,
        t_map_base: Pose2::default(),
        stamp_s: image.header.stamp.as_secs_f64(),
        sequence: 0,
        rgb: None,
    };
    frame.validate()?;
    Ok(frame)
}

/// The image's depths as little-endian millimetres, shared with `payload` when they already are.
fn depth_mm_le(image: &Image<'_>, payload: &Bytes) -> Result<Bytes, DepthError> {
    let bytes_per_pixel = match image.encoding.as_str() {
        "16UC1" | "mono16" => 2,
        "32FC1" => 4,
        other => return Err(DepthError::Encoding(other.to_owned())),
    };
    if image.width == 0 || image.height == 0 {
        return Err(DepthError::Empty {
            width: image.width,
            height: image.height,
        });
    }
    let row_bytes = u64::from(image.width) * bytes_per_pixel;
    if u64::from(image.step) < row_bytes {
        return Err(DepthError::Step {
            step: image.step,
            width: image.width,
            bytes_per_pixel: bytes_per_pixel as u32,
        });
    }
    let data = image.data.as_slice();
    let needed = u64::from(image.step) * u64::from(image.height);
    if (data.len() as u64) < needed {
        return Err(DepthError::Size {
            what: "image",
            width: image.width,
            height: image.height,
            step: u64::from(image.step),
            needed,
            len: data.len(),
        });
    }
    let (width, step) = (image.width as usize, image.step as usize);
    let big_endian = image.is_bigendian != 0;
    let packed = u64::from(image.step) == row_bytes;
    if bytes_per_pixel == 2 && !big_endian && packed {
        let depth = &data[..needed as usize];
        // The image's data is a slice of the payload unless the decoder copied it.
        return Ok(if payload.as_ptr_range().contains(&depth.as_ptr()) {
            payload.slice_ref(depth)
        } else {
            Bytes::copy_from_slice(depth)
        });
    }
    let mut out = Vec::with_capacity(width * image.height as usize * 2);
    for row in data.chunks_exact(step).take(image.height as usize) {
        let pixels = &row[..width * bytes_per_pixel as usize];
        if bytes_per_pixel == 2 {
            for p in pixels.chunks_exact(2) {
                let mm = if big_endian {
                    u16::from_be_bytes([p[0], p[1]])
                } else {
                    u16::from_le_bytes([p[0], p[1]])
                };
                out.extend_from_slice(&mm.to_le_bytes());
            }
        } else {
            for p in pixels.chunks_exact(4) {
                let bits = [p[0], p[1], p[2], p[3]];
                let metres = if big_endian {
                    f32::from_be_bytes(bits)
                } else {
                    f32::from_le_bytes(bits)
                };
                out.extend_from_slice(&metres_to_mm(metres).to_le_bytes());
            }
        }
    }
    Ok(out.into())
}

/// A depth in metres as whole millimetres; 0 (no reading) for NaN, ±∞, ≤ 0 and beyond 65.535 m.
fn metres_to_mm(metres: f32) -> u16 {
    let mm = (f64::from(metres) * 1000.0).round();
    if mm.is_finite() && mm > 0.0 && mm <= f64::from(u16::MAX) {
        mm as u16
    } else {
        0
    }
}

/// The points of a `sensor_msgs/PointCloud2` as coordinate arrays, metres, in the cloud's
/// frame, NaN kept where the sensor had no reading; organized (one point per pixel) when
/// `height > 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudPoints {
    /// Points per row.
    pub width: u32,
    /// Rows (1: unorganized).
    pub height: u32,
    /// x of each point, row-major.
    pub x: Vec<f32>,
    /// y of each point.
    pub y: Vec<f32>,
    /// z of each point.
    pub z: Vec<f32>,
    /// The cloud's stamp, seconds.
    pub stamp_s: f64,
    /// The frame the points are in.
    pub frame_id: String,
}

impl CloudPoints {
    /// True when the cloud is an image of points (`height > 1`).
    pub fn is_organized(&self) -> bool {
        self.height > 1
    }
}

/// The points of a CDR `sensor_msgs/PointCloud2` payload.
pub fn cloud_points(payload: &[u8]) -> Result<CloudPoints, DepthError> {
    let cloud: PointCloud2<'_> = cdr::decode(payload)?;
    let point_step = u64::from(cloud.point_step);
    let (fx, fy, fz) = (
        find_field(&cloud, "x")?,
        find_field(&cloud, "y")?,
        find_field(&cloud, "z")?,
    );
    let n = u64::from(cloud.width) * u64::from(cloud.height);
    let row_bytes = u64::from(cloud.width) * point_step;
    let row_step = u64::from(cloud.row_step);
    let data = cloud.data.as_slice();
    let needed = row_step * u64::from(cloud.height.saturating_sub(1)) + row_bytes;
    if row_step < row_bytes || (data.len() as u64) < needed {
        return Err(DepthError::Size {
            what: "point cloud",
            width: cloud.width,
            height: cloud.height,
            step: row_step,
            needed: needed.max(row_bytes * u64::from(cloud.height)),
            len: data.len(),
        });
    }
    let mut out = CloudPoints {
        width: cloud.width,
        height: cloud.height,
        x: Vec::with_capacity(n as usize),
        y: Vec::with_capacity(n as usize),
        z: Vec::with_capacity(n as usize),
        stamp_s: cloud.header.stamp.as_secs_f64(),
        frame_id: cloud.header.frame_id.clone(),
    };
    for row in 0..u64::from(cloud.height) {
        for col in 0..u64::from(cloud.width) {
            let start = (row * row_step + col * point_step) as usize;
            let point = &data[start..start + point_step as usize];
            out.x.push(fx.read(point, cloud.is_bigendian));
            out.y.push(fy.read(point, cloud.is_bigendian));
            out.z.push(fz.read(point, cloud.is_bigendian));
        }
    }
    Ok(out)
}

/// A float field's place in a point.
#[derive(Debug, Clone, Copy)]
struct FloatField {
    offset: usize,
    double: bool,
}

impl FloatField {
    fn read(self, point: &[u8], big_endian: bool) -> f32 {
        let at = |n: usize| &point[self.offset..self.offset + n];
        if self.double {
            let mut b = [0u8; 8];
            b.copy_from_slice(at(8));
            (if big_endian {
                f64::from_be_bytes(b)
            } else {
                f64::from_le_bytes(b)
            }) as f32
        } else {
            let mut b = [0u8; 4];
            b.copy_from_slice(at(4));
            if big_endian {
                f32::from_be_bytes(b)
            } else {
                f32::from_le_bytes(b)
            }
        }
    }
}

fn find_field(cloud: &PointCloud2<'_>, name: &'static str) -> Result<FloatField, DepthError> {
    let problem = |problem: String| DepthError::Field { name, problem };
    let Some(field) = cloud.fields.iter().find(|f| f.name == name) else {
        let present: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
        return Err(problem(format!("is missing (fields: {present:?})")));
    };
    let size = match field.datatype {
        PointField::FLOAT32 => 4,
        PointField::FLOAT64 => 8,
        other => return Err(problem(format!("has datatype {other}"))),
    };
    if u64::from(field.offset) + size > u64::from(cloud.point_step) {
        return Err(problem(format!(
            "at offset {} does not fit in a point of {} bytes",
            field.offset, cloud.point_step
        )));
    }
    Ok(FloatField {
        offset: field.offset as usize,
        double: size == 8,
    })
}
