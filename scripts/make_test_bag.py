#!/usr/bin/python3
"""Writes a ROS1 bag from plain-text sweeps and IMU samples, with Debian's python3-rosbag and the
generated sensor_msgs classes: an independent writer for wearmap's bag reader tests.

Usage (run with /usr/bin/python3, which sees Debian's ROS modules):
  make_test_bag.py SRC OUT.bag [--layout velodyne|ouster|float64|noxyz] [--bigendian]
                   [--rows N] [--compression none|lz4|bz2] [--lidar-topic T] [--imu-topic T]
                   [--extra-cloud-topic T] [--imu-as-string] [--slices N]
                   [--src2 DIR --lidar2-topic T] [--frame F] [--frame2 F] [--imu-frame F]
                   [--tf FILE]

SRC holds
  stamps.txt     one "sec nsec" header stamp per sweep
  sweep_K.csv    header x,y,z,intensity,ring,time (time: seconds relative to the stamp; nan allowed)
  imu.csv        optional, header sec,nsec,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,cov0
                 (cov0 = orientation_covariance[0]; -1 marks "no orientation" as in sensor_msgs/Imu)

Layouts (field offsets as the drivers write them):
  velodyne  x y z float32 @0 4 8, intensity float32 @16, ring uint16 @20, time float32 @24, step 32
  ouster    x y z float32 @0 4 8, intensity float32 @16, t uint32 ns @20, reflectivity uint16 @24,
            ring uint16 @26, ambient uint16 @28, range uint32 @32, step 48
  float64   x y z float64 @0 8 16, intensity uint8 @24, ring uint16 @26, time float64 @28, step 40
  noxyz     a b c float32 @0 4 8, step 12 (a cloud the reader must reject)
  xyzi      x y z intensity float32 @0 4 8 12, step 16 (no ring, no time: Cartographer's backpack bags)
--rows N stores each sweep organized (height N) with 8 padding bytes per row.
--slices N writes each sweep as N messages of consecutive points (in time order), each stamped with
  the time of its first point and its times relative to that stamp, as a driver publishing one
  PointCloud2 per packet does.
--src2 DIR writes a second lidar's sweeps (the same files as SRC: stamps.txt, sweep_K.csv) on --lidar2-topic.
--frame / --frame2 / --imu-frame: the header frame_id of the lidar / second lidar / IMU messages.
--tf FILE writes /tf_static (tf2_msgs/TFMessage, one message at the first stamp) from lines
  "parent child x y z qx qy qz qw" (T_parent_child).
"""
import argparse
import csv
import os
import sys

import numpy as np
import genpy
import rosbag
from sensor_msgs.msg import Imu, PointCloud2, PointField
from std_msgs.msg import String

F32, F64, U8, U16, U32 = PointField.FLOAT32, PointField.FLOAT64, PointField.UINT8, PointField.UINT16, PointField.UINT32
NP = {F32: 'f4', F64: 'f8', U8: 'u1', U16: 'u2', U32: 'u4'}

LAYOUTS = {
    'velodyne': (32, [('x', 0, F32), ('y', 4, F32), ('z', 8, F32), ('intensity', 16, F32),
                      ('ring', 20, U16), ('time', 24, F32)]),
    'ouster': (48, [('x', 0, F32), ('y', 4, F32), ('z', 8, F32), ('intensity', 16, F32), ('t', 20, U32),
                    ('reflectivity', 24, U16), ('ring', 26, U16), ('ambient', 28, U16), ('range', 32, U32)]),
    'float64': (40, [('x', 0, F64), ('y', 8, F64), ('z', 16, F64), ('intensity', 24, U8), ('ring', 26, U16),
                     ('time', 28, F64)]),
    'noxyz': (12, [('a', 0, F32), ('b', 4, F32), ('c', 8, F32)]),
    'xyzi': (16, [('x', 0, F32), ('y', 4, F32), ('z', 8, F32), ('intensity', 12, F32)]),
}


def read_sweep(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in ('x', 'y', 'z', 'intensity', 'ring', 'time')}


def field_values(name, sweep):
    if name == 't':  # Ouster: nanoseconds since the stamp
        return np.round(sweep['time'] * 1e9)
    if name in sweep:
        return sweep[name]
    if name in ('a', 'b', 'c'):
        return sweep['xyz'[('a', 'b', 'c').index(name)]]
    return np.arange(len(sweep['x'])) % 1000  # reflectivity, ambient, range: filler


TF_TEXT = """geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
Header header
string child_frame_id
Transform transform
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: geometry_msgs/Transform
Vector3 translation
Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
"""


def tf_message(path, stamp):
    import genpy.dynamic
    from geometry_msgs.msg import TransformStamped
    TFMessage = genpy.dynamic.generate_dynamic('tf2_msgs/TFMessage', TF_TEXT)['tf2_msgs/TFMessage']
    msg = TFMessage()
    with open(path) as f:
        for line in f:
            if not line.strip():
                continue
            parent, child, *v = line.split()
            t = TransformStamped()
            t.header.stamp = stamp
            t.header.frame_id = parent
            t.child_frame_id = child
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = map(float, v[:3])
            r = t.transform.rotation
            r.x, r.y, r.z, r.w = map(float, v[3:7])
            msg.transforms.append(t)
    return msg


def make_cloud(sweep, stamp, layout, bigendian, rows, frame='velodyne'):
    step, fields = LAYOUTS[layout]
    n = len(sweep['x'])
    height = rows if rows else 1
    if n % height:
        sys.exit('make_test_bag: %d points do not fill %d rows' % (n, height))
    width = n // height
    pad = 8 if rows else 0
    row_step = width * step + pad
    order = '>' if bigendian else '<'
    dtype = np.dtype({'names': [f[0] for f in fields], 'formats': [order + NP[f[2]] for f in fields],
                      'offsets': [f[1] for f in fields], 'itemsize': step})
    points = np.zeros(n, dtype=dtype)
    for name, _, _ in fields:
        points[name] = field_values(name, sweep)
    data = bytearray()
    for r in range(height):
        data += points[r * width:(r + 1) * width].tobytes() + b'\xab' * pad
    msg = PointCloud2()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.height, msg.width = height, width
    msg.fields = [PointField(name=f[0], offset=f[1], datatype=f[2], count=1) for f in fields]
    msg.is_bigendian = bigendian
    msg.point_step, msg.row_step = step, row_step
    msg.data = bytes(data)
    msg.is_dense = not any(np.isnan(sweep['x']) | np.isnan(sweep['y']) | np.isnan(sweep['z']))
    return msg


def slices(sweep, stamp, n):
    """The sweep whole, or as n parts of consecutive points in time order, each stamped at its first point."""
    if n <= 0:
        return [(stamp, sweep)]
    order = np.argsort(sweep['time'], kind='stable')
    out = []
    for idx in np.array_split(order, n):
        if len(idx) == 0:
            continue
        part = {k: v[idx] for k, v in sweep.items()}
        t0 = part['time'][0]
        part['time'] = part['time'] - t0
        out.append((stamp + genpy.Duration.from_sec(float(t0)), part))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('src')
    ap.add_argument('out')
    ap.add_argument('--layout', default='velodyne', choices=sorted(LAYOUTS))
    ap.add_argument('--bigendian', action='store_true')
    ap.add_argument('--rows', type=int, default=0)
    ap.add_argument('--compression', default='none', choices=['none', 'lz4', 'bz2'])
    ap.add_argument('--lidar-topic', default='/velodyne_points')
    ap.add_argument('--imu-topic', default='/imu/data')
    ap.add_argument('--extra-cloud-topic', default='')
    ap.add_argument('--imu-as-string', action='store_true', help='write the IMU topic as std_msgs/String')
    ap.add_argument('--slices', type=int, default=0)
    ap.add_argument('--src2', default='')
    ap.add_argument('--lidar2-topic', default='/velodyne_points2')
    ap.add_argument('--frame', default='velodyne')
    ap.add_argument('--frame2', default='velodyne2')
    ap.add_argument('--imu-frame', default='imu')
    ap.add_argument('--tf', default='')
    a = ap.parse_args()

    messages = []  # (receive time, topic, message)
    for src, topic, frame in [(a.src, a.lidar_topic, a.frame)] + ([(a.src2, a.lidar2_topic, a.frame2)] if a.src2 else []):
        with open(os.path.join(src, 'stamps.txt')) as f:
            stamps = [genpy.Time(int(s), int(ns)) for s, ns in (line.split() for line in f if line.strip())]
        for k, stamp in enumerate(stamps):
            sweep = read_sweep(os.path.join(src, 'sweep_%d.csv' % k))
            for part_stamp, part in slices(sweep, stamp, a.slices):
                msg = make_cloud(part, part_stamp, a.layout, a.bigendian, a.rows, frame)
                received = part_stamp + genpy.Duration(0, 1000000)
                messages.append((received, topic, msg))
                if a.extra_cloud_topic:
                    messages.append((received, a.extra_cloud_topic, msg))
    if a.tf:
        first = min(m[0] for m in messages)
        messages.append((first, '/tf_static', tf_message(a.tf, first)))
    messages.sort(key=lambda m: m[0])  # a recorder writes in receive order
    tmp = a.out + '.tmp'
    with rosbag.Bag(tmp, 'w', compression=a.compression, chunk_threshold=64 * 1024) as bag:
        for received, topic, msg in messages:
            bag.write(topic, msg, received)
        imu_path = os.path.join(a.src, 'imu.csv')
        if os.path.exists(imu_path):
            with open(imu_path) as f:
                for r in csv.DictReader(f):
                    stamp = genpy.Time(int(r['sec']), int(r['nsec']))
                    if a.imu_as_string:
                        bag.write(a.imu_topic, String(data='not an imu'), stamp)
                        continue
                    m = Imu()
                    m.header.stamp = stamp
                    m.header.frame_id = a.imu_frame
                    m.orientation.w, m.orientation.x = float(r['qw']), float(r['qx'])
                    m.orientation.y, m.orientation.z = float(r['qy']), float(r['qz'])
                    m.orientation_covariance[0] = float(r['cov0'])
                    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = (
                        float(r['wx']), float(r['wy']), float(r['wz']))
                    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = (
                        float(r['ax']), float(r['ay']), float(r['az']))
                    bag.write(a.imu_topic, m, stamp)
    os.replace(tmp, a.out)


if __name__ == '__main__':
    main()
