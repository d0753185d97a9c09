#!/usr/bin/env python3
"""Load a sequence, run tiro on it, evaluate, plot: the Python module end to end.

    PYTHONPATH=build/python /usr/bin/python3 examples/notebook.py SESSION [OUT.png]

SESSION is anything `tiro run` reads (FoMo folder, ROS 2 bag, Boreas, Oxford); try
`build/tiro sim --scenario quarry --duration 60 --out /tmp/q` first.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import tiro

session = tiro.read_session(sys.argv[1])
print(f"{session.name}: {session.format}, {len(session)} scans, IMU: {session.has_imu}")
odom = tiro.Odometry("tiro" if session.has_imu else "radar-only", calibration=session.calibration)

t, poses, status = [], [], []
for kind, item in session:
    if kind == "imu":
        odom.add_imu(*item)
    elif kind == "scan":
        result = odom.add_scan(**item)
        t.append(result["t_s"])
        poses.append(result["pose"])
        status.append(result["status"])
    else:
        print("skipped:", item)
t, poses = np.array(t), np.array(poses)
print("statuses:", {s: status.count(s) for s in sorted(set(status))})

fig, (top, side) = plt.subplots(1, 2, figsize=(11, 4.5))
xyz = poses[:, :3, 3]
gt = session.ground_truth
if gt is not None:
    est = np.column_stack([t, xyz, np.tile([0, 0, 0, 1], (len(t), 1))])
    for planar in (False, True):
        e = tiro.evaluate(gt, est, align="full", planar=planar)
        print(f"{'2-D' if planar else '3-D'}: APE {e['ape_rmse_m']:.2f} m over "
              f"{e['ref_path_length_m']:.0f} m, RTE(100 m) {e['rte100_pct']} %")
    # For the plot, the estimate is moved onto the ground truth: ground-truth positions at the
    # estimate's stamps, then the best rotation about z (2-D Kabsch) and shift.
    ref = np.column_stack([np.interp(t, gt[:, 0], gt[:, k]) for k in (1, 2, 3)])
    a, b = xyz[:, :2] - xyz[:, :2].mean(0), ref[:, :2] - ref[:, :2].mean(0)
    yaw = np.arctan2((a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum(), (a * b).sum())
    R = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    xy = a @ R.T + ref[:, :2].mean(0)
    top.plot(ref[:, 0], ref[:, 1], "k--", label="ground truth")
    side.plot(t - t[0], ref[:, 2] - ref[0, 2], "k--", label="ground truth")
else:
    xy = xyz[:, :2]
top.plot(xy[:, 0], xy[:, 1], label="tiro")
side.plot(t - t[0], xyz[:, 2] - xyz[0, 2], label="tiro")
top.set(xlabel="x (m)", ylabel="y (m)", title="top view", aspect="equal")
side.set(xlabel="time (s)", ylabel="z (m)", title="height")
top.legend()
fig.tight_layout()
out = sys.argv[2] if len(sys.argv) > 2 else "tiro_notebook.png"
fig.savefig(out, dpi=110)
print("wrote", out)
