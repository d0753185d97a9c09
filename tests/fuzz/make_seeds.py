#!/usr/bin/env python3
"""Writes small seed inputs for the fuzz harnesses (python3 standard library only).

Each seed is a valid or nearly valid file of its format, small enough for libFuzzer to mutate
quickly. scripts/fuzz.sh adds the real fixtures and a short `tiro sim` session on top.
Usage: make_seeds.py OUT_DIR   (writes OUT_DIR/<harness>/<seed>)
"""
import json
import os
import struct
import sys
import zlib


def write(out, harness, name, data):
    os.makedirs(os.path.join(out, harness), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(out, harness, name), mode) as f:
        f.write(data)


def polar_rows(azimuths, bins, t0_us=1736000000000000, dt_us=625):
    rows = []
    for a in range(azimuths):
        header = struct.pack("<QH", t0_us + a * dt_us, a * 5600 // azimuths) + b"\xff"
        rows.append(header + bytes((17 * a + 3 * b) % 256 for b in range(bins)))
    return rows


def png_gray8(rows):
    width, height = len(rows[0]), len(rows)
    raw = b"".join(b"\x00" + r for r in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def cdr_bscan(rows):
    """navtech_msgs/msg/RadarBScanMsg, little-endian CDR, alignment relative to byte 4."""
    body = bytearray()

    def align(n):
        while len(body) % n:
            body.append(0)

    def u32(v):
        align(4)
        body.extend(struct.pack("<I", v))

    def string(s):
        data = s.encode() + b"\x00"
        u32(len(data))
        body.extend(data)

    bins = len(rows[0]) - 11
    image = b"".join(r[11:] for r in rows)
    align(4)
    body.extend(struct.pack("<iI", 1736000000, 0))
    string("navtech")
    u32(len(rows))
    u32(bins)
    string("8UC1")
    body.append(0)
    u32(bins)
    u32(len(image))
    body.extend(image)
    u32(len(rows))
    align(2)
    for r in rows:
        body.extend(r[8:10])
    u32(len(rows))
    align(8)
    for r in rows:
        body.extend(struct.pack("<Q", struct.unpack("<Q", r[:8])[0] * 1000))
    return b"\x00\x01\x00\x00" + bytes(body)


class Cdr:
    """Little-endian CDR body with ROS 2's 4-byte encapsulation header."""

    def __init__(self):
        self.body = bytearray()

    def put(self, fmt, *values):
        size = struct.calcsize("<" + fmt.lstrip("0123456789")[0])
        while len(self.body) % size:
            self.body.append(0)
        self.body.extend(struct.pack("<" + fmt, *values))

    def string(self, s):
        data = s.encode() + b"\x00"
        self.put("I", len(data))
        self.body.extend(data)

    def bytes(self):
        return b"\x00\x01\x00\x00" + bytes(self.body)


def cdr_imu():
    c = Cdr()
    c.put("iI", 1736000000, 5000000)
    c.string("vectornav")
    c.put("dddd", 0, 0, 0, 1)
    c.put("9d", *([-1.0] + [0.0] * 8))
    c.put("ddd", 0.01, -0.02, 0.003)
    c.put("9d", *([0.0] * 9))
    c.put("ddd", 0.1, 0.2, 9.81)
    c.put("9d", *([0.0] * 9))
    return c.bytes()


def cdr_tf():
    c = Cdr()
    c.put("I", 2)
    for parent, child, q in (("base_link", "robosense", (0, 0, 1, 0)),
                             ("robosense", "navtech", (1, 0, 0, 0))):
        c.put("iI", 1736000000, 0)
        c.string(parent)
        c.string(child)
        c.put("ddd", 0.92, 0.007, 0.121)
        c.put("dddd", *q)
    return c.bytes()


def main():
    out = sys.argv[1]
    rows = polar_rows(azimuths=8, bins=24)
    write(out, "polar_png", "small.png", png_gray8(rows))
    write(out, "cdr", "small.cdr", cdr_bscan(rows))
    write(out, "ros2_messages", "imu.cdr", b"\x00" + cdr_imu())
    write(out, "dataset_text", "matrix.txt",
          b"\x00" + b"0.6 0.8 0 0.1\n0.8 -0.6 0 0.2\n0 0 -1 0.3\n0 0 0 1\n")
    write(out, "dataset_text", "radar_poses.csv", b"\x01" + (
        b"GPSTime,easting,northing,altitude,vel_east,vel_north,vel_up,roll,pitch,heading,"
        b"angvel_z,angvel_y,angvel_x\n"
        b"1632182400000000,1,2,3,0,0,0,0.01,0.02,1.5,0,0,0\n"
        b"1632182400250000,1.5,2,3,0,0,0,0.01,0.02,1.5,0,0,0\n"))
    write(out, "dataset_text", "radar_odometry.csv", b"\x02" + (
        b"source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw,source_radar_timestamp,"
        b"destination_radar_timestamp\n"
        b"1547131046606586,1547131046353776,-0.5,0.01,0,0,0,0.002,1547131046606586,1547131046353776\n"))
    write(out, "ros2_messages", "tf.cdr", b"\x01" + cdr_tf())
    imu = ["t,ax,ay,az,lx,ly,lz"]
    for i in range(6):
        imu.append(f"{1736000000000000 + 5000 * i},0.001,-0.002,0.0005,0.1,0.05,9.79")
    write(out, "imu_csv", "small.csv", "\n".join(imu) + "\n")
    # Trajectory harness: first byte picks the format (0 TUM, 1 KITTI, 2 Boreas).
    tum = "".join(f"{1736000000 + 0.1 * i:.6f} {i * 0.5} 0.1 0 0 0 0.0998 0.995\n" for i in range(4))
    kitti = "".join(f"1 0 0 {i} 0 1 0 0 0 0 1 0\n" for i in range(4))
    boreas = "".join(f"{1736000000000000 + 100000 * i} 1 0 0 {-i} 0 1 0 0 0 0 1 0\n" for i in range(4))
    write(out, "trajectory", "tum.txt", b"\x00" + tum.encode())
    write(out, "trajectory", "kitti.txt", b"\x01" + kitti.encode())
    write(out, "trajectory", "boreas.txt", b"\x02" + boreas.encode())
    frames = [
        {"from": "base_link", "to": "navtech", "position": {"x": 0.9, "y": 0.0, "z": 0.12},
         "orientation": {"w": 0.0, "x": 1.0, "y": 0.0, "z": 0.0}},
        {"from": "base_link", "to": "vectornav", "position": {"x": 0.1, "y": 0.0, "z": 0.3},
         "orientation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}},
    ]
    write(out, "transforms_json", "small.json", json.dumps(frames, indent=1))
    write(out, "config_yaml", "small.yaml",
          "imu:\n  static_window_s: 5\nfeatures:\n  k: 12\nregistration:\n  max_iterations: 20\n")


if __name__ == "__main__":
    main()
