//! `sensor_msgs`: images, camera calibration, point clouds.

use super::std_msgs::Header;
use crate::cdr::ByteSequence;
use crate::type_description::ros_message;

ros_message! {
    /// `sensor_msgs/msg/Image`: an uncompressed image, `height` rows of `step` bytes; depth
    /// cameras publish `16UC1` (millimetres) or `32FC1` (metres). `data` borrows from the
    /// payload it was decoded from.
    Image<'a> = "sensor_msgs/msg/Image" {
        header: Header,
        height: u32,
        width: u32,
        encoding: String,
        is_bigendian: u8,
        step: u32,
        #[serde(borrow)]
        data: ByteSequence<'a>,
    }
}

ros_message! {
    /// `sensor_msgs/msg/RegionOfInterest`: a window of the image (all zeros: the whole image).
    RegionOfInterest = "sensor_msgs/msg/RegionOfInterest" {
        x_offset: u32,
        y_offset: u32,
        height: u32,
        width: u32,
        do_rectify: bool,
    }
}

ros_message! {
    /// `sensor_msgs/msg/CameraInfo`: calibration of the camera an image came from; `k` is the
    /// row-major 3 × 3 intrinsic matrix `[fx 0 cx; 0 fy cy; 0 0 1]` in pixels.
    CameraInfo = "sensor_msgs/msg/CameraInfo" {
        header: Header,
        height: u32,
        width: u32,
        distortion_model: String,
        d: Vec<f64>,
        k: [f64; 9],
        r: [f64; 9],
        p: [f64; 12],
        binning_x: u32,
        binning_y: u32,
        roi: RegionOfInterest,
    }
}

ros_message! {
    /// `sensor_msgs/msg/PointField`: one field of a point cloud's points.
    PointField = "sensor_msgs/msg/PointField" {
        name: String,
        offset: u32,
        datatype: u8,
        count: u32,
    }
}

impl PointField {
    /// `datatype` of a 32-bit float field (`PointField.FLOAT32`).
    pub const FLOAT32: u8 = 7;
    /// `datatype` of a 64-bit float field (`PointField.FLOAT64`).
    pub const FLOAT64: u8 = 8;
}

ros_message! {
    /// `sensor_msgs/msg/PointCloud2`: `height × width` points of `point_step` bytes, rows
    /// `row_step` bytes apart; organized when `height > 1`. `data` borrows from the payload.
    PointCloud2<'a> = "sensor_msgs/msg/PointCloud2" {
        header: Header,
        height: u32,
        width: u32,
        fields: Vec<PointField>,
        is_bigendian: bool,
        point_step: u32,
        row_step: u32,
        #[serde(borrow)]
        data: ByteSequence<'a>,
        is_dense: bool,
    }
}

ros_message! {
    /// `sensor_msgs/msg/CompressedImage`: an image in `format` (`jpeg`, `png`).
    CompressedImage<'a> = "sensor_msgs/msg/CompressedImage" {
        header: Header,
        format: String,
        #[serde(borrow)]
        data: ByteSequence<'a>,
    }
}
