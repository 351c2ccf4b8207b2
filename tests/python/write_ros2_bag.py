"""Writes a ROS 2 bag (MCAP, CDR) of depth frames with the `mcap-ros2-support` package.

An independent writer for mantis's ROS 2 bag reader: no mantis code, the CDR bytes come from
mcap_ros2's serializer and the message definitions below (sensor_msgs as of Jazzy).

    python write_ros2_bag.py OUT.mcap FRAME...

Each FRAME is `XYZ_FILE:WIDTH:HEIGHT:T_SECONDS`: an organized cloud as raw little-endian
float32 x, then y, then z planes (metres, camera optical frame, NaN where no reading). Per
frame, at T_SECONDS after the bag's start, it writes

- /camera/depth/camera_info  sensor_msgs/msg/CameraInfo: a pinhole least-squares fitted to
  the points (col = fx x/z + cx, row = fy y/z + cy), no distortion;
- /camera/depth/image_raw    sensor_msgs/msg/Image, 16UC1: z in whole millimetres, 0 where
  no reading;
- /camera/depth/image_float  sensor_msgs/msg/Image, 32FC1: z in metres, NaN where no reading;
- /camera/depth/points       sensor_msgs/msg/PointCloud2, organized: the points as given
  (x, y, z float32 and 4 bytes of padding per point);
- /camera/depth/points_valid sensor_msgs/msg/PointCloud2, unorganized (height 1): only the
  points with a reading.

It prints one JSON line per frame with the fitted intrinsics.
"""

import array
import json
import math
import sys

from mcap_ros2.writer import Writer

SEPARATOR = "\n" + "=" * 80 + "\n"

HEADER = """builtin_interfaces/Time stamp
string frame_id"""

IMAGE = SEPARATOR.join([
    """std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data""",
    "MSG: std_msgs/Header\n" + HEADER,
])

CAMERA_INFO = SEPARATOR.join([
    """std_msgs/Header header
uint32 height
uint32 width
string distortion_model
float64[] d
float64[9] k
float64[9] r
float64[12] p
uint32 binning_x
uint32 binning_y
sensor_msgs/RegionOfInterest roi""",
    "MSG: std_msgs/Header\n" + HEADER,
    """MSG: sensor_msgs/RegionOfInterest
uint32 x_offset
uint32 y_offset
uint32 height
uint32 width
bool do_rectify""",
])

POINT_CLOUD2 = SEPARATOR.join([
    """std_msgs/Header header
uint32 height
uint32 width
sensor_msgs/PointField[] fields
bool is_bigendian
uint32 point_step
uint32 row_step
uint8[] data
bool is_dense""",
    "MSG: std_msgs/Header\n" + HEADER,
    """MSG: sensor_msgs/PointField
uint8 INT8    = 1
uint8 UINT8   = 2
uint8 INT16   = 3
uint8 UINT16  = 4
uint8 INT32   = 5
uint8 UINT32  = 6
uint8 FLOAT32 = 7
uint8 FLOAT64 = 8
string name
uint32 offset
uint8 datatype
uint32 count""",
])

FRAME_ID = "camera_depth_optical_frame"
FLOAT32 = 7
BIG_ENDIAN = sys.byteorder == "big"


def read_planes(path, n):
    values = array.array("f")
    with open(path, "rb") as f:
        values.frombytes(f.read())
    if BIG_ENDIAN:
        values.byteswap()
    if len(values) != 3 * n:
        raise SystemExit(f"{path}: {len(values)} floats, expected {3 * n}")
    return values[:n], values[n:2 * n], values[2 * n:]


def fit_line(us, vs):
    """Least squares v = a u + b."""
    n = len(us)
    su, sv = sum(us), sum(vs)
    suu = sum(u * u for u in us)
    suv = sum(u * v for u, v in zip(us, vs))
    det = n * suu - su * su
    a = (n * suv - su * sv) / det
    return a, (sv - a * su) / n


def valid(x, y, z):
    return math.isfinite(x) and math.isfinite(y) and math.isfinite(z) and z > 0


def header(t_ns):
    return {"stamp": {"sec": t_ns // 1_000_000_000, "nanosec": t_ns % 1_000_000_000},
            "frame_id": FRAME_ID}


def main():
    out, frames = sys.argv[1], sys.argv[2:]
    start_ns = 1_700_000_000 * 1_000_000_000
    with open(out, "wb") as f:
        writer = Writer(f)
        image_schema = writer.register_msgdef("sensor_msgs/msg/Image", IMAGE)
        info_schema = writer.register_msgdef("sensor_msgs/msg/CameraInfo", CAMERA_INFO)
        cloud_schema = writer.register_msgdef("sensor_msgs/msg/PointCloud2", POINT_CLOUD2)
        for sequence, spec in enumerate(frames):
            path, width, height, t_s = spec.rsplit(":", 3)
            width, height = int(width), int(height)
            t_ns = start_ns + round(float(t_s) * 1e9)
            xs, ys, zs = read_planes(path, width * height)

            cols, rows, ux, vy = [], [], [], []
            for i in range(width * height):
                if valid(xs[i], ys[i], zs[i]):
                    ux.append(xs[i] / zs[i])
                    cols.append(i % width)
                    vy.append(ys[i] / zs[i])
                    rows.append(i // width)
            fx, cx = fit_line(ux, cols)
            fy, cy = fit_line(vy, rows)
            info = {
                "header": header(t_ns), "height": height, "width": width,
                "distortion_model": "plumb_bob", "d": [0.0] * 5,
                "k": [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
                "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                "p": [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
                "binning_x": 0, "binning_y": 0,
                "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0,
                        "do_rectify": False},
            }
            writer.write_message("/camera/depth/camera_info", info_schema, info, t_ns, t_ns,
                                 sequence)

            mm = array.array("H", (
                min(65535, round(zs[i] * 1000)) if valid(xs[i], ys[i], zs[i]) else 0
                for i in range(width * height)))
            metres = array.array("f", (
                zs[i] if valid(xs[i], ys[i], zs[i]) else math.nan
                for i in range(width * height)))
            for topic, encoding, data, size in [
                ("/camera/depth/image_raw", "16UC1", mm.tobytes(), 2),
                ("/camera/depth/image_float", "32FC1", metres.tobytes(), 4),
            ]:
                image = {"header": header(t_ns), "height": height, "width": width,
                         "encoding": encoding, "is_bigendian": int(BIG_ENDIAN),
                         "step": width * size, "data": data}
                writer.write_message(topic, image_schema, image, t_ns, t_ns, sequence)

            fields = [{"name": n, "offset": 4 * k, "datatype": FLOAT32, "count": 1}
                      for k, n in enumerate("xyz")]
            organized = array.array("f")
            kept = array.array("f")
            for i in range(width * height):
                point = (xs[i], ys[i], zs[i], 0.0)
                organized.extend(point)
                if valid(xs[i], ys[i], zs[i]):
                    kept.extend(point)
            for topic, h, w, points in [
                ("/camera/depth/points", height, width, organized),
                ("/camera/depth/points_valid", 1, len(kept) // 4, kept),
            ]:
                cloud = {"header": header(t_ns), "height": h, "width": w, "fields": fields,
                         "is_bigendian": BIG_ENDIAN, "point_step": 16, "row_step": 16 * w,
                         "data": points.tobytes(), "is_dense": topic.endswith("valid")}
                writer.write_message(topic, cloud_schema, cloud, t_ns, t_ns, sequence)
            print(json.dumps({"frame": sequence, "fx": fx, "fy": fy, "cx": cx, "cy": cy}))
        writer.finish()


if __name__ == "__main__":
    main()
