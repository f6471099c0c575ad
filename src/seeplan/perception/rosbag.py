"""Frames from ROS bags: ROS 1 (``.bag``) and ROS 2 (a folder with
``metadata.yaml``, sqlite3 or MCAP), read with the pure-Python ``rosbags``.

A frame is either a ``sensor_msgs/PointCloud2`` message (``x y z`` and
``rgb`` or ``rgba``, organized or not), or a ``sensor_msgs/Image`` depth
message (``16UC1`` millimetres or ``32FC1`` metres) with the matching
colour ``Image`` and ``sensor_msgs/CameraInfo`` of the same frame index.
Either becomes a :class:`~seeplan.perception.io.Cloud` exactly like a PCD
frame of the same points: uncalibrated, camera frame, NaN where there is no
depth.  Errors are one-line :class:`~seeplan.perception.io.PerceptionError`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from seeplan.perception.cloud import Cloud, PerceptionError

POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
IMAGE = "sensor_msgs/msg/Image"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
DEPTH_ENCODINGS = {"16UC1": 1e-3, "mono16": 1e-3, "32FC1": 1.0}
COLOUR_ENCODINGS = {"rgb8": (0, 1, 2), "bgr8": (2, 1, 0), "rgba8": (0, 1, 2), "bgra8": (2, 1, 0)}
_NP_TYPES = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}  # PointField datatypes


def is_bag(path: Path) -> bool:
    """A ROS 1 bag file or a ROS 2 bag folder."""
    return (path.is_file() and path.suffix == ".bag") or (path.is_dir() and (path / "metadata.yaml").is_file())


def _topics(reader) -> dict[str, str]:
    return {c.topic: c.msgtype for c in reader.connections}


def _listing(topics: dict[str, str]) -> str:
    clouds = sorted(t for t, m in topics.items() if m == POINTCLOUD2)
    images = sorted(t for t, m in topics.items() if m == IMAGE)
    return (f"PointCloud2 topics: {', '.join(clouds) or 'none'}; "
            f"Image topics: {', '.join(images) or 'none'}")


def _nth(reader, topic: str, index: int, source: str):
    conns = [c for c in reader.connections if c.topic == topic]
    for k, (conn, _, raw) in enumerate(reader.messages(connections=conns)):
        if k == index:
            return reader.deserialize(raw, conn.msgtype)
    raise PerceptionError(f"{source}: {topic} has no message {index} (it has {k + 1 if conns else 0})")


def cloud_from_pointcloud2(msg, source: str) -> Cloud:
    """A PointCloud2 message as a frame."""
    names = [f.name for f in msg.fields]
    if not {"x", "y", "z"} <= set(names):
        raise PerceptionError(f"{source}: PointCloud2 without x, y, z fields (has {', '.join(names)})")
    order = ">" if msg.is_bigendian else "<"
    fields = {f.name: (order + _NP_TYPES[f.datatype], f.offset) for f in msg.fields if f.datatype in _NP_TYPES}
    dtype = np.dtype({"names": list(fields), "formats": [v[0] for v in fields.values()],
                      "offsets": [v[1] for v in fields.values()], "itemsize": msg.point_step})
    n = msg.width * msg.height
    data = np.asarray(msg.data, dtype=np.uint8)
    rows = data.reshape(msg.height, msg.row_step)[:, : msg.width * msg.point_step]
    pts = np.frombuffer(np.ascontiguousarray(rows).tobytes(), dtype=dtype, count=n)
    xyz = np.stack([pts["x"], pts["y"], pts["z"]], axis=1).astype(np.float64)
    colour = "rgb" if "rgb" in fields else "rgba" if "rgba" in fields else None
    if colour is not None:
        packed = pts[colour].copy().view(order + "u4")
        rgb = np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], axis=1) / 255.0
    else:
        rgb = np.full_like(xyz, 0.5)
    shape = (msg.height, msg.width) if msg.height > 1 else None
    return Cloud(xyz, rgb, shape, None, None, source)


def cloud_from_images(depth, colour, info, source: str) -> Cloud:
    """A depth Image with its colour Image and CameraInfo as a frame."""
    if depth.encoding not in DEPTH_ENCODINGS:
        raise PerceptionError(f"{source}: depth encoding {depth.encoding!r} (expected 16UC1 or 32FC1)")
    h, w = depth.height, depth.width
    kind = "<u2" if DEPTH_ENCODINGS[depth.encoding] == 1e-3 else "<f4"
    if depth.is_bigendian:
        kind = ">" + kind[1:]
    raw = np.asarray(depth.data, dtype=np.uint8).reshape(h, depth.step)[:, : w * np.dtype(kind).itemsize]
    z = np.frombuffer(raw.tobytes(), dtype=kind).reshape(h, w).astype(np.float64) * DEPTH_ENCODINGS[depth.encoding]
    k = np.asarray(info.k if hasattr(info, "k") else info.K, dtype=np.float64).reshape(3, 3)  # ROS 1: K
    fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
    if fx <= 0 or fy <= 0:
        raise PerceptionError(f"{source}: CameraInfo without focal lengths")
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    z = np.where(np.isfinite(z) & (z > 0), z, np.nan)
    xyz = np.stack([(u - cx) / fx * z, (v - cy) / fy * z, z], axis=-1).reshape(-1, 3)
    rgb = np.full_like(xyz, 0.5)
    if colour is not None:
        if colour.encoding not in COLOUR_ENCODINGS or (colour.height, colour.width) != (h, w):
            raise PerceptionError(f"{source}: colour image {colour.encoding} {colour.width}x{colour.height} "
                                  f"does not match the {w}x{h} depth image")
        ch = 4 if colour.encoding.endswith("a8") else 3
        img = np.asarray(colour.data, dtype=np.uint8).reshape(h, colour.step)[:, : w * ch].reshape(h, w, ch)
        rgb = img[..., list(COLOUR_ENCODINGS[colour.encoding])].reshape(-1, 3) / 255.0
    return Cloud(xyz, rgb, (h, w), None, None, source)


def _image_frame(reader, topics: dict[str, str], depth_topic: str | None, index: int, source: str) -> Cloud:
    images = sorted(t for t, m in topics.items() if m == IMAGE)
    infos = sorted(t for t, m in topics.items() if m == CAMERA_INFO)
    if not infos:
        raise PerceptionError(f"{source}: Image topics without a CameraInfo topic; {_listing(topics)}")
    msgs = {t: _nth(reader, t, index, source) for t in images}
    depth = depth_topic or next((t for t in images if msgs[t].encoding in DEPTH_ENCODINGS), None)
    if depth is None:
        raise PerceptionError(f"{source}: no depth Image (16UC1 or 32FC1); {_listing(topics)}")
    colour = next((msgs[t] for t in images if msgs[t].encoding in COLOUR_ENCODINGS), None)
    return cloud_from_images(msgs[depth], colour, _nth(reader, infos[0], index, source), source)


def read_bag(path: Path, topic: str | None = None, index: int = 0) -> Cloud:
    """Message ``index`` of ``topic`` (default: the bag's only PointCloud2
    topic, else its depth Image topic) as a frame."""
    try:
        from rosbags.highlevel import AnyReader, AnyReaderError
        from rosbags.rosbag1 import ReaderError as Ros1Error
        from rosbags.rosbag2 import ReaderError as Ros2Error
    except ImportError:  # pragma: no cover
        raise PerceptionError("reading ROS bags needs rosbags: pip install 'seeplan[ros]'") from None
    source = str(path)
    if index < 0:
        raise PerceptionError(f"{source}: --index must be >= 0")
    try:
        with AnyReader([path]) as reader:
            topics = _topics(reader)
            clouds = sorted(t for t, m in topics.items() if m == POINTCLOUD2)
            if topic is not None:
                if topics.get(topic) not in (POINTCLOUD2, IMAGE):
                    raise PerceptionError(f"{source}: no PointCloud2 or Image topic {topic}; {_listing(topics)}")
                if topics[topic] == POINTCLOUD2:
                    return cloud_from_pointcloud2(_nth(reader, topic, index, source), source)
                return _image_frame(reader, topics, topic, index, source)
            if len(clouds) == 1:
                return cloud_from_pointcloud2(_nth(reader, clouds[0], index, source), source)
            if len(clouds) > 1:
                raise PerceptionError(f"{source}: several PointCloud2 topics, give --topic; {_listing(topics)}")
            if any(m == IMAGE for m in topics.values()):
                return _image_frame(reader, topics, None, index, source)
            raise PerceptionError(f"{source}: no PointCloud2 or Image topic; {_listing(topics)}")
    except (AnyReaderError, Ros1Error, Ros2Error) as e:
        raise PerceptionError(f"{source}: not a readable ROS bag ({str(e).splitlines()[0] if str(e) else e})") from None
    except (ValueError, KeyError, IndexError, TypeError, AttributeError, OSError) as e:
        if isinstance(e, PerceptionError):
            raise
        raise PerceptionError(f"{source}: cannot read the frame ({type(e).__name__}: {e})") from None
