//! `vision_msgs` (version 4, Humble and later): 3-D detections.

use super::geometry_msgs::{Pose, PoseWithCovariance, Vector3};
use super::std_msgs::Header;
use crate::type_description::ros_message;

ros_message! {
    /// `vision_msgs/msg/ObjectHypothesis`: a class and its score.
    ObjectHypothesis = "vision_msgs/msg/ObjectHypothesis" {
        class_id: String,
        score: f64,
    }
}

ros_message! {
    /// `vision_msgs/msg/ObjectHypothesisWithPose`.
    ObjectHypothesisWithPose = "vision_msgs/msg/ObjectHypothesisWithPose" {
        hypothesis: ObjectHypothesis,
        pose: PoseWithCovariance,
    }
}

ros_message! {
    /// `vision_msgs/msg/BoundingBox3D`: a box of `size` (metres) centred at `center`.
    BoundingBox3D = "vision_msgs/msg/BoundingBox3D" {
        center: Pose,
        size: Vector3,
    }
}

ros_message! {
    /// `vision_msgs/msg/Detection3D`: one detected object.
    Detection3D = "vision_msgs/msg/Detection3D" {
        header: Header,
        results: Vec<ObjectHypothesisWithPose>,
        bbox: BoundingBox3D,
        id: String,
    }
}

ros_message! {
    /// `vision_msgs/msg/Detection3DArray`.
    Detection3DArray = "vision_msgs/msg/Detection3DArray" {
        header: Header,
        detections: Vec<Detection3D>,
    }
}
