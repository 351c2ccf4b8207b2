//! The ROS 2 messages mantis reads and writes, one module per ROS 2 package, each struct
//! field for field as the package's `.msg` file declares it (Jazzy and later).

pub mod builtin_interfaces;
pub mod geometry_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod vision_msgs;
pub mod visualization_msgs;
