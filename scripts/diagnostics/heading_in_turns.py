#!/usr/bin/env python3
"""Where a run's heading error comes from: the turns or the straights.

Usage: /usr/bin/python3 scripts/diagnostics/heading_in_turns.py SESSION_DIR RUN_DIR [RUN_DIR...]
SESSION_DIR holds gt_6dof.txt (TUM with the true orientation); each RUN_DIR holds the
trajectory.tum of a tiro run on it. The run is cut into windows of WINDOW_S seconds; a window
whose true heading changes by more than TURN_DEG is a turn. For each run it prints the heading
error gained in the turns (also as a fraction of the heading turned through, which is what a
gyro scale-factor error gives) and in the straights. When the session's
metadata/generator.json names the gyro's scale-factor errors (the independent world writes
them), the up axis's is printed beside it. Needs numpy (Debian's python3-numpy).
"""
import json
import os
import sys

import numpy as np

from attitude_vs_truth import euler_zyx_deg, load_tum

WINDOW_S = 15.0
TURN_DEG = 20.0


def heading_rad(q):
    return np.radians(euler_zyx_deg(q)[2])  # unwrapped


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    session = sys.argv[1]
    t_gt, _, q_gt = load_tum(os.path.join(session, "gt_6dof.txt"))
    meta = os.path.join(session, "metadata", "generator.json")
    if os.path.exists(meta):
        scale = json.load(open(meta)).get("gyro_scale_factor")
        if scale:
            print("gyro scale-factor error (generator, z axis): %+.3f %%" % (100 * scale[2]))
    for run in sys.argv[2:]:
        t, _, q = load_tum(os.path.join(run, "trajectory.tum"))
        idx = np.searchsorted(t_gt, t).clip(0, len(t_gt) - 1)
        truth = heading_rad(q_gt[idx])
        error = heading_rad(q) - truth
        edges = np.searchsorted(t, np.arange(t[0], t[-1], WINDOW_S))
        turned = in_turns = in_straights = 0.0
        for i, j in zip(edges[:-1], edges[1:]):
            turn = np.degrees(truth[j] - truth[i])
            gained = np.degrees(error[j] - error[i])
            if abs(turn) > TURN_DEG:
                turned += turn
                in_turns += gained
            else:
                in_straights += gained
        share = " (%+.3f %% of the turns)" % (100 * in_turns / turned) if turned else ""
        print("%s: turned %+.0f deg; heading error gained in turns %+.2f deg%s, in straights "
              "%+.2f deg" % (run, turned, in_turns, share, in_straights))


if __name__ == "__main__":
    main()
