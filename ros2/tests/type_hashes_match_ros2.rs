//! The REP-2011 type hashes computed from the type descriptions equal the ones ROS 2 itself
//! computes for the same types.
//!
//! Where the expected values come from: `rosidl_generator_c` writes each message's hash into
//! the code it generates (the `<pkg>__msg__<Type>__TYPE_HASH` and `…__EXPECTED_HASH`
//! constants of `<pkg>/msg/detail/<type>__type_support.c` and `…__description.c`, as 32
//! bytes); the values below are those constants as they stand in the build trees of ROS 2
//! Jazzy workspaces committed to public GitHub repositories (the generated files of
//! sensor_msgs, geometry_msgs, tf2_msgs, visualization_msgs, std_msgs, vision_msgs users),
//! written as the `RIHS01_` strings ROS 2 prints. `std_msgs/msg/String`'s is also the one in
//! the key expression example of ros2/rmw_zenoh's docs/design.md.
#![allow(clippy::unwrap_used)]

use ros2::Message;
use ros2::msg::{
    builtin_interfaces, geometry_msgs, sensor_msgs, std_msgs, tf2_msgs, vision_msgs,
    visualization_msgs,
};

const PUBLISHED: &[(&str, &str)] = &[
    (
        "builtin_interfaces/msg/Time",
        "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197",
    ),
    (
        "std_msgs/msg/String",
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
    ),
    (
        "geometry_msgs/msg/Point",
        "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881",
    ),
    (
        "geometry_msgs/msg/Twist",
        "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    ),
    (
        "geometry_msgs/msg/PoseStamped",
        "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8",
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        "RIHS01_0a241f87d04668d94099cbb5ba11691d5ad32c2f29682e4eb5653424bd275206",
    ),
    (
        "sensor_msgs/msg/Image",
        "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47",
    ),
    (
        "sensor_msgs/msg/CameraInfo",
        "RIHS01_b3dfd68ff46c9d56c80fd3bd4ed22c7a4ddce8c8348f2f59c299e73118e7e275",
    ),
    (
        "sensor_msgs/msg/PointCloud2",
        "RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5",
    ),
    (
        "tf2_msgs/msg/TFMessage",
        "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    ),
    (
        "visualization_msgs/msg/MarkerArray",
        "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf",
    ),
    (
        "vision_msgs/msg/Detection3DArray",
        "RIHS01_793f5eab9595ac1c0da07873cc859db42eae51f0ee76056db8562515d830e018",
    ),
];

fn computed(type_name: &str) -> String {
    match type_name {
        "builtin_interfaces/msg/Time" => builtin_interfaces::Time::type_hash(),
        "std_msgs/msg/String" => std_msgs::StringMessage::type_hash(),
        "geometry_msgs/msg/Point" => geometry_msgs::Point::type_hash(),
        "geometry_msgs/msg/Twist" => geometry_msgs::Twist::type_hash(),
        "geometry_msgs/msg/PoseStamped" => geometry_msgs::PoseStamped::type_hash(),
        "geometry_msgs/msg/TransformStamped" => geometry_msgs::TransformStamped::type_hash(),
        "sensor_msgs/msg/Image" => sensor_msgs::Image::type_hash(),
        "sensor_msgs/msg/CameraInfo" => sensor_msgs::CameraInfo::type_hash(),
        "sensor_msgs/msg/PointCloud2" => sensor_msgs::PointCloud2::type_hash(),
        "tf2_msgs/msg/TFMessage" => tf2_msgs::TFMessage::type_hash(),
        "visualization_msgs/msg/MarkerArray" => visualization_msgs::MarkerArray::type_hash(),
        "vision_msgs/msg/Detection3DArray" => vision_msgs::Detection3DArray::type_hash(),
        other => panic!("no message {other}"),
    }
}

#[test]
fn computed_type_hashes_equal_the_ones_ros2_publishes() {
    for (type_name, expected) in PUBLISHED {
        assert_eq!(&computed(type_name), expected, "{type_name}");
    }
}

#[test]
fn the_hash_covers_referenced_types_and_field_order() {
    // PoseStamped refers to Header, Time, Pose, Point and Quaternion, sorted by name.
    let description = geometry_msgs::PoseStamped::type_description();
    let names: Vec<&str> = description
        .referenced_type_descriptions
        .iter()
        .map(|t| t.type_name)
        .collect();
    assert_eq!(
        names,
        [
            "builtin_interfaces/msg/Time",
            "geometry_msgs/msg/Point",
            "geometry_msgs/msg/Pose",
            "geometry_msgs/msg/Quaternion",
            "std_msgs/msg/Header",
        ]
    );
    // A changed field order is another type.
    let mut swapped = geometry_msgs::Point::type_description();
    swapped.type_description.fields.swap(0, 1);
    assert_ne!(swapped.type_hash(), geometry_msgs::Point::type_hash());
}
