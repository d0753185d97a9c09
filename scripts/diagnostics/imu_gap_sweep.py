#!/usr/bin/env python3
"""How tiro copes with IMU gaps: each session again with one 2 s gap at six places, scored
against its gapless run (KITTI t_err, 2-D).

Usage: /usr/bin/python3 scripts/diagnostics/imu_gap_sweep.py --out DIR [--tiro build/tiro]
           [--config odom.yaml] [--jobs 2] SESSION_DIR...
The places: the three 2 s windows with the largest summed gyro rate at least 10 s apart (the
hardest turns, usually the feet and crests of ramps), and 50, 90 and 130 s. A gapped copy
links everything of the session but vectornav.csv, whose rows inside the gap are dropped.
Runs already in DIR are kept. Needs numpy (Debian's python3-numpy).
"""
import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess

import numpy as np

GAP_S = 2.0
FIXED_S = [50.0, 90.0, 130.0]


def gap_starts(imu_csv):
    a = np.loadtxt(imu_csv, delimiter=",", skiprows=1)
    t_s = (a[:, 0] - a[0, 0]) * 1e-6
    rate = np.linalg.norm(a[:, 1:4], axis=1)
    n = int(round(GAP_S / np.median(np.diff(t_s))))
    csum = np.concatenate([[0.0], np.cumsum(rate)])
    score = csum[n:] - csum[:-n]
    starts = t_s[: len(score)]
    inside = (starts > 20) & (starts < t_s[-1] - 20)
    hardest = []
    for i in np.argsort(-score):
        if inside[i] and all(abs(starts[i] - h) > 10 for h in hardest):
            hardest.append(float(starts[i]))
        if len(hardest) == 3:
            break
    return hardest + [s for s in FIXED_S if s + GAP_S < t_s[-1]]


def gapped_copy(session, start_s, out):
    os.makedirs(out, exist_ok=True)
    for name in os.listdir(session):
        if name != "vectornav.csv" and not os.path.exists(os.path.join(out, name)):
            os.symlink(os.path.abspath(os.path.join(session, name)), os.path.join(out, name))
    with open(os.path.join(session, "vectornav.csv")) as f:
        header, *rows = f.read().splitlines()
    t0 = int(rows[0].split(",", 1)[0])
    lo, hi = t0 + int(start_s * 1e6), t0 + int((start_s + GAP_S) * 1e6)
    with open(os.path.join(out, "vectornav.csv"), "w") as f:
        f.write(header + "\n")
        for r in rows:
            if not lo <= int(r.split(",", 1)[0]) <= hi:
                f.write(r + "\n")


def run(args, session, run_dir):
    if not os.path.exists(os.path.join(run_dir, "summary.json")):
        cmd = [args.tiro, "run", session, "--no-report", "--threads", "1", "--out", run_dir]
        if args.config:
            cmd += ["--config", args.config]
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)["eval_2d"]["kitti_t_err_pct"]
    except (OSError, KeyError, TypeError, ValueError):
        return float("nan")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("sessions", nargs="+")
    p.add_argument("--out", required=True)
    p.add_argument("--tiro", default="build/tiro")
    p.add_argument("--config")
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    jobs = []  # (session name, gap start or None, session dir)
    for s in args.sessions:
        name = os.path.basename(os.path.normpath(s))
        jobs.append((name, None, s))
        for g in gap_starts(os.path.join(s, "vectornav.csv")):
            copy = os.path.join(args.out, "sessions", "%s_gap%03d" % (name, g))
            gapped_copy(s, g, copy)
            jobs.append((name, g, copy))
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        scores = list(pool.map(lambda j: run(args, j[2], os.path.join(
            args.out, "runs", os.path.basename(os.path.normpath(j[2])))), jobs))
    clean = {j[0]: v for j, v in zip(jobs, scores) if j[1] is None}
    gapped = [(j, v) for j, v in zip(jobs, scores) if j[1] is not None]
    print("%-24s %8s %8s %6s" % ("session", "gap at s", "KITTI 2-D", "ratio"))
    for (name, g, _), v in gapped:
        print("%-24s %8.1f %8.2f %6.2f" % (name, g, v, v / clean[name]))
    values = [v for _, v in gapped]
    ratios = [v / clean[j[0]] for j, v in gapped]
    print("gapless: " + ", ".join("%s %.2f" % kv for kv in clean.items()))
    print("median %.2f %%, median ratio %.2f, worst ratio %.2f" %
          (statistics.median(values), statistics.median(ratios), max(ratios)))


if __name__ == "__main__":
    main()
