#!/usr/bin/python3
"""Writes a balins dataset folder (a simulated sequence) as ROS1 bags in the
layouts common drivers publish, with Debian's python3-rosbag, one bag per
layout, topics as in the matching preset of configs/sensors/:

  livox1_custom    livox_ros_driver/CustomMsg   /livox/lidar, IMU /livox/imu in g
  livox2_custom    livox_ros_driver2/CustomMsg  /livox/lidar, IMU /livox/imu in g
  livox2_pc2       PointCloud2 `timestamp` float64 absolute ns, `line`; IMU in g
  ouster           PointCloud2 `t` uint32 ns relative, `ring` uint16
  velodyne         PointCloud2 `time` float32 s relative, `ring` uint16
  velodyne_end     the same, header.stamp at the sweep END, so every `time` is <= 0
  hesai            PointCloud2 `timestamp` float64 absolute s, header.stamp at the sweep END
  no_time          PointCloud2 without a time field (livox_ros_driver's layout); IMU in g

usage: write_setup_bags.py [--compression none|bz2|lz4] DATASET_DIR OUTPUT_DIR [LAYOUT...]
       -> OUTPUT_DIR/<layout>.bag (chunks uncompressed by default)
(without LAYOUTs: every layout but velodyne_end, which only the fixture
tests/data/rosbag/sim_campus_spinning.bag uses)
"""
import os
import struct
import sys

import rosbag
import rospy
from sensor_msgs.msg import Imu
from std_msgs.msg import Header

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from write_test_bags import cloud, custom_msg_class  # noqa: E402

import genpy.dynamic  # noqa: E402

STANDARD_GRAVITY = 9.80665
FLOAT32, FLOAT64, UINT8, UINT16, UINT32 = 7, 8, 2, 4, 6

# layout -> (lidar topic, imu topic, accel in g)
TOPICS = {
    "livox1_custom": ("/livox/lidar", "/livox/imu", True),
    "livox2_custom": ("/livox/lidar", "/livox/imu", True),
    "livox2_pc2": ("/livox/lidar", "/livox/imu", True),
    "ouster": ("/ouster/points", "/ouster/imu", False),
    "velodyne": ("/velodyne_points", "/imu/data", False),
    "velodyne_end": ("/velodyne_points", "/imu/data", False),
    "hesai": ("/hesai/pandar", "/imu/data", False),
    "no_time": ("/livox/lidar", "/livox/imu", True),
}


def read_imu(directory):
    with open(os.path.join(directory, "imu.csv")) as f:
        header = f.readline()
        scale = STANDARD_GRAVITY if "ax_g" in header else 1.0
        return [[float(v) for v in line.split(",")] for line in f if line.strip()], scale


def read_ply(path):
    """-> (frame_timestamp, [(x, y, z, intensity, time_offset, line, tag)]) of a balins PLY."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    props = [line.split()[2] for line in header if line.startswith("property")]
    if props != ["x", "y", "z", "intensity", "time_offset", "line", "tag"]:
        raise ValueError(path + ": properties " + str(props) + " are not the writer's")
    stamp = float([line.split()[2] for line in header if line.startswith("comment frame_timestamp")][0])
    return stamp, list(struct.iter_unpack("<fffffBB", data[end:]))


def imu_message(row, accel_divisor):
    m = Imu()
    m.header = Header(stamp=rospy.Time.from_sec(row[0]), frame_id="imu")
    m.orientation_covariance = [-1.0] + [0.0] * 8
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = row[1:4]
    a = [v / accel_divisor for v in row[4:7]]
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = a
    return m


def livox_message(cls, point_cls, stamp, points):
    m = cls()
    timebase = int(round(stamp * 1e9))
    m.header = Header(stamp=rospy.Time(timebase // 1000000000, timebase % 1000000000), frame_id="livox_frame")
    m.timebase, m.lidar_id, m.rsvd = timebase, 0, [0, 0, 0]
    m.points = []
    for x, y, z, intensity, offset, line, tag in points:
        p = point_cls()
        p.offset_time = int(round(offset * 1e9))
        p.x, p.y, p.z = x, y, z
        p.reflectivity, p.tag, p.line = int(min(intensity, 255)), tag, line
        m.points.append(p)
    m.point_num = len(m.points)
    return m


def pointcloud2(layout, stamp, points):
    """A PointCloud2 in `layout`: x y z intensity float32, then the layout's fields."""
    sweep_end = stamp + max(p[4] for p in points)
    header_time = sweep_end if layout in ("hesai", "velodyne_end") else stamp
    extra = {
        "livox2_pc2": ([("tag", 16, UINT8), ("line", 17, UINT8), ("timestamp", 18, FLOAT64)], "<BBd"),
        "ouster": ([("t", 16, UINT32), ("ring", 20, UINT16)], "<IH"),
        "velodyne": ([("ring", 16, UINT16), ("time", 18, FLOAT32)], "<Hf"),
        "velodyne_end": ([("ring", 16, UINT16), ("time", 18, FLOAT32)], "<Hf"),
        "hesai": ([("ring", 16, UINT16), ("timestamp", 18, FLOAT64)], "<Hd"),
        "no_time": ([("tag", 16, UINT8), ("line", 17, UINT8)], "<BB"),
    }[layout]
    step = 16 + struct.calcsize(extra[1])
    data = bytearray()
    for x, y, z, intensity, offset, line, tag in points:
        data += struct.pack("<ffff", x, y, z, intensity)
        values = {
            "livox2_pc2": (tag, line, (stamp + offset) * 1e9),
            "ouster": (int(round(offset * 1e9)), line),
            "velodyne": (line, offset),
            "velodyne_end": (line, stamp + offset - sweep_end),
            "hesai": (line, stamp + offset),
            "no_time": (tag, line),
        }[layout]
        data += struct.pack(extra[1], *values)
    fields = [("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32), ("intensity", 12, FLOAT32)] + extra[0]
    header = Header(stamp=rospy.Time.from_sec(header_time), frame_id="lidar")
    return cloud(header, fields, step, step * len(points), len(points), 1, data)


def write_bag(directory, out_path, layout, imu, imu_scale, livox, compression):
    lidar_topic, imu_topic, in_g = TOPICS[layout]
    accel_divisor = (STANDARD_GRAVITY if in_g else 1.0) / imu_scale
    tmp = "%s.%d.tmp" % (out_path, os.getpid())
    with open(os.path.join(directory, "lidar", "index.csv")) as f:
        files = [line.split(",")[2] for line in f.readlines()[1:] if line.strip()]
    with rosbag.Bag(tmp, "w", compression=compression) as bag:
        for row in imu:
            m = imu_message(row, accel_divisor)
            bag.write(imu_topic, m, t=m.header.stamp)
        for name in files:
            stamp, points = read_ply(os.path.join(directory, "lidar", name))
            if layout in livox:
                m = livox_message(livox[layout][0], livox[layout][1], stamp, points)
            else:
                m = pointcloud2(layout, stamp, points)
            # Recorded when the sweep is complete, as a driver publishes it.
            bag.write(lidar_topic, m, t=rospy.Time.from_sec(stamp + max(p[4] for p in points)))
    os.replace(tmp, out_path)


def main():
    args = sys.argv[1:]
    compression = "none"
    if args[:1] == ["--compression"]:
        compression, args = args[1], args[2:]
    directory, out_dir = args[0], args[1]
    layouts = args[2:] or [layout for layout in TOPICS if layout != "velodyne_end"]
    imu, imu_scale = read_imu(directory)
    livox = {}
    for layout, package in (("livox1_custom", "livox_ros_driver"), ("livox2_custom", "livox_ros_driver2")):
        cls = custom_msg_class(package)
        point = genpy.dynamic.generate_dynamic(package + "/CustomMsg", cls._full_text)[package + "/CustomPoint"]
        livox[layout] = (cls, point)
    for layout in layouts:
        write_bag(directory, os.path.join(out_dir, layout + ".bag"), layout, imu, imu_scale, livox, compression)
    print("wrote", ", ".join(layouts), "to", out_dir)


if __name__ == "__main__":
    main()
