#!/usr/bin/env python3
"""Along-track length error of tiro runs: for windows of --window-s seconds, every --step-s,
the horizontal chord of the estimate against the true one, minus one (in %). A bias that is in
every window (a registration that counts less motion than there was) shows as a median away
from zero; one bad event shows only in the mean.

Usage: /usr/bin/python3 scripts/diagnostics/chord_error.py RUN_DIR... [--window-s 20] [--step-s 5]
Reads RUN_DIR/aligned.csv (written by `tiro run` when it has a ground truth). Needs numpy.
"""
import argparse

import numpy as np


def chord_errors_pct(aligned_csv, window_s, step_s, min_chord_m=10.0):
    r = np.genfromtxt(aligned_csv, delimiter=",", names=True)
    t = r["t_s"] - r["t_s"][0]
    gt = np.c_[r["gt_x"], r["gt_y"]]
    est = np.c_[r["est_x"], r["est_y"]]
    errors = []
    for t0 in np.arange(0.0, t[-1] - window_s, step_s):
        i, j = np.searchsorted(t, t0), np.searchsorted(t, t0 + window_s)
        if j >= len(t):
            break
        true_m = np.linalg.norm(gt[j] - gt[i])
        if true_m > min_chord_m:  # a vehicle at rest has no length to get wrong
            errors.append(100.0 * (np.linalg.norm(est[j] - est[i]) / true_m - 1.0))
    return np.array(errors)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--window-s", type=float, default=20.0)
    p.add_argument("--step-s", type=float, default=5.0)
    args = p.parse_args()
    for run in args.runs:
        e = chord_errors_pct(run + "/aligned.csv", args.window_s, args.step_s)
        if len(e) == 0:
            print("%s: no window with a chord over 10 m" % run)
            continue
        print("%s: chord error median %+.2f %%, mean %+.2f %%, %d windows" %
              (run, np.median(e), e.mean(), len(e)))


if __name__ == "__main__":
    main()
