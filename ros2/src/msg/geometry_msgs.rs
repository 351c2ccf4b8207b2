//! `geometry_msgs`: points, rotations, poses, transforms, velocities.

use super::std_msgs::Header;
use crate::cdr::LongArray;
use crate::type_description::ros_message;

ros_message! {
    /// `geometry_msgs/msg/Vector3`.
    Vector3 = "geometry_msgs/msg/Vector3" {
        x: f64,
        y: f64,
        z: f64,
    }
}

ros_message! {
    /// `geometry_msgs/msg/Point`.
    Point = "geometry_msgs/msg/Point" {
        x: f64,
        y: f64,
        z: f64,
    }
}

ros_message! {
    /// `geometry_msgs/msg/Quaternion` (x, y, z, w; the identity is w = 1, which
    /// [`Quaternion::IDENTITY`] is: the `.msg` default, not `Default`'s zeros).
    Quaternion = "geometry_msgs/msg/Quaternion" {
        x: f64,
        y: f64,
        z: f64,
        w: f64,
    }
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };
}

ros_message! {
    /// `geometry_msgs/msg/Pose`: a position and an orientation.
    Pose = "geometry_msgs/msg/Pose" {
        position: Point,
        orientation: Quaternion,
    }
}

ros_message! {
    /// `geometry_msgs/msg/PoseStamped`.
    PoseStamped = "geometry_msgs/msg/PoseStamped" {
        header: Header,
        pose: Pose,
    }
}

ros_message! {
    /// `geometry_msgs/msg/PoseWithCovariance`: a pose with its 6 × 6 covariance, row-major
    /// (x, y, z, rotation about x, y, z).
    PoseWithCovariance = "geometry_msgs/msg/PoseWithCovariance" {
        pose: Pose,
        covariance: LongArray<36>,
    }
}

ros_message! {
    /// `geometry_msgs/msg/Transform`: the pose of a child frame in its parent frame.
    Transform = "geometry_msgs/msg/Transform" {
        translation: Vector3,
        rotation: Quaternion,
    }
}

ros_message! {
    /// `geometry_msgs/msg/TransformStamped`: `transform` is the pose of `child_frame_id` in
    /// `header.frame_id`.
    TransformStamped = "geometry_msgs/msg/TransformStamped" {
        header: Header,
        child_frame_id: String,
        transform: Transform,
    }
}

ros_message! {
    /// `geometry_msgs/msg/Twist`: linear (m/s) and angular (rad/s) velocity.
    Twist = "geometry_msgs/msg/Twist" {
        linear: Vector3,
        angular: Vector3,
    }
}
