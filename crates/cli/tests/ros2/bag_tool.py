"""Reads and writes ROS 2 bags with tools independent of placekit, for crates/cli/tests/bags.rs.

    bag_tool.py summary BAG            every message through rosbags and through mcap (JSON)
    bag_tool.py beliefs BAG TOPIC      the placekit_msgs/msg/PlaceBelief messages (JSON lines),
                                       their type built from the definition in the bag's schema
    bag_tool.py write-compressed DIR TOPIC FILE...
                                       a rosbag2 bag (MCAP storage) of CompressedImage messages
                                       holding the files' bytes, stamped 1.7e9 s + 0.1 s per frame
"""

import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
SEPARATOR = "=" * 80


def summary(bag):
    out = {"mcap": {}, "messages": []}
    with open(bag, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        out["profile"] = header.profile
        for schema, channel, message in reader.iter_messages():
            t = out["mcap"].setdefault(channel.topic, {"schema": schema.name, "encoding": schema.encoding, "count": 0})
            t["count"] += 1
    with Reader(Path(bag)) as reader:
        for conn, timestamp, raw in reader.messages():
            msg = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            m = {
                "topic": conn.topic,
                "type": conn.msgtype,
                "log_time": timestamp,
                "stamp": [msg.header.stamp.sec, msg.header.stamp.nanosec],
                "frame_id": msg.header.frame_id,
            }
            if conn.msgtype == "sensor_msgs/msg/Image":
                m.update(width=msg.width, height=msg.height, encoding=msg.encoding, step=msg.step, bytes=len(msg.data))
            elif conn.msgtype == "sensor_msgs/msg/CompressedImage":
                m.update(format=msg.format, bytes=len(msg.data))
            elif conn.msgtype == "sensor_msgs/msg/LaserScan":
                m.update(beams=len(msg.ranges), angle_min=float(msg.angle_min), angle_increment=float(msg.angle_increment), range_max=float(msg.range_max))
            out["messages"].append(m)
    print(json.dumps(out))


def beliefs(bag, topic):
    with Reader(Path(bag)) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        if not conns:
            sys.exit(f"{bag}: no topic {topic}")
        conn = conns[0]
        # The bag's own definition of the type: the text before the first dependency.
        definition = conn.msgdef.data.split(SEPARATOR)[0]
        TYPESTORE.register(get_types_from_msg(definition, conn.msgtype))
        for c, timestamp, raw in reader.messages(connections=conns):
            msg = TYPESTORE.deserialize_cdr(raw, c.msgtype)
            print(json.dumps({
                "type": c.msgtype,
                "log_time": timestamp,
                "stamp": [msg.header.stamp.sec, msg.header.stamp.nanosec],
                "frame_id": msg.header.frame_id,
                "classes": list(msg.classes),
                "frame_posterior": [float(x) for x in msg.frame_posterior],
                "posterior": [float(x) for x in msg.posterior],
                "predicted": msg.predicted,
                "filtered": msg.filtered,
            }))


def write_compressed(directory, topic, files):
    CompressedImage = TYPESTORE.types["sensor_msgs/msg/CompressedImage"]
    Header = TYPESTORE.types["std_msgs/msg/Header"]
    Time = TYPESTORE.types["builtin_interfaces/msg/Time"]
    import numpy as np

    with Writer(Path(directory), version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topic, CompressedImage.__msgtype__, typestore=TYPESTORE)
        for i, f in enumerate(files):
            ns = 1_700_000_000 * 10**9 + i * 100_000_000
            data = np.frombuffer(Path(f).read_bytes(), dtype=np.uint8)
            fmt = "png" if f.lower().endswith(".png") else "jpeg"
            msg = CompressedImage(
                header=Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="camera"),
                format=fmt,
                data=data,
            )
            writer.write(conn, ns, TYPESTORE.serialize_cdr(msg, CompressedImage.__msgtype__))


if __name__ == "__main__":
    cmd, *args = sys.argv[1:]
    if cmd == "summary":
        summary(*args)
    elif cmd == "beliefs":
        beliefs(*args)
    elif cmd == "write-compressed":
        write_compressed(args[0], args[1], args[2:])
    else:
        sys.exit(f"unknown command {cmd}")
