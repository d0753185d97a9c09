#!/usr/bin/env python3
"""A copy of a FoMo session folder with its IMU log changed, for experiments.

Usage: /usr/bin/python3 scripts/diagnostics/session_copy.py SRC DST [--imu-late-ms MS]
                                                            [--divide-gyro-scale]
Every file but vectornav.csv is a symlink to SRC's. --imu-late-ms adds MS to every IMU stamp (the
IMU's clock running late, as the independent world's --imu-offset-ms and tiro's
imu.time_offset_ms count it). --divide-gyro-scale divides each gyro axis by (1 + the scale-factor
error the independent world writes into metadata/generator.json), giving the gyro it would have
had without that error. Standard library only.
"""
import argparse
import json
import os


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--imu-late-ms", type=float, default=0.0)
    ap.add_argument("--divide-gyro-scale", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.dst, exist_ok=True)
    for name in os.listdir(a.src):
        target = os.path.join(a.dst, name)
        if name != "vectornav.csv" and not os.path.lexists(target):
            os.symlink(os.path.realpath(os.path.join(a.src, name)), target)
    scale = [0.0, 0.0, 0.0]
    if a.divide_gyro_scale:
        meta = os.path.join(a.src, "metadata", "generator.json")
        if not os.path.exists(meta):
            raise SystemExit(f"{meta}: not found (only the independent world writes scale errors)")
        scale = json.load(open(meta))["gyro_scale_factor"]
    late_us = round(a.imu_late_ms * 1000)
    with open(os.path.join(a.src, "vectornav.csv")) as f, \
            open(os.path.join(a.dst, "vectornav.csv"), "w") as out:
        out.write(f.readline())
        for line in f:
            c = line.rstrip("\n").split(",")
            c[0] = str(int(c[0]) + late_us)
            if a.divide_gyro_scale:
                for k in range(3):
                    c[1 + k] = "%.8f" % (float(c[1 + k]) / (1 + scale[k]))
            out.write(",".join(c) + "\n")


if __name__ == "__main__":
    main()
