#!/usr/bin/python3
"""Regenerates fuzz/corpus/<target>/ from the real recordings in ../shared/data (small cut-downs).

usage: fuzz/make_seeds.py WEARMAP_CLI   (the built `wearmap` binary, used to re-encode the clouds)
Seeds stay < 50 KB each so the corpus stays < 2 MB.
"""
import os
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")
CORPUS = os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    assert len(data) < 50_000, (target, name, len(data))
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def cut_pcd(path, n):
    """First n points of a binary PCD (header rewritten for n points)."""
    raw = open(path, "rb").read()
    end = raw.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = raw[:end].decode()
    fields = header.split("SIZE")[1].split("\n")[0].split()
    step = sum(int(s) for s in fields)
    out = []
    for line in header.splitlines():
        key = line.split(" ")[0]
        out.append(f"{key} {n}" if key in ("WIDTH", "POINTS") else line)
    return ("\n".join(out) + "\n").encode() + raw[end:end + n * step]


def clouds(cli):
    src = cut_pcd(os.path.join(DATA, "hdl32-pair", "251370668.pcd"), 200)
    with tempfile.TemporaryDirectory() as tmp:
        base = os.path.join(tmp, "hdl32-200.pcd")
        open(base, "wb").write(src)
        put("fuzz_pcd", "hdl32-200-binary.pcd", src)

        def convert(out, *args):
            path = os.path.join(tmp, out)
            subprocess.run([cli, "convert", base, path, *args], check=True, stdout=subprocess.DEVNULL)
            return open(path, "rb").read()

        put("fuzz_pcd", "hdl32-200-ascii.pcd", convert("a.pcd", "--encoding", "ascii"))
        put("fuzz_pcd", "hdl32-200-compressed.pcd", convert("c.pcd", "--encoding", "binary_compressed"))
        put("fuzz_ply", "hdl32-200-ascii.ply", convert("a.ply", "--encoding", "ascii"))
        put("fuzz_ply", "hdl32-200-binary.ply", convert("b.ply"))
        put("fuzz_las", "hdl32-200-pdrf6.las", convert("6.las"))
        put("fuzz_las", "hdl32-200-pdrf7.las", convert("7.las", "--las-format", "7"))
        put("fuzz_las", "hdl32-200-pdrf1.las", convert("1.las", "--las-format", "1"))
        put("fuzz_las", "hdl32-200-pdrf3.las", convert("3.las", "--las-format", "3"))
        put("fuzz_kitti", "hdl32-200.bin", convert("k.bin"))
        put("fuzz_csv", "hdl32-200.csv", convert("t.csv"))
    # The two real-world 'CSV' variants of car-pair: header + commas, and bare whitespace columns.
    for name, lines in (("car_cloud400.csv", 150), ("car_cloud401.csv", 150)):
        with open(os.path.join(DATA, "car-pair", name)) as f:
            put("fuzz_csv", name, "".join(f.readline() for _ in range(lines)))


def pcap_records(path):
    raw = open(path, "rb").read()
    header, off, recs = raw[:24], 24, []
    while off + 16 <= len(raw):
        incl = struct.unpack("<I", raw[off + 8:off + 12])[0]
        recs.append(raw[off:off + 16 + incl])
        off += 16 + incl
    return header, recs


def pcaps():
    header, recs = pcap_records(os.path.join(DATA, "vlp16-indoor-static", "vlp16-50frames.pcap"))
    data = [i for i, r in enumerate(recs) if len(r) == 16 + 1248]
    pos = [i for i, r in enumerate(recs) if len(r) == 16 + 554]
    # Records 14..22 cross the 0-deg split once (azimuth wraps at record 18).
    put("fuzz_pcap", "vlp16-split.pcap", header + b"".join(recs[14:23]))
    # Two split crossings (records 16..20 and 61..65): one complete (time-gapped) sweep.
    put("fuzz_pcap", "vlp16-two-splits.pcap", header + b"".join(recs[16:21] + recs[61:66]))
    put("fuzz_pcap", "vlp16-position.pcap", header + recs[pos[0]] + b"".join(recs[data[0]:data[0] + 2]))
    # Raw payloads for the packet decoder: mode byte, then 1206-byte UDP payloads (42-byte headers cut).
    payload = [recs[i][16 + 42:] for i in range(16, 21)]
    put("fuzz_vlp16_packet", "vlp16-5packets-strongest", b"\x00" + b"".join(payload))
    put("fuzz_vlp16_packet", "vlp16-5packets-veloview-perlaser", b"\x0c" + b"".join(payload))
    dual = bytearray(b"".join(payload[:2]))
    for k in range(2):  # same bytes flagged as dual return (0x39)
        dual[k * 1206 + 1204] = 0x39
    put("fuzz_vlp16_packet", "vlp16-2packets-as-dual", b"\x02" + bytes(dual))


def ros_string(s):
    b = s.encode()
    return struct.pack("<I", len(b)) + b


def ros_header(seq, t, frame):
    return struct.pack("<III", seq, int(t), int(round((t % 1) * 1e9))) + ros_string(frame)


def pointcloud2(seq, t, pts):
    """sensor_msgs/PointCloud2 serialized (x y z intensity float32 + time float32, point_step 20)."""
    fields = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("time", 16, 7)]
    body = b"".join(struct.pack("<5f", *p, k * 1e-4) for k, p in enumerate(pts))
    msg = ros_header(seq, t, "velodyne") + struct.pack("<II", 1, len(pts)) + struct.pack("<I", len(fields))
    msg += b"".join(ros_string(n) + struct.pack("<IBI", o, d, 1) for n, o, d in fields)
    return msg + struct.pack("<BII", 0, 20, 20 * len(pts)) + struct.pack("<I", len(body)) + body + b"\x01"


def imu_msg(seq, t, yaw):
    import math
    q = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))  # x y z w
    cov = [0.0] * 9
    return (ros_header(seq, t, "imu") + struct.pack("<4d", *q) + struct.pack("<9d", *cov) +
            struct.pack("<3d", 0.01, -0.02, 0.5) + struct.pack("<9d", *cov) +
            struct.pack("<3d", 0.1, 0.0, 9.81) + struct.pack("<9d", *cov))


PC2_MD5, IMU_MD5 = "1158d486dd51d683ce2f1be655c3c181", "6a62c6daae103f4ff57a132d6f95cec2"


def hdl32_points(n):
    raw = cut_pcd(os.path.join(DATA, "hdl32-pair", "251370668.pcd"), n)
    body = raw[raw.index(b"DATA binary\n") + 12:]
    return [struct.unpack_from("<4f", body, 16 * i) for i in range(n)]


def bags():
    pts = hdl32_points(120)
    clouds = [pointcloud2(k, 100.0 + 0.1 * k, pts[60 * k:60 * k + 60]) for k in range(2)]
    imus = [imu_msg(k, 100.0 + 0.05 * k, 0.01 * k) for k in range(4)]
    put("fuzz_bag_msg", "pointcloud2-hdl32-60", b"\x00" + clouds[0])
    put("fuzz_bag_msg", "imu", b"\x01" + imus[1])
    try:
        import rosbag
        import genpy
    except ImportError:
        print("make_seeds: no python3-rosbag, bag seeds skipped", file=sys.stderr)
        return

    def pytype(md5, text):
        return type("Raw", (), {"_md5sum": md5, "_full_text": text})
    pc2 = pytype(PC2_MD5, "# sensor_msgs/PointCloud2 (definition omitted in this seed)\n")
    imu = pytype(IMU_MD5, "# sensor_msgs/Imu (definition omitted in this seed)\n")
    for compression in ("none", "bz2", "lz4"):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "seed.bag")
            with rosbag.Bag(path, "w", compression=compression) as bag:
                for k, m in enumerate(imus):
                    bag.write("/imu", ("sensor_msgs/Imu", m, IMU_MD5, imu), genpy.Time.from_sec(100.0 + 0.05 * k), raw=True)
                for k, m in enumerate(clouds):
                    bag.write("/velodyne_points", ("sensor_msgs/PointCloud2", m, PC2_MD5, pc2),
                              genpy.Time.from_sec(100.0 + 0.1 * k), raw=True)
            put("fuzz_bag", f"hdl32-2sweeps-4imu-{compression}.bag", open(path, "rb").read())


RIG = """body_frame: backpack            # the frame whose trajectory is estimated
lidars:
  - name: horizontal
    dir: lidar
    model: VLP-16
    rate_hz: 10
    T_body_sensor: {xyz: [0.0, 0.0, 0.45], rpy_deg: [0.0, 0.0, 0.0]}
  - name: vertical
    dir: lidar2
    model: VLP-16
    rate_hz: 10
    T_body_sensor: {xyz: [0.0, -0.15, 0.2], rpy_deg: [0.0, 60.0, 0.0]}
imu:
  T_body_sensor: {xyz: [0.0, -0.1, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
  roll_pitch_stddev_deg: 0.2
  heading_stddev_deg: 0.2
initial_pose:                   # optional control: pose of the body in the world at the first sweep
  xyz: [0, 0, 0]
  rpy_deg: [0, 0, 0]
"""
RIG_MIN = """lidars:
  - name: lidar
    T_body_sensor: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}
"""
REFERENCE = """distances:
  - name: Room 1 length
    value: 6.156                # metres, from the reference instrument
    between:                    # two planar surfaces, each given by an axis-aligned box in the world frame
      - {min: [0.0, 1.0, 0.5], max: [0.3, 5.0, 2.0]}
      - {min: [5.9, 1.0, 0.5], max: [6.4, 5.0, 2.0]}
  - name: Room 1 width
    value: 4.0
    between:
      - {min: [0.5, 0.0, 0.5], max: [5.5, 0.3, 2.0]}
      - {min: [0.5, 3.9, 0.5], max: [5.5, 4.2, 2.0]}
"""
IMU_Q = "t,qw,qx,qy,qz\n0.00,1,0,0,0\n0.01,0.99995,0.01,0,0\n0.02,0.9998,0.02,0,0\n"
IMU_FULL = ("t,qw,qx,qy,qz,wx,wy,wz,ax,ay,az\n"
            "1.000,1,0,0,0,0.01,-0.02,0.5,0.1,0.0,9.81\n"
            "1.005,0.99999,0,0,0.0025,0.01,-0.02,0.5,0.1,0.0,9.80\n"
            "1.010,0.99998,0,0,0.005,0.0,-0.01,0.5,0.0,0.1,9.79\n")
TUM = ("# t tx ty tz qx qy qz qw\n"
       "1305031102.175304 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
       "1305031102.211214 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n"
       "1305031102.243211 1.3160 0.6254 1.6302 0.6609 0.6199 -0.2893 -0.3086\n")
TIMES = "0.000000\n0.100012\n0.199987\n0.300050\n"
TIMES_SCI = "1.7e9\n1.7000000001e9\n1.7000000002e9\n"
RUN_ALL = """mode: scan-to-map
registration: ndt
imu: auto
imu_mode: prealign
deskew: auto
deskew_iterations: 0
min_range_m: 1.0
max_range_m: 120.0
body_box_min_m: [-0.5, -0.6, -2.0]
body_box_max_m: [0.5, 0.4, 0.3]
min_points: 200
reg_voxel_m: 0.2
ndt_resolution_m: 1.0
ndt_min_points_per_voxel: 5
ndt_neighbors: 7
max_iterations: 30
recovery_resolution_m: 2.0
local_map_radius_m: 0.0
icp_max_correspondence_m: 0.5
icp_map_voxel_m: 0.2
icp_target_radius_m: 40.0
map_voxel_m: 0.02
map_formats: las,ply
evaluate: true
eval_voxel_m: 0.05
eval_radius_m: 40.0
eval_max_correspondence_m: 0.1
health_min_fitness: 0.5
health_jump_m: 0.3
health_jump_deg: 5.0
health_imu_disagree_deg: 3.0
health_min_eigenvalue: 0.0
max_sweeps: 0
num_threads: 2
"""
RUN_MIN = "mode: scan-to-map\nregistration: ndt\nndt_resolution_m: 1.0\n"


def text():
    put("fuzz_rig", "dataset-md.yaml", RIG)
    put("fuzz_rig", "minimal.yaml", RIG_MIN)
    put("fuzz_reference", "dataset-md.yaml", REFERENCE)
    put("fuzz_imu", "orientation-only.csv", IMU_Q)
    put("fuzz_imu", "with-rates.csv", IMU_FULL)
    put("fuzz_tum", "tum-rgbd.tum", TUM)
    put("fuzz_times", "kitti.txt", TIMES)
    put("fuzz_times", "epoch.txt", TIMES_SCI)
    put("fuzz_run_config", "minimal.yaml", RUN_MIN)
    put("fuzz_run_config", "all-keys.yaml", RUN_ALL)
    cfg = os.path.join(ROOT, "data", "run.yaml")
    if os.path.exists(cfg):
        put("fuzz_run_config", "run.yaml", open(cfg, "rb").read())


if __name__ == "__main__":
    clouds(sys.argv[1])
    pcaps()
    bags()
    text()
