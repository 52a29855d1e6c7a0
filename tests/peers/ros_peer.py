#!/usr/bin/env python3
"""An independent ROS 2 client (Cyclone DDS, no ROS install) that checks fluid_node on the wire.

Run by tests/node_dds.rs inside a private network namespace, with the node started on the default
scene (the two-link arm). It subscribes to ~/points, a wrench, /tf and /clock, decodes and checks
them, then commands /joint_states and ~/base/pose and checks from /tf that the bodies went there and
from the wrench that it changed; last it sends bad input (NaN, jump, wrong frame, unknown joint,
out-of-order stamp) and checks the node keeps running. Prints one line per check; exit 0 = all good.
"""
import math
import os
import struct
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import float32, float64, int32, sequence, uint8, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

NODE = os.environ.get("PEER_NODE", "/fluid_node")


@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@final
@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@final
@dataclass
class PointField(IdlStruct, typename="sensor_msgs::msg::dds_::PointField_"):
    name: str
    offset: uint32
    datatype: uint8
    count: uint32


@final
@dataclass
class PointCloud2(IdlStruct, typename="sensor_msgs::msg::dds_::PointCloud2_"):
    header: Header
    height: uint32
    width: uint32
    fields: sequence[PointField]
    is_bigendian: bool
    point_step: uint32
    row_step: uint32
    data: sequence[uint8]
    is_dense: bool


@final
@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@final
@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@final
@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@final
@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@final
@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@final
@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    force: Vector3
    torque: Vector3


@final
@dataclass
class WrenchStamped(IdlStruct, typename="geometry_msgs::msg::dds_::WrenchStamped_"):
    header: Header
    wrench: Wrench


@final
@dataclass
class FluidPressure(IdlStruct, typename="sensor_msgs::msg::dds_::FluidPressure_"):
    header: Header
    fluid_pressure: float64
    variance: float64


@final
@dataclass
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3
    rotation: Quaternion


@final
@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header
    child_frame_id: str
    transform: Transform


@final
@dataclass
class TFMessage(IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: sequence[TransformStamped]


@final
@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time


@final
@dataclass
class String(IdlStruct, typename="std_msgs::msg::dds_::String_"):
    data: str


@final
@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)
RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10), XCDR1)
LATCHED = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.TransientLocal,
              Policy.History.KeepLast(1), XCDR1)
BEST_EFFORT = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(10), XCDR1)

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def stamp_s(t):
    return t.sec + t.nanosec * 1e-9


def main():
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))

    def topic(name, ty):
        return Topic(dp, "rt" + name, ty, qos=Qos(XCDR1))

    points = DataReader(dp, topic(NODE + "/points", PointCloud2), qos=BEST_EFFORT)
    wrench = DataReader(dp, topic(NODE + "/upper_arm/wrench", WrenchStamped), qos=RELIABLE)
    probe = DataReader(dp, topic(NODE + "/probes/floor/pressure", FluidPressure), qos=RELIABLE)
    tf = DataReader(dp, topic("/tf", TFMessage), qos=RELIABLE)
    clock = DataReader(dp, topic("/clock", Clock), qos=BEST_EFFORT)
    solid = DataReader(dp, topic(NODE + "/solid_points", PointCloud2), qos=BEST_EFFORT)
    tf_static = DataReader(dp, topic("/tf_static", TFMessage), qos=LATCHED)
    description = DataReader(dp, topic("/robot_description", String), qos=LATCHED)
    js_pub = DataWriter(dp, topic("/joint_states", JointState), qos=RELIABLE)
    pose_pub = DataWriter(dp, topic(NODE + "/base/pose", PoseStamped), qos=RELIABLE)

    state = {"clouds": [], "wrenches": [], "probe": [], "tf": {}, "clock": [], "solid": None, "static": None, "urdf": None}

    def pump(seconds, sim=True):
        """Receives for `seconds` of simulated time (/clock), or of wall time when sim is False;
        never more than 60 s of wall time."""
        t0 = state["clock"][-1] if state["clock"] else None
        end = time.time() + (60 if sim else seconds)
        while time.time() < end:
            if sim and t0 is not None and state["clock"] and state["clock"][-1] >= t0 + seconds:
                break
            for m in points.take(N=5):
                state["clouds"].append(m)
                state["clouds"] = state["clouds"][-2:]
            for m in wrench.take(N=100):
                state["wrenches"].append(m)
            for m in probe.take(N=100):
                state["probe"].append(m)
                state["probe"] = state["probe"][-50:]
            for m in tf.take(N=100):
                for t in m.transforms:
                    state["tf"][t.child_frame_id] = t
            for m in solid.take(N=5):
                state["solid"] = m
            for m in tf_static.take(N=5):
                state["static"] = m
            for m in description.take(N=5):
                state["urdf"] = m.data
            for m in clock.take(N=100):
                state["clock"].append(stamp_s(m.clock))
                state["clock"] = state["clock"][-50:]
            time.sleep(0.01)

    # 1. Outputs arrive and decode.
    deadline = time.time() + 30
    while time.time() < deadline and not (
        state["clouds"] and state["wrenches"] and len(state["probe"]) >= 50 and "upper_arm" in state["tf"] and len(state["clock"]) > 5
        and state["solid"] is not None and state["static"] is not None and state["urdf"] is not None
    ):
        pump(0.2, sim=False)
    check(bool(state["clouds"]), "received ~/points")
    check(bool(state["wrenches"]), "received ~/upper_arm/wrench")
    check(bool(state["probe"]), "received ~/probes/floor/pressure")
    check("upper_arm" in state["tf"], "received /tf with child upper_arm")
    check(len(state["clock"]) > 5, "received /clock")
    check(state["solid"] is not None, "received ~/solid_points")
    check(state["static"] is not None, "received /tf_static (transient local)")
    check(state["urdf"] is not None and "<robot" in state["urdf"], "received /robot_description (transient local)")
    if failures:
        return
    c = state["clouds"][-1]
    layout = [(f.name, f.offset, f.datatype, f.count) for f in c.fields]
    want = [("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1), ("speed", 12, 7, 1),
            ("vorticity", 16, 7, 1), ("density", 20, 7, 1), ("lifetime", 24, 7, 1), ("kind", 28, 6, 1)]
    check(layout == want, f"cloud field layout {layout}")
    check(c.point_step == 32 and c.row_step == 32 * c.width and c.height == 1, "point_step 32, row_step, height 1")
    check(not c.is_bigendian and len(c.data) == c.row_step and c.width > 1000, f"little-endian, {c.width} points")
    check(c.header.frame_id == "world", f"cloud frame_id '{c.header.frame_id}'")
    pts = list(struct.iter_unpack("<7fI", bytes(c.data)))
    check(all(all(math.isfinite(v) for v in p[:7]) for p in pts), "every cloud value finite")
    check(all(p[7] in (0, 1, 2) for p in pts), "fluid kinds are 0, 1 or 2")
    check(all(abs(p[1]) < 1e-6 for p in pts), "2D scene: y = 0")
    check(all(-0.05 < p[0] < 1.05 and -0.05 < p[2] < 0.65 for p in pts), "points inside the tank")
    dens = [p[5] for p in pts]
    check(800 < sum(dens) / len(dens) < 1100, f"mean density {sum(dens) / len(dens):.1f}")
    sp = list(struct.iter_unpack("<7fI", bytes(state["solid"].data)))
    check(len(sp) > 100 and all(p[7] == 3 for p in sp), f"{len(sp)} solid points, kind 3")
    st = {t.child_frame_id: t for t in state["static"].transforms}
    parents = {k: t.header.frame_id for k, t in st.items()}
    check("tank" in st and all(p == "world" for k, p in parents.items() if not k.startswith("probe_")),
          f"/tf_static in one message: {parents}")
    # Probe frames hang from their link (moved by /tf) or from the tank.
    check(parents.get("probe_floor") == "tank" and parents.get("probe_forearm") == "forearm",
          f"probe frames on /tf_static: {parents}")
    off = st["probe_forearm"].transform.translation if "probe_forearm" in st else None
    check(off is not None and abs(off.x - 0.075) < 1e-9 and abs(off.z + 0.015) < 1e-9,
          "probe_forearm sits at (0.075, 0, -0.015) in the forearm frame")
    p = state["probe"][-1]
    check(p.header.frame_id == "probe_floor" and p.variance == 0.0, f"probe frame_id '{p.header.frame_id}'")
    # The floor under 0.3 m of water: rho0 g d = 2943 Pa. Single readings swing by about 1000 Pa
    # with the arm's pressure waves, so the check is on the mean of the last (up to 50) readings.
    gauges = [m.fluid_pressure - 101325.0 for m in state["probe"]]
    gauge = sum(gauges) / len(gauges)
    check(2000.0 < gauge < 4000.0, f"floor probe's mean gauge over {len(gauges)} readings {gauge:.1f} Pa")
    w = state["wrenches"][-1]
    check(w.header.frame_id == "upper_arm", f"wrench frame_id '{w.header.frame_id}'")
    vals = [w.wrench.force.x, w.wrench.force.y, w.wrench.force.z, w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z]
    check(all(math.isfinite(v) for v in vals), "wrench finite")
    t = state["tf"]["upper_arm"]
    check(t.header.frame_id == "world" and not t.child_frame_id.startswith("/"), "tf frame ids")
    ck = state["clock"]
    check(all(b >= a for a, b in zip(ck, ck[1:])) and ck[-1] > ck[0], f"clock advancing {ck[0]:.3f} → {ck[-1]:.3f}")
    check(abs(stamp_s(c.header.stamp) - ck[-1]) < 5.0, "cloud stamp is simulated time")

    # 2. Commands: joints, then the base pose.
    before = [m.wrench.force.z for m in state["wrenches"][-200:]]
    state["wrenches"].clear()
    q1, q2 = 1.2, -0.3
    for _ in range(5):
        js_pub.write(JointState(Header(Time(0, 0), ""), ["shoulder", "elbow"], [q1, q2], [], []))
        pump(0.02)
    pump(1.5)
    t = state["tf"]["upper_arm"].transform.rotation
    angle = 2 * math.atan2(t.y, t.w)
    check(abs(t.x) < 1e-6 and abs(t.z) < 1e-6 and abs(angle - q1) < 0.02, f"upper_arm turned to shoulder {angle:.4f} (commanded {q1})")
    t = state["tf"]["forearm"].transform.rotation
    angle = 2 * math.atan2(t.y, t.w)
    check(abs(angle - (q1 + q2)) < 0.02, f"forearm at shoulder + elbow {angle:.4f} (commanded {q1 + q2})")
    after = [m.wrench.force.z for m in state["wrenches"]]
    check(bool(after) and max(abs(a - b) for a, b in zip(before[-len(after):], after)) > 1e-3,
          "wrench on upper_arm changed after the joint command")
    target = (0.45, 0.0, 0.37)
    for _ in range(5):
        pose_pub.write(PoseStamped(Header(Time(0, 0), "world"), Pose(Point(*target), Quaternion(0, 0, 0, 1))))
        pump(0.02)
    pump(1.3)
    b = state["tf"]["base"].transform.translation
    check(abs(b.x - target[0]) < 1e-4 and abs(b.z - target[2]) < 1e-4, f"base at ({b.x:.4f}, {b.z:.4f}), commanded {target}")

    # 3. Bad input: each rejected with a warning (checked by the test from the node's log);
    # the node keeps running and the base keeps its last good target.
    nan = float("nan")
    pose_pub.write(PoseStamped(Header(Time(0, 0), "world"), Pose(Point(nan, 0, 0.4), Quaternion(0, 0, 0, 1))))
    pose_pub.write(PoseStamped(Header(Time(0, 0), "map"), Pose(Point(0.3, 0, 0.4), Quaternion(0, 0, 0, 1))))
    pose_pub.write(PoseStamped(Header(Time(0, 0), "world"), Pose(Point(0.3, 0, 0.4), Quaternion(0, 0, 0, 1.1))))
    js_pub.write(JointState(Header(Time(0, 0), ""), ["no_such_joint"], [0.0], [], []))
    js_pub.write(JointState(Header(Time(100, 0), ""), ["shoulder"], [q1], [], []))
    js_pub.write(JointState(Header(Time(99, 0), ""), ["shoulder"], [q1 + 0.2], [], []))
    pump(0.5)
    b = state["tf"]["base"].transform.translation
    check(abs(b.x - target[0]) < 1e-4 and abs(b.z - target[2]) < 1e-4, "base kept its last good target")
    t = state["tf"]["upper_arm"].transform.rotation
    check(abs(2 * math.atan2(t.y, t.w) - q1) < 0.02, "out-of-order joint state dropped")
    # A jump: the base moves at pose_speed_limit, not at once.
    far = (0.6, 0.0, 0.37)
    pose_pub.write(PoseStamped(Header(Time(0, 0), "world"), Pose(Point(*far), Quaternion(0, 0, 0, 1))))
    pump(0.1)
    b = state["tf"]["base"].transform.translation
    check(b.x < far[0] - 0.01, f"jump clamped: base at x = {b.x:.4f} shortly after a jump to {far[0]}")
    n0 = state["clock"][-1]
    pump(0.3)
    check(state["clock"][-1] > n0, "node still running after bad input")


if __name__ == "__main__":
    main()
    print("peer: %d failure(s)" % len(failures), flush=True)
    sys.exit(1 if failures else 0)
