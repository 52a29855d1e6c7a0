"""An independent Foxglove WebSocket client for fluid_node's `foxglove.enabled` server, written from
the protocol's published spec (foxglove/ws-protocol, docs/spec.md) with the `websockets` package:

  - subprotocol `foxglove.websocket.v1`, which the official SDK's server (the node's) accepts only
    under its current name `foxglove.sdk.v1`, the same protocol (advertisements with inline
    schemas); the client offers both names and must get `foxglove.sdk.v1`;
  - the server's JSON text messages `serverInfo` and `advertise` (channels: id, topic, encoding,
    schemaName, schema, schemaEncoding);
  - the client's `subscribe` op: {"op": "subscribe", "subscriptions": [{"id", "channelId"}]};
  - the server's binary Message Data frames: opcode 0x01, subscription id (u32 LE), log time
    (u64 LE, ns), then the payload.

Payloads are decoded with mcap-ros2-support's dynamic CDR decoder, built from the `ros2msg`
schema text the server advertised: a decoder that is not the node's.

usage:
  foxglove_client.py decode URL OUT_DIR TOPIC:N...
      subscribes to each TOPIC and waits for N messages of it; writes OUT_DIR/received.json
      (channels, the decoded fields the test checks, log times) and each payload as
      OUT_DIR/<n>.bin
  foxglove_client.py stall URL SECONDS
      subscribes to every channel, then never reads again; holds the connection SECONDS
  foxglove_client.py drain URL SECONDS
      subscribes to every channel and reads (without decoding) for SECONDS, or until the server
      closes; prints the message and byte counts
"""

import json
import socket
import struct
import sys
import time
from pathlib import Path

from mcap_ros2._dynamic import generate_dynamic
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

# The protocol's spec names it foxglove.websocket.v1; the SDK's server accepts only its current
# name foxglove.sdk.v1 (or v1.1, which moves schemas into a table: not offered here).
OFFERED = ["foxglove.websocket.v1", "foxglove.sdk.v1"]
SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01


def open_connection(url, rcvbuf=None, wait=60.0):
    """Connects, retrying while the node starts (it binds before joining DDS)."""
    host, port = url.removeprefix("ws://").rsplit(":", 1)
    deadline = time.monotonic() + wait
    while True:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if rcvbuf is not None:
            # Before connect, so the window the server sees is small from the start.
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        try:
            sock.connect((host, int(port)))
            return connect(
                url,
                sock=sock,
                subprotocols=OFFERED,
                max_size=None,
                max_queue=4,
                open_timeout=10,
            )
        except OSError:
            sock.close()
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)


def read_advertisements(ws, want, wait=30.0):
    """Text messages until every topic in `want` is advertised: (serverInfo, channel id ->
    channel)."""
    channels = {}
    server_info = None
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        msg = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
        if isinstance(msg, bytes):
            continue
        m = json.loads(msg)
        if m["op"] == "serverInfo":
            server_info = m
        elif m["op"] == "advertise":
            for c in m["channels"]:
                channels[c["id"]] = c
            topics = {c["topic"] for c in channels.values()}
            if all(t in topics for t in want):
                return server_info, channels
    raise SystemExit(f"not advertised within {wait} s: {want}; got {channels}")


def every_channel(ws):
    """The channels once the cloud is advertised, and any advertised in the next half second (the
    node adds its channels one by one after its server is up)."""
    _, channels = read_advertisements(ws, ["/fluid_node/points"])
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        try:
            msg = ws.recv(timeout=0.1)
        except TimeoutError:
            continue
        if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
            for c in json.loads(msg)["channels"]:
                channels[c["id"]] = c
    return channels


def subscribe(ws, channel_ids):
    subs = [{"id": i + 1, "channelId": c} for i, c in enumerate(channel_ids)]
    ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
    return {s["id"]: s["channelId"] for s in subs}


def message_data(frame):
    if frame[0] != MESSAGE_DATA:
        return None
    sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
    return sub_id, log_time, frame[13:]


def decode_mode(url, out_dir, wanted):
    need = {t: int(n) for t, n in (w.rsplit(":", 1) for w in wanted)}
    topics = list(need)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with open_connection(url) as ws:
        if ws.subprotocol != SUBPROTOCOL:
            raise SystemExit(f"negotiated subprotocol {ws.subprotocol!r}")
        info, channels = read_advertisements(ws, topics)
        by_topic = {c["topic"]: c for c in channels.values()}
        subs = subscribe(ws, [by_topic[t]["id"] for t in topics])
        decoders = {}
        for t in topics:
            c = by_topic[t]
            if c["encoding"] != "cdr" or c["schemaEncoding"] != "ros2msg":
                raise SystemExit(f"{t}: encoding {c['encoding']}, schema {c['schemaEncoding']}")
            decoders[c["id"]] = generate_dynamic(c["schemaName"], c["schema"])[c["schemaName"]]
        received = []
        per_topic = {t: 0 for t in topics}
        deadline = time.monotonic() + 60
        while any(per_topic[t] < need[t] for t in topics):
            if time.monotonic() > deadline:
                raise SystemExit(f"messages within 60 s: {per_topic}")
            frame = ws.recv(timeout=60)
            if isinstance(frame, str):
                m = json.loads(frame)
                if m["op"] == "advertise":
                    channels.update((c["id"], c) for c in m["channels"])
                continue
            md = message_data(frame)
            if md is None:
                continue
            sub_id, log_time, payload = md
            channel = channels[subs[sub_id]]
            msg = decoders[channel["id"]](payload)
            entry = {
                "topic": channel["topic"],
                "log_time": log_time,
                "file": f"{len(received)}.bin",
            }
            if hasattr(msg, "header"):
                entry["frame_id"] = msg.header.frame_id
                entry["stamp_ns"] = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            if channel["schemaName"] == "tf2_msgs/msg/TFMessage":
                entry["child_frames"] = [t.child_frame_id for t in msg.transforms]
            if channel["schemaName"] == "sensor_msgs/msg/PointCloud2":
                entry.update(
                    width=int(msg.width),
                    height=int(msg.height),
                    point_step=int(msg.point_step),
                    fields=[[f.name, int(f.offset), int(f.datatype), int(f.count)] for f in msg.fields],
                    data_bytes=len(msg.data),
                )
            if channel["schemaName"] == "geometry_msgs/msg/WrenchStamped":
                f = msg.wrench.force
                entry["force"] = [f.x, f.y, f.z]
            (out / entry["file"]).write_bytes(payload)
            received.append(entry)
            per_topic[channel["topic"]] += 1
        listing = [
            {k: c[k] for k in ("topic", "encoding", "schemaName", "schemaEncoding")}
            for c in channels.values()
        ]
        (out / "received.json").write_text(
            json.dumps({"server": info, "channels": listing, "messages": received})
        )
    print("decode done", flush=True)


def stall_mode(url, seconds):
    # A 4 kB receive buffer and a 4-frame queue: the client stops taking data almost at once.
    ws = open_connection(url, rcvbuf=4096)
    channels = every_channel(ws)
    subscribe(ws, sorted(channels))
    print(f"stall subscribed to {len(channels)} channels", flush=True)
    # Never reads again: the socket stays open, and full, until the node exits or time is up.
    time.sleep(seconds)
    print("stall done", flush=True)


def drain_mode(url, seconds):
    with open_connection(url) as ws:
        channels = every_channel(ws)
        subscribe(ws, sorted(channels))
        print(f"drain subscribed to {len(channels)} channels", flush=True)
        n = size = 0
        end = time.monotonic() + seconds
        try:
            while time.monotonic() < end:
                try:
                    frame = ws.recv(timeout=1.0)
                except TimeoutError:
                    continue
                if isinstance(frame, bytes):
                    n += 1
                    size += len(frame)
        except ConnectionClosed:
            pass
    print(f"drain received {n} messages, {size} bytes", flush=True)


if __name__ == "__main__":
    mode, url = sys.argv[1], sys.argv[2]
    if mode == "decode":
        decode_mode(url, sys.argv[3], sys.argv[4:])
    elif mode == "stall":
        stall_mode(url, float(sys.argv[3]))
    elif mode == "drain":
        drain_mode(url, float(sys.argv[3]))
    else:
        raise SystemExit(__doc__)
