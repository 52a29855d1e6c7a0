"""Independent readers of a fluid_node bag: decodes every message with

  - `mcap` + `mcap-ros2-support` (each .mcap part, schemas from the file), and
  - `rosbags` with its standard ROS 2 Jazzy typestore (the bag directory through metadata.yaml,
    and each bare .mcap part),

and prints one JSON object: per reader the message count per topic, the first fluid cloud's width
and field names, and each wrench topic's frame_id. A reader that fails raises: non-zero exit.

usage: read_bag.py <bag directory or .mcap file> [points topic]
"""

import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore


def parts(path: Path):
    if path.is_file():
        return [path]
    found = sorted(path.glob("*.mcap"), key=lambda p: int(p.stem.rsplit("_", 1)[-1]))
    if not found:
        raise SystemExit(f"no .mcap file in {path}")
    return found


class Tally:
    def __init__(self, points_topic):
        self.points_topic = points_topic
        self.counts = {}
        self.cloud = None
        self.wrench_frames = {}
        self.probes = {}

    def add(self, topic, msg):
        self.counts[topic] = self.counts.get(topic, 0) + 1
        if topic == self.points_topic and self.cloud is None:
            self.cloud = {
                "width": int(msg.width),
                "height": int(msg.height),
                "point_step": int(msg.point_step),
                "fields": [f.name for f in msg.fields],
                "bytes": len(msg.data),
            }
        if topic.endswith("/wrench"):
            self.wrench_frames[topic] = msg.header.frame_id
        if topic.endswith("/pressure"):
            self.probes[topic] = {"frame_id": msg.header.frame_id, "fluid_pressure": float(msg.fluid_pressure)}

    def json(self):
        return {
            "counts": self.counts,
            "cloud": self.cloud,
            "wrench_frames": self.wrench_frames,
            "probes": self.probes,
        }


def with_mcap(files, points_topic):
    t = Tally(points_topic)
    for f in files:
        with open(f, "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for _schema, channel, _message, decoded in reader.iter_decoded_messages():
                t.add(channel.topic, decoded)
    return t.json()


def with_rosbags(paths, points_topic):
    store = get_typestore(Stores.ROS2_JAZZY)
    t = Tally(points_topic)
    with AnyReader(paths, default_typestore=store) as reader:
        for conn, _stamp, raw in reader.messages():
            t.add(conn.topic, store.deserialize_cdr(raw, conn.msgtype))
    return t.json()


def main():
    path = Path(sys.argv[1])
    points = sys.argv[2] if len(sys.argv) > 2 else "/fluid_node/points"
    files = parts(path)
    out = {
        "files": [f.name for f in files],
        "mcap": with_mcap(files, points),
        # Each part on its own, as Foxglove or `ros2 bag play -s mcap file` opens it.
        "rosbags_files": [with_rosbags([f], points) for f in files],
    }
    if path.is_dir():
        out["rosbags_dir"] = with_rosbags([path], points)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
