#!/usr/bin/python3
"""Reads a bag written by `balins simulate --bag` with Debian's python3-rosbag
and checks it against the dataset folder it was written from: connection
types and md5 sums (against the md5 genpy computes from the stored
definition and against the installed message classes), the compression of
every chunk, message counts (imu.csv's lines, lidar/index.csv's frames), and
every value of the first, a middle and the last IMU and LiDAR message
against imu.csv and the PLY frames, with times compared as exact rationals.
Every message is read (so every chunk is decompressed), in rosbag's time order.

usage: check_sim_bag.py DATASET_DIR BAG LAYOUT COMPRESSION [DATASET_DIR BAG LAYOUT COMPRESSION ...]
  LAYOUT: livox, velodyne or ouster; COMPRESSION: none, bz2 or lz4
  (several bags in one call: python3-rosbag's imports take a third of a second)
Prints one JSON line {BAG: {topic: {type, count, first_ns, last_ns}}} of
record times (ns as decimal strings, exact: a ROS time is whole ns) for the
caller to compare with `balins bag info`; exits 1 with the first mismatch.
"""
import json
import math
import os
import struct
import sys
from fractions import Fraction

import genpy.dynamic
import rosbag
from sensor_msgs.msg import Imu, PointCloud2

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from write_setup_bags import read_imu, read_ply  # noqa: E402
from write_test_bags import custom_msg_class  # noqa: E402

NS = Fraction(1, 10**9)
FLOAT32, UINT16, UINT32 = 7, 4, 6
# layout -> lidar topic, imu topic, lidar type, lidar frame_id, imu frame_id
LAYOUTS = {
    "livox": ("/livox/lidar", "/livox/imu", "livox_ros_driver/CustomMsg", "livox_frame", "livox_frame"),
    "velodyne": ("/velodyne_points", "/imu/data", "sensor_msgs/PointCloud2", "velodyne", "imu_link"),
    "ouster": ("/ouster/points", "/ouster/imu", "sensor_msgs/PointCloud2", "os_lidar", "os_imu"),
}


class Mismatch(Exception):
    pass


def expect(ok, what):
    if not ok:
        raise Mismatch(what)


def exact(t):
    """A ROS time or a float of seconds as an exact rational."""
    if hasattr(t, "secs"):
        return t.secs + t.nsecs * NS
    return Fraction(t)


def float32_half_step(x):
    """Half the float32 spacing at x: the largest rounding error of storing x as float32."""
    if x == 0.0:
        return Fraction(0)
    _, e = math.frexp(abs(x))  # |x| = m 2^e, m in [0.5, 1)
    return Fraction(2) ** (e - 1 - 23) / 2


def check_connections(bag, lidar_topic, imu_topic, lidar_type):
    info = bag.get_type_and_topic_info()
    expect(set(info.topics) == {lidar_topic, imu_topic}, "topics %s, expected %s and %s" %
           (sorted(info.topics), lidar_topic, imu_topic))
    expect(info.topics[imu_topic].msg_type == "sensor_msgs/Imu", "IMU type " + info.topics[imu_topic].msg_type)
    expect(info.topics[lidar_topic].msg_type == lidar_type, "LiDAR type " + info.topics[lidar_topic].msg_type)
    known = {"sensor_msgs/Imu": Imu._md5sum, "sensor_msgs/PointCloud2": PointCloud2._md5sum,
             "livox_ros_driver/CustomMsg": custom_msg_class("livox_ros_driver")._md5sum}
    for c in bag._connections.values():
        generated = genpy.dynamic.generate_dynamic(c.datatype, c.msg_def)[c.datatype]._md5sum
        expect(c.md5sum == generated, "%s: stored md5 %s, but genpy computes %s from the stored definition" %
               (c.topic, c.md5sum, generated))
        expect(c.md5sum == known[c.datatype], "%s: md5 %s, the installed %s has %s" %
               (c.topic, c.md5sum, c.datatype, known[c.datatype]))


def check_compression(bag, compression):
    found = sorted({h.compression for h in bag._chunk_headers.values()})
    expect(found == [compression], "chunk compression %s, expected %s" % (found, compression))


def add_record_time(times, topic, t):
    """times: topic -> [count, first record time ns, last ns]."""
    ns = t.secs * 10**9 + t.nsecs
    entry = times.setdefault(topic, [0, ns, ns])
    entry[0] += 1
    entry[1], entry[2] = min(entry[1], ns), max(entry[2], ns)


def check_imu(k, msg, t, row, frame_id):
    where = "IMU message %d" % k
    expect(msg.header.seq == k and msg.header.frame_id == frame_id, where + ": header " + str(msg.header))
    expect(abs(exact(msg.header.stamp) - exact(row[0])) <= NS / 2,
           where + ": stamp %s, imu.csv t %r" % (msg.header.stamp, row[0]))
    expect(t == msg.header.stamp, where + ": recorded at %s, stamped %s" % (t, msg.header.stamp))
    v = msg.angular_velocity, msg.linear_acceleration
    expect([v[0].x, v[0].y, v[0].z] == row[1:4], where + ": angular_velocity %s, imu.csv %s" % (v[0], row[1:4]))
    expect([v[1].x, v[1].y, v[1].z] == row[4:7], where + ": linear_acceleration %s, imu.csv %s" % (v[1], row[4:7]))
    expect(list(msg.orientation_covariance) == [-1.0] + [0.0] * 8, where + ": orientation_covariance not flagged unknown")


def check_livox(k, msg, stamp, points, where):
    first = min(p[4] for p in points)
    expect(msg.point_num == len(points) and len(msg.points) == len(points), where + ": point_num %d for %d points" %
           (msg.point_num, len(points)))
    # timebase: the frame timestamp, or its earliest point when that lies before it.
    expect(abs(msg.timebase * NS - exact(stamp) - min(0, exact(first))) <= NS / 2, where + ": timebase %d" % msg.timebase)
    expect(exact(msg.header.stamp) == msg.timebase * NS, where + ": header.stamp is not timebase")
    for i, (q, p) in enumerate(zip(msg.points, points)):
        x, y, z, intensity, offset, line, tag = p
        # offset_time and timebase each round to a nanosecond.
        expect(abs((msg.timebase + q.offset_time) * NS - exact(stamp) - exact(offset)) <= NS,
               where + ", point %d: offset_time %d, PLY time_offset %r" % (i, q.offset_time, offset))
        expect((q.x, q.y, q.z) == (x, y, z), where + ", point %d: xyz %s, PLY %s" % (i, (q.x, q.y, q.z), (x, y, z)))
        expect(q.reflectivity == min(255, int(math.floor(intensity + 0.5))) and q.line == line and q.tag == tag,
               where + ", point %d: reflectivity/line/tag %d/%d/%d, PLY %r/%d/%d" %
               (i, q.reflectivity, q.line, q.tag, intensity, line, tag))


def check_cloud(layout, msg, stamp, points, where):
    velodyne = layout == "velodyne"
    names = [(f.name, f.offset, f.datatype, f.count) for f in msg.fields]
    extra = [("ring", 16, UINT16, 1), ("time", 18, FLOAT32, 1)] if velodyne else [("t", 16, UINT32, 1), ("ring", 20, UINT16, 1)]
    expect(names == [(n, 4 * i, FLOAT32, 1) for i, n in enumerate("xyz")] + [("intensity", 12, FLOAT32, 1)] + extra,
           where + ": fields " + str(names))
    expect((msg.height, msg.width, msg.point_step, msg.row_step, msg.is_bigendian, msg.is_dense) ==
           (1, len(points), 22, 22 * len(points), False, True), where + ": cloud geometry")
    expect(len(msg.data) == 22 * len(points), where + ": %d data bytes" % len(msg.data))
    # Velodyne stamps the sweep's last point, Ouster its first (to the nanosecond).
    ref = max(p[4] for p in points) if velodyne else min(p[4] for p in points)
    expect(abs(exact(msg.header.stamp) - exact(stamp) - exact(ref)) <= NS / 2, where + ": header.stamp %s" % msg.header.stamp)
    fmt = "<ffffHf" if velodyne else "<ffffIH"
    for i, (values, p) in enumerate(zip(struct.iter_unpack(fmt, msg.data), points)):
        x, y, z, intensity, offset, line, _ = p
        expect(values[:4] == (x, y, z, intensity), where + ", point %d: x y z intensity %s, PLY %s" %
               (i, values[:4], p[:4]))
        ring, rel = (values[4], values[5]) if velodyne else (values[5], values[4] * NS)
        expect(ring == line, where + ", point %d: ring %d, PLY line %d" % (i, ring, line))
        # The stamp's rounding (0.5 ns) plus the field's: float32 s or whole ns.
        bound = NS / 2 + (float32_half_step(values[5]) if velodyne else NS / 2)
        expect(abs(exact(msg.header.stamp) + exact(rel) - exact(stamp) - exact(offset)) <= bound,
               where + ", point %d: time %r, PLY time_offset %r" % (i, float(rel), offset))
        expect((rel <= 0) if velodyne else (rel >= 0), where + ", point %d: time %r on the wrong side of the stamp" %
               (i, float(rel)))


def check_bag(directory, bag_path, layout, compression):
    """Checks one bag; returns {topic: {type, count, first_ns, last_ns}}."""
    lidar_topic, imu_topic, lidar_type, lidar_frame, imu_frame = LAYOUTS[layout]
    imu, _ = read_imu(directory)
    with open(os.path.join(directory, "lidar", "index.csv")) as f:
        files = [line.split(",")[2] for line in f.readlines()[1:] if line.strip()]
    bag = rosbag.Bag(bag_path)
    check_connections(bag, lidar_topic, imu_topic, lidar_type)
    check_compression(bag, compression)
    picks = {imu_topic: {0, len(imu) // 2, len(imu) - 1}, lidar_topic: {0, len(files) // 2, len(files) - 1}}
    seen = {imu_topic: -1, lidar_topic: -1}
    times = {}
    checked = 0
    for topic, raw, t in bag.read_messages(raw=True):
        add_record_time(times, topic, t)
        seen[topic] += 1
        k = seen[topic]
        if k not in picks[topic]:
            continue
        msg = raw[4]()
        msg.deserialize(raw[1])
        if topic == imu_topic:
            check_imu(k, msg, t, imu[k], imu_frame)
        else:
            where = "LiDAR message %d (%s)" % (k, files[k])
            stamp, points = read_ply(os.path.join(directory, "lidar", files[k]))
            expect(msg.header.seq == k and msg.header.frame_id == lidar_frame, where + ": header " + str(msg.header))
            last = exact(stamp) + exact(max(p[4] for p in points))
            expect(abs(exact(t) - last) <= NS / 2, where + ": recorded at %s, not when its sweep ends" % t)
            if layout == "livox":
                check_livox(k, msg, stamp, points, where)
            else:
                check_cloud(layout, msg, stamp, points, where)
        checked += 1
    bag.close()
    expect(checked == sum(len(p) for p in picks.values()), "only %d of the chosen messages were read" % checked)
    count = {topic: times.get(topic, [0])[0] for topic in (imu_topic, lidar_topic)}
    expect(count[imu_topic] == len(imu), "%d IMU messages, imu.csv has %d samples" % (count[imu_topic], len(imu)))
    expect(count[lidar_topic] == len(files), "%d LiDAR messages, index.csv has %d frames" %
           (count[lidar_topic], len(files)))
    types = {imu_topic: "sensor_msgs/Imu", lidar_topic: lidar_type}
    # Times as strings: a JSON number (a double) holds 1.7e18 ns only to 256 ns.
    return {topic: {"type": types[topic], "count": c, "first_ns": str(a), "last_ns": str(b)}
            for topic, (c, a, b) in times.items()}


def main():
    args = sys.argv[1:]
    if not args or len(args) % 4:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    out = {}
    for i in range(0, len(args), 4):
        directory, bag_path, layout, compression = args[i:i + 4]
        try:
            out[bag_path] = check_bag(directory, bag_path, layout, compression)
        except Mismatch as e:
            print("%s: %s" % (bag_path, e), file=sys.stderr)
            sys.exit(1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
