//! `tf2_msgs`: the messages on `/tf` and `/tf_static`.

use super::geometry_msgs::TransformStamped;
use crate::type_description::ros_message;

ros_message! {
    /// `tf2_msgs/msg/TFMessage`: transforms between frames.
    TFMessage = "tf2_msgs/msg/TFMessage" {
        transforms: Vec<TransformStamped>,
    }
}
