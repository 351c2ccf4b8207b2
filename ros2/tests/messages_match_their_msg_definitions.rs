//! Each message's fields (names, types, array sizes, nested types, in order) are those of its
//! ROS 2 `.msg` definition. The definitions below are the field lines of the `.msg` files in
//! ros2/common_interfaces (std_msgs, geometry_msgs, sensor_msgs, visualization_msgs), ros2/rcl_interfaces
//! (builtin_interfaces), ros2/geometry2 (tf2_msgs) and ros-perception/vision_msgs (version 4),
//! as of Jazzy; comments and constants left out, nested types written with their package.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ros2::msg::{
    builtin_interfaces, geometry_msgs, sensor_msgs, std_msgs, tf2_msgs, vision_msgs,
    visualization_msgs,
};
use ros2::{FieldType, Message};

/// The field type of a `.msg` type token: `float64`, `float64[9]`, `uint8[]`, `std_msgs/Header`.
fn parse_type(token: &str) -> FieldType {
    let (base, suffix) = match token.find('[') {
        Some(i) => (&token[..i], Some(&token[i + 1..token.len() - 1])),
        None => (token, None),
    };
    let element = match base {
        "int8" => FieldType::basic(2),
        "uint8" => FieldType::basic(3),
        "int16" => FieldType::basic(4),
        "uint16" => FieldType::basic(5),
        "int32" => FieldType::basic(6),
        "uint32" => FieldType::basic(7),
        "int64" => FieldType::basic(8),
        "uint64" => FieldType::basic(9),
        "float32" => FieldType::basic(10),
        "float64" => FieldType::basic(11),
        "bool" => FieldType::basic(15),
        "string" => FieldType::basic(17),
        nested => {
            let (package, name) = nested.split_once('/').expect("package/Name");
            let full: &'static str = Box::leak(format!("{package}/msg/{name}").into_boxed_str());
            FieldType::nested(full)
        }
    };
    match suffix {
        None => element,
        Some("") => element.unbounded_sequence(),
        Some(n) => element.array(n.parse().unwrap()),
    }
}

fn check<M: Message>(definition: &str) {
    let expected: Vec<(String, FieldType)> = definition
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|line| {
            let (ty, name) = line.split_once(char::is_whitespace).unwrap();
            (name.trim().to_owned(), parse_type(ty))
        })
        .collect();
    let actual: Vec<(String, FieldType)> = M::fields()
        .into_iter()
        .map(|f| (f.name.to_owned(), f.field_type))
        .collect();
    assert_eq!(actual, expected, "{}", M::TYPE_NAME);
}

#[test]
fn builtin_interfaces_and_std_msgs() {
    check::<builtin_interfaces::Time>("int32 sec\nuint32 nanosec");
    check::<builtin_interfaces::Duration>("int32 sec\nuint32 nanosec");
    check::<std_msgs::Header>("builtin_interfaces/Time stamp\nstring frame_id");
    check::<std_msgs::StringMessage>("string data");
    check::<std_msgs::ColorRGBA>("float32 r\nfloat32 g\nfloat32 b\nfloat32 a");
}

#[test]
fn geometry_msgs_and_tf2_msgs() {
    check::<geometry_msgs::Vector3>("float64 x\nfloat64 y\nfloat64 z");
    check::<geometry_msgs::Point>("float64 x\nfloat64 y\nfloat64 z");
    check::<geometry_msgs::Quaternion>("float64 x\nfloat64 y\nfloat64 z\nfloat64 w");
    check::<geometry_msgs::Pose>(
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    );
    check::<geometry_msgs::PoseStamped>("std_msgs/Header header\ngeometry_msgs/Pose pose");
    check::<geometry_msgs::PoseWithCovariance>("geometry_msgs/Pose pose\nfloat64[36] covariance");
    check::<geometry_msgs::Transform>(
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation",
    );
    check::<geometry_msgs::TransformStamped>(
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform",
    );
    check::<geometry_msgs::Twist>("geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular");
    check::<tf2_msgs::TFMessage>("geometry_msgs/TransformStamped[] transforms");
}

#[test]
fn sensor_msgs() {
    check::<sensor_msgs::Image<'_>>(
        "std_msgs/Header header
         uint32 height
         uint32 width
         string encoding
         uint8 is_bigendian
         uint32 step
         uint8[] data",
    );
    check::<sensor_msgs::RegionOfInterest>(
        "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify",
    );
    check::<sensor_msgs::CameraInfo>(
        "std_msgs/Header header
         uint32 height
         uint32 width
         string distortion_model
         float64[] d
         float64[9] k
         float64[9] r
         float64[12] p
         uint32 binning_x
         uint32 binning_y
         sensor_msgs/RegionOfInterest roi",
    );
    check::<sensor_msgs::PointField>("string name\nuint32 offset\nuint8 datatype\nuint32 count");
    check::<sensor_msgs::PointCloud2<'_>>(
        "std_msgs/Header header
         uint32 height
         uint32 width
         sensor_msgs/PointField[] fields
         bool is_bigendian
         uint32 point_step
         uint32 row_step
         uint8[] data
         bool is_dense",
    );
    check::<sensor_msgs::CompressedImage<'_>>(
        "std_msgs/Header header\nstring format\nuint8[] data",
    );
}

#[test]
fn visualization_msgs() {
    check::<visualization_msgs::UVCoordinate>("float32 u\nfloat32 v");
    check::<visualization_msgs::MeshFile<'_>>("string filename\nuint8[] data");
    check::<visualization_msgs::Marker<'_>>(
        "std_msgs/Header header
         string ns
         int32 id
         int32 type
         int32 action
         geometry_msgs/Pose pose
         geometry_msgs/Vector3 scale
         std_msgs/ColorRGBA color
         builtin_interfaces/Duration lifetime
         bool frame_locked
         geometry_msgs/Point[] points
         std_msgs/ColorRGBA[] colors
         string texture_resource
         sensor_msgs/CompressedImage texture
         visualization_msgs/UVCoordinate[] uv_coordinates
         string text
         string mesh_resource
         visualization_msgs/MeshFile mesh_file
         bool mesh_use_embedded_materials",
    );
    check::<visualization_msgs::MarkerArray<'_>>("visualization_msgs/Marker[] markers");
}

#[test]
fn vision_msgs() {
    check::<vision_msgs::ObjectHypothesis>("string class_id\nfloat64 score");
    check::<vision_msgs::ObjectHypothesisWithPose>(
        "vision_msgs/ObjectHypothesis hypothesis\ngeometry_msgs/PoseWithCovariance pose",
    );
    check::<vision_msgs::BoundingBox3D>("geometry_msgs/Pose center\ngeometry_msgs/Vector3 size");
    check::<vision_msgs::Detection3D>(
        "std_msgs/Header header
         vision_msgs/ObjectHypothesisWithPose[] results
         vision_msgs/BoundingBox3D bbox
         string id",
    );
    check::<vision_msgs::Detection3DArray>(
        "std_msgs/Header header\nvision_msgs/Detection3D[] detections",
    );
}
