//! `std_msgs`: the header every stamped message carries, strings, colours.

use super::builtin_interfaces::Time;
use crate::type_description::ros_message;

ros_message! {
    /// `std_msgs/msg/Header`: when the data was taken and in which frame it is.
    Header = "std_msgs/msg/Header" {
        stamp: Time,
        frame_id: String,
    }
}

ros_message! {
    /// `std_msgs/msg/String`.
    StringMessage = "std_msgs/msg/String" {
        data: String,
    }
}

ros_message! {
    /// `std_msgs/msg/ColorRGBA`: a colour, each channel 0–1.
    ColorRGBA = "std_msgs/msg/ColorRGBA" {
        r: f32,
        g: f32,
        b: f32,
        a: f32,
    }
}
