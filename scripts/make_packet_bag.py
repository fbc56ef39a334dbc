#!/usr/bin/python3
"""Writes the Velodyne data packets of a pcap as a ROS1 bag of velodyne_msgs/VelodyneScan messages
(as velodyne_driver records them), with Debian's python3-rosbag and message classes generated from
the message definitions (genpy.dynamic): an independent writer for wearmap's packet-bag tests.

Usage (run with /usr/bin/python3, which sees Debian's ROS modules):
  make_packet_bag.py IN.pcap OUT.bag [--port 2368] [--topic /velodyne_packets] [--per-message 38]
                     [--compression none|lz4|bz2] [--corrupt-count] [--append]

Each message holds --per-message consecutive data packets (UDP payloads of 1206 bytes to --port),
each stamped with its pcap record time; the header stamp is the last packet's, the receive time
1 ms later. --corrupt-count writes a packet count the message cannot hold into the first message.
--append adds the topic to an existing OUT.bag (a driver recording packets and points).
"""
import argparse
import os
import struct

import genpy
import genpy.dynamic
import rosbag

SCAN_TEXT = """Header header
VelodynePacket[] packets
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: velodyne_msgs/VelodynePacket
time stamp
uint8[1206] data
"""


def data_packets(path, port):
    """(record time, payload) of the UDP datagrams to `port` with 1206-byte payloads (Ethernet, IPv4)."""
    b = open(path, 'rb').read()
    magic, = struct.unpack('<I', b[:4])
    assert magic == 0xa1b2c3d4, 'little-endian microsecond pcap expected'
    at = 24
    while at + 16 <= len(b):
        sec, usec, caplen, _ = struct.unpack('<IIII', b[at:at + 16])
        rec = b[at + 16:at + 16 + caplen]
        at += 16 + caplen
        if len(rec) < 42 or rec[12:14] != b'\x08\x00' or rec[23] != 17:
            continue
        udp = 14 + 4 * (rec[14] & 0x0f)
        dst, length = struct.unpack('>HH', rec[udp + 2:udp + 6])
        if dst == port and length == 8 + 1206:
            yield genpy.Time(sec, usec * 1000), rec[udp + 8:udp + 8 + 1206]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('pcap')
    ap.add_argument('out')
    ap.add_argument('--port', type=int, default=2368)
    ap.add_argument('--topic', default='/velodyne_packets')
    ap.add_argument('--per-message', type=int, default=38)
    ap.add_argument('--compression', default='none', choices=['none', 'lz4', 'bz2'])
    ap.add_argument('--corrupt-count', action='store_true')
    ap.add_argument('--append', action='store_true')
    a = ap.parse_args()

    classes = genpy.dynamic.generate_dynamic('velodyne_msgs/VelodyneScan', SCAN_TEXT)
    Scan, Packet = classes['velodyne_msgs/VelodyneScan'], classes['velodyne_msgs/VelodynePacket']
    packets = list(data_packets(a.pcap, a.port))
    tmp = a.out + '.tmp'
    if a.append:
        os.replace(a.out, tmp)
    with rosbag.Bag(tmp, 'a' if a.append else 'w', compression=a.compression) as bag:
        for k in range(0, len(packets), a.per_message):
            group = packets[k:k + a.per_message]
            msg = Scan()
            msg.header.seq = k // a.per_message
            msg.header.stamp = group[-1][0]
            msg.header.frame_id = 'velodyne'
            msg.packets = [Packet(stamp=t, data=d) for t, d in group]
            received = group[-1][0] + genpy.Duration(0, 1000000)
            if a.corrupt_count and k == 0:
                buf = genpy.message.BytesIO() if hasattr(genpy.message, 'BytesIO') else __import__('io').BytesIO()
                msg.serialize(buf)
                raw = bytearray(buf.getvalue())
                at = 12 + 4 + len(msg.header.frame_id)  # seq, stamp, frame_id; then the packet count
                raw[at:at + 4] = struct.pack('<I', 100000)
                bag.write(a.topic, (msg._type, bytes(raw), msg._md5sum, None, Scan), received, raw=True)
                continue
            bag.write(a.topic, msg, received)
    os.replace(tmp, a.out)


if __name__ == '__main__':
    main()
