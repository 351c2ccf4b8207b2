//! `visualization_msgs`: markers RViz and Foxglove draw.

use super::builtin_interfaces::Duration;
use super::geometry_msgs::{Point, Pose, Vector3};
use super::sensor_msgs::CompressedImage;
use super::std_msgs::{ColorRGBA, Header};
use crate::cdr::ByteSequence;
use crate::type_description::ros_message;

ros_message! {
    /// `visualization_msgs/msg/UVCoordinate`: a texture coordinate.
    UVCoordinate = "visualization_msgs/msg/UVCoordinate" {
        u: f32,
        v: f32,
    }
}

ros_message! {
    /// `visualization_msgs/msg/MeshFile`: a mesh sent inline.
    MeshFile<'a> = "visualization_msgs/msg/MeshFile" {
        filename: String,
        #[serde(borrow)]
        data: ByteSequence<'a>,
    }
}

ros_message! {
    /// `visualization_msgs/msg/Marker`: one shape (`type`: [`Marker::CUBE`],
    /// [`Marker::LINE_STRIP`] …) at `pose` in `header.frame_id`.
    Marker<'a> = "visualization_msgs/msg/Marker" {
        header: Header,
        ns: String,
        id: i32,
        r#type: i32,
        action: i32,
        pose: Pose,
        scale: Vector3,
        color: ColorRGBA,
        lifetime: Duration,
        frame_locked: bool,
        points: Vec<Point>,
        colors: Vec<ColorRGBA>,
        texture_resource: String,
        #[serde(borrow)]
        texture: CompressedImage<'a>,
        uv_coordinates: Vec<UVCoordinate>,
        text: String,
        mesh_resource: String,
        #[serde(borrow)]
        mesh_file: MeshFile<'a>,
        mesh_use_embedded_materials: bool,
    }
}

impl Marker<'_> {
    /// `type` of a box of size `scale`.
    pub const CUBE: i32 = 1;
    /// `type` of a line through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// `type` of a text label.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// `action`: add or replace the marker `(ns, id)`.
    pub const ADD: i32 = 0;
    /// `action`: remove every marker.
    pub const DELETEALL: i32 = 3;
}

ros_message! {
    /// `visualization_msgs/msg/MarkerArray`.
    MarkerArray<'a> = "visualization_msgs/msg/MarkerArray" {
        #[serde(borrow)]
        markers: Vec<Marker<'a>>,
    }
}
