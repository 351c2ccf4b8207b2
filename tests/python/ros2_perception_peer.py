"""Plays a ROS 2 robot on rmw_zenoh for `mantis perception --ros2`, without mantis code.

    python ros2_perception_peer.py ENDPOINT

Publishes, as rmw_zenoh does (key `<domain>/<topic>/<DDS type>/<type hash>`, 33-byte
attachment), CDR bytes from mcap_ros2's serializer: /tf_static (base_link -> camera_link ->
camera_depth_optical_frame: 1.75 m up, looking straight down), /camera/depth/camera_info
and /camera/depth/image_raw (160x120 16UC1: a table 1.0 m below the camera, a 0.2 m block on
it). Subscribes to /mantis/objects (visualization_msgs/MarkerArray) and decodes it with
mcap_ros2's deserializer, then lists the graph's liveliness tokens. Prints one JSON object:
{"cubes": [...], "tokens": [...], "trigger": {...}, "attachment_bytes": N}; before
listing the tokens it triggers mantis's camera the way a fresh perception query does.
"""

import json
import sys
import threading
import time
import array

import cbor2
import zenoh
from zenoh.ext import z_serialize, Int64
from mcap_ros2._dynamic import generate_dynamic, serialize_dynamic

SEP = "\n" + "=" * 80 + "\n"
HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id"
VECTOR3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z"
POINT = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z"
QUATERNION = "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1"

TF_MESSAGE = SEP.join([
    "geometry_msgs/TransformStamped[] transforms",
    "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\n"
    "geometry_msgs/Transform transform",
    HEADER,
    "MSG: geometry_msgs/Transform\ngeometry_msgs/Vector3 translation\n"
    "geometry_msgs/Quaternion rotation",
    VECTOR3, QUATERNION,
])
IMAGE = SEP.join([
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
    "uint32 step\nuint8[] data",
    HEADER,
])
CAMERA_INFO = SEP.join([
    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n"
    "float64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n"
    "sensor_msgs/RegionOfInterest roi",
    HEADER,
    "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\nuint32 height\n"
    "uint32 width\nbool do_rectify",
])
MARKER_ARRAY = SEP.join([
    "visualization_msgs/Marker[] markers",
    "MSG: visualization_msgs/Marker\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\n"
    "int32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\n"
    "std_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\n"
    "geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n"
    "sensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\n"
    "string text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\n"
    "bool mesh_use_embedded_materials",
    HEADER,
    "MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    POINT, QUATERNION, VECTOR3,
    "MSG: std_msgs/ColorRGBA\nfloat32 r\nfloat32 g\nfloat32 b\nfloat32 a",
    "MSG: sensor_msgs/CompressedImage\nstd_msgs/Header header\nstring format\nuint8[] data",
    "MSG: visualization_msgs/UVCoordinate\nfloat32 u\nfloat32 v",
    "MSG: visualization_msgs/MeshFile\nstring filename\nuint8[] data",
])

# RIHS01 hashes as ROS 2 Jazzy's generated code states them (rosidl_generator_c).
HASHES = {
    "tf2_msgs::msg::dds_::TFMessage_":
        "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    "sensor_msgs::msg::dds_::Image_":
        "RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47",
    "sensor_msgs::msg::dds_::CameraInfo_":
        "RIHS01_b3dfd68ff46c9d56c80fd3bd4ed22c7a4ddce8c8348f2f59c299e73118e7e275",
}

W, H = 160, 120
F = 525.0 * W / 640
CX, CY = W / 2 - 0.5, H / 2 - 0.5
PATIENCE_S = 40.0


def key(topic, dds_type):
    return f"0/{topic.strip('/')}/{dds_type}/{HASHES.get(dds_type, '*')}"


def stamp(t):
    return {"sec": int(t), "nanosec": int((t % 1) * 1e9)}


def main():
    endpoint = sys.argv[1]
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    # Connect only: no listener (a peer listens on every interface by default) and no
    # gossip, so the test stays on the loopback endpoint it was given.
    conf.insert_json5("listen/endpoints", "[]")
    conf.insert_json5("scouting/gossip/enabled", "false")
    session = zenoh.open(conf)

    encode_tf = serialize_dynamic("tf2_msgs/msg/TFMessage", TF_MESSAGE)["tf2_msgs/msg/TFMessage"]
    encode_image = serialize_dynamic("sensor_msgs/msg/Image", IMAGE)["sensor_msgs/msg/Image"]
    encode_info = serialize_dynamic("sensor_msgs/msg/CameraInfo", CAMERA_INFO)[
        "sensor_msgs/msg/CameraInfo"]
    decode_markers = generate_dynamic("visualization_msgs/msg/MarkerArray", MARKER_ARRAY)[
        "visualization_msgs/msg/MarkerArray"]

    got = {}
    done = threading.Event()

    def on_markers(sample):
        message = decode_markers(bytes(sample.payload.to_bytes()))
        cubes = [m for m in message.markers if m.type == 1]
        if cubes and not done.is_set():
            got["cubes"] = [{
                "frame": m.header.frame_id,
                "center": [m.pose.position.x, m.pose.position.y, m.pose.position.z],
                "size": [m.scale.x, m.scale.y, m.scale.z],
            } for m in cubes]
            got["attachment_bytes"] = (
                len(sample.attachment.to_bytes()) if sample.attachment is not None else 0)
            done.set()

    subscriber = session.declare_subscriber(
        "0/mantis/objects/visualization_msgs::msg::dds_::MarkerArray_/*", on_markers)

    depth = array.array("H", (
        800 if 60 <= c < 100 and 40 <= r < 80 else 1000
        for r in range(H) for c in range(W)))
    if sys.byteorder == "big":
        depth.byteswap()
    sequence = 0
    deadline = time.monotonic() + PATIENCE_S
    while not done.is_set() and time.monotonic() < deadline:
        now = time.time()
        sequence += 1
        attachment = z_serialize((Int64(sequence), Int64(time.time_ns()), bytes(16)))
        header = {"stamp": stamp(now), "frame_id": "camera_depth_optical_frame"}
        tf = {"transforms": [
            {"header": {"stamp": stamp(now), "frame_id": "base_link"},
             "child_frame_id": "camera_link",
             "transform": {"translation": {"x": 0.0, "y": 0.0, "z": 1.75},
                           "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}},
            {"header": {"stamp": stamp(now), "frame_id": "camera_link"},
             "child_frame_id": "camera_depth_optical_frame",
             "transform": {"translation": {"x": 0.0, "y": 0.0, "z": 0.0},
                           "rotation": {"x": 1.0, "y": 0.0, "z": 0.0, "w": 0.0}}},
        ]}
        info = {"header": header, "height": H, "width": W, "distortion_model": "plumb_bob",
                "d": [0.0] * 5, "k": [F, 0.0, CX, 0.0, F, CY, 0.0, 0.0, 1.0],
                "r": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
                "p": [F, 0.0, CX, 0.0, 0.0, F, CY, 0.0, 0.0, 0.0, 1.0, 0.0],
                "binning_x": 0, "binning_y": 0,
                "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0,
                        "do_rectify": False}}
        image = {"header": header, "height": H, "width": W, "encoding": "16UC1",
                 "is_bigendian": 0, "step": 2 * W, "data": depth.tobytes()}
        session.put(key("/tf_static", "tf2_msgs::msg::dds_::TFMessage_"), encode_tf(tf),
                    attachment=attachment)
        session.put(key("/camera/depth/camera_info", "sensor_msgs::msg::dds_::CameraInfo_"),
                    encode_info(info), attachment=attachment)
        time.sleep(0.05)
        session.put(key("/camera/depth/image_raw", "sensor_msgs::msg::dds_::Image_"),
                    encode_image(image), attachment=attachment)
        done.wait(0.3)

    # A fresh perception query triggers the camera: mantis answers the trigger with the next
    # ROS 2 depth image, so keep publishing while the trigger waits.
    trigger = {}

    def ask_trigger():
        for reply in session.get("mantis/cosero/robot/camera/trigger",
                                 payload=cbor2.dumps({"resolution": None}), timeout=5.0):
            if reply.ok is not None:
                frame = cbor2.loads(reply.ok.payload.to_bytes())
                trigger["frame"] = [frame["width"], frame["height"], frame["sequence"]]
            else:
                trigger["error"] = bytes(reply.err.payload.to_bytes()).decode("utf-8", "replace")

    asking = threading.Thread(target=ask_trigger)
    asking.start()
    while asking.is_alive():
        session.put(key("/camera/depth/image_raw", "sensor_msgs::msg::dds_::Image_"),
                    encode_image(image), attachment=attachment)
        asking.join(0.2)

    tokens = sorted(str(reply.ok.key_expr) for reply in
                    session.liveliness().get("@ros2_lv/0/**", timeout=3.0) if reply.ok)
    subscriber.undeclare()
    session.close()
    print(json.dumps({"cubes": got.get("cubes", []), "tokens": tokens, "trigger": trigger,
                      "attachment_bytes": got.get("attachment_bytes", 0)}))
    return 0 if done.is_set() else 1


if __name__ == "__main__":
    sys.exit(main())
