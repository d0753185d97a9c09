#!/usr/bin/env python3
"""Roll, pitch, heading and height of a tiro run against a session's 6-DoF ground truth.

Usage: /usr/bin/python3 scripts/diagnostics/attitude_vs_truth.py RUN_DIR SESSION_DIR [BIN_S]
RUN_DIR holds trajectory.tum (base_link poses); SESSION_DIR holds gt_6dof.txt (TUM with the
true orientation, as tiro sim and the independent world write it). Prints the mean and std of
the roll/pitch error while moving, the height drift, and with BIN_S a time series in bins of
that many seconds (pitch, roll and heading error, true pitch, speed, height error).
Needs numpy (Debian's python3-numpy).
"""
import sys

import numpy as np


def load_tum(path):
    a = np.loadtxt(path)
    return a[:, 0], a[:, 1:4], a[:, 4:8]


def euler_zyx_deg(q):
    x, y, z, w = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.degrees(roll), np.degrees(pitch), np.degrees(np.unwrap(yaw))


def main():
    run, session = sys.argv[1], sys.argv[2]
    t_est, p_est, q_est = load_tum(run + "/trajectory.tum")
    t_gt, p_gt, q_gt = load_tum(session + "/gt_6dof.txt")
    idx = np.searchsorted(t_gt, t_est).clip(1, len(t_gt) - 1)
    p_gt, q_gt = p_gt[idx], q_gt[idx]
    r_e, p_e, y_e = euler_zyx_deg(q_est)
    r_g, p_g, y_g = euler_zyx_deg(q_gt)
    step = np.linalg.norm(np.diff(p_gt, axis=0), axis=1)
    moving = np.concatenate([[False], step > 0.05])
    speed = np.concatenate([[0], step / np.diff(t_est)])
    d_roll, d_pitch = r_e - r_g, p_e - p_g
    d_yaw = (y_e - y_g) - (y_e - y_g)[0]
    z_err = (p_est[:, 2] - p_est[0, 2]) - (p_gt[:, 2] - p_gt[0, 2])
    print(f"moving: roll error {d_roll[moving].mean():+.3f} +- {d_roll[moving].std():.3f} deg, "
          f"pitch error {d_pitch[moving].mean():+.3f} +- {d_pitch[moving].std():.3f} deg")
    print(f"height: estimate spans {np.ptp(p_est[:, 2]):.2f} m, truth {np.ptp(p_gt[:, 2]):.2f} m; "
          f"error at the end {z_err[-1]:+.2f} m after {step.sum():.0f} m; heading error at the end "
          f"{d_yaw[-1]:+.2f} deg")
    if len(sys.argv) > 3:
        bin_s = float(sys.argv[3])
        for t0 in np.arange(t_est[0], t_est[-1], bin_s):
            m = (t_est >= t0) & (t_est < t0 + bin_s)
            print(f"  t {t0 - t_est[0]:7.1f} s: pitch {d_pitch[m].mean():+.3f} roll "
                  f"{d_roll[m].mean():+.3f} heading {d_yaw[m].mean():+.3f} deg | true pitch "
                  f"{p_g[m].mean():+.2f} deg, speed {speed[m].mean():.2f} m/s, height error "
                  f"{z_err[m][-1]:+.2f} m")


if __name__ == "__main__":
    main()
