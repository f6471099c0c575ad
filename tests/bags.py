"""Writing ROS 1 and ROS 2 bags of a frame, with rosbags, for the tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore

ROS1, ROS2 = get_typestore(Stores.ROS1_NOETIC), get_typestore(Stores.ROS2_HUMBLE)


def _header(ts, frame="camera"):
    Header, Time = ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    if "seq" in Header.__dataclass_fields__:
        return Header(seq=0, stamp=Time(sec=1, nanosec=0), frame_id=frame)
    return Header(stamp=Time(sec=1, nanosec=0), frame_id=frame)


def pointcloud2(ts, xyz: np.ndarray, rgb: np.ndarray, shape: tuple[int, int] | None, field="rgb"):
    """An organized (or not) PointCloud2 with x y z and packed rgb/rgba (float32)."""
    PointField = ts.types["sensor_msgs/msg/PointField"]
    h, w = shape if shape else (1, len(xyz))
    dt = np.dtype({"names": ["x", "y", "z", field], "formats": ["<f4", "<f4", "<f4", "<u4"],
                   "offsets": [0, 4, 8, 16], "itemsize": 32})
    pts = np.zeros(h * w, dtype=dt)
    pts["x"], pts["y"], pts["z"] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    c = np.clip(np.round(rgb * 255), 0, 255).astype(np.uint32)
    pts[field] = (255 << 24) | (c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]
    fields = [PointField(name=n, offset=o, datatype=7 if n in "xyz" else 7, count=1)
              for n, o in (("x", 0), ("y", 4), ("z", 8), (field, 16))]
    return ts.types["sensor_msgs/msg/PointCloud2"](
        header=_header(ts), height=h, width=w, fields=fields, is_bigendian=False, point_step=32,
        row_step=32 * w, data=np.frombuffer(pts.tobytes(), dtype=np.uint8), is_dense=False)


def write_bag(path: Path, messages: list[tuple[str, object]], ros1: bool) -> Path:
    """Write (topic, message) pairs, one message each, to a ROS 1 or ROS 2 bag."""
    ts = ROS1 if ros1 else ROS2
    if ros1:
        from rosbags.rosbag1 import Writer

        with Writer(path) as w:
            conns = {}
            for k, (topic, msg) in enumerate(messages):
                if topic not in conns:
                    conns[topic] = w.add_connection(topic, msg.__msgtype__, typestore=ts)
                w.write(conns[topic], 1_000_000_000 + k, ts.serialize_ros1(msg, msg.__msgtype__))
    else:
        from rosbags.rosbag2 import Writer

        with Writer(path, version=9) as w:
            conns = {}
            for k, (topic, msg) in enumerate(messages):
                if topic not in conns:
                    conns[topic] = w.add_connection(topic, msg.__msgtype__, typestore=ts)
                w.write(conns[topic], 1_000_000_000 + k, ts.serialize_cdr(msg, msg.__msgtype__))
    return path


def image_messages(ts, depth_mm: np.ndarray, color: np.ndarray, fx, fy, cx, cy):
    """A 16UC1 depth Image, an rgb8 Image and a CameraInfo."""
    Image, Info = ts.types["sensor_msgs/msg/Image"], ts.types["sensor_msgs/msg/CameraInfo"]
    h, w = depth_mm.shape
    depth = Image(header=_header(ts), height=h, width=w, encoding="16UC1", is_bigendian=0, step=2 * w,
                  data=np.frombuffer(depth_mm.astype("<u2").tobytes(), dtype=np.uint8))
    rgb = Image(header=_header(ts), height=h, width=w, encoding="rgb8", is_bigendian=0, step=3 * w,
                data=np.frombuffer(np.ascontiguousarray(color[..., :3]).tobytes(), dtype=np.uint8))
    ROI = ts.types["sensor_msgs/msg/RegionOfInterest"]
    k = np.array([fx, 0, cx, 0, fy, cy, 0, 0, 1], dtype=np.float64)
    names = Info.__dataclass_fields__
    kw = dict(header=_header(ts), height=h, width=w, distortion_model="plumb_bob",
              binning_x=0, binning_y=0, roi=ROI(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
    mats = {"d": np.zeros(5), "k": k, "r": np.eye(3).ravel(), "p": np.array([fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0.0])}
    for key, val in mats.items():  # ROS 1 spells them D K R P
        kw[key if key in names else key.upper()] = val
    return depth, rgb, Info(**kw)
