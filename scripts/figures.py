#!/usr/bin/python3
"""Figures for tiro, drawn with matplotlib from the CSV files tiro writes.

  figures.py sim PICTURES_DIR          top view coloured by pitch, Cartesian scans with tilt
  figures.py run RUN_DIR               top view with scan statuses, side view, pitch/roll with 20 m
                                       segment errors, report.md
  figures.py bench BENCH_DIR           box plots, trajectories, quarry zoom, tilt/error timeline
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) if _isnum(r[k]) else r[k] for r in rows]) for k in (rows[0].keys() if rows else [])}


def _isnum(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def read_png_gray(path):
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    if img.dtype != np.uint8:
        img = np.round(img * 255).astype(np.uint8)
    return img


def polar_to_cartesian(png, bin_m=0.0438, max_range_m=100.0, pixels=800):
    """Nearest-neighbour resampling of a polar scan (rows = azimuths) to a Cartesian image."""
    enc = png[:, 8].astype(np.int64) | (png[:, 9].astype(np.int64) << 8)
    az = enc / 5600.0 * 2 * math.pi
    inten = png[:, 11:]
    half = max_range_m
    xs = np.linspace(-half, half, pixels)
    X, Y = np.meshgrid(xs, -xs)  # x forward (up in the image), y left
    R = np.hypot(X, Y)
    A = np.mod(np.arctan2(Y, X), 2 * math.pi)
    order = np.argsort(az)
    az_sorted = az[order]
    idx = np.searchsorted(az_sorted, A) % len(az_sorted)
    rows = order[idx]
    bins = np.clip((R / bin_m).astype(int), 0, inten.shape[1] - 1)
    img = inten[rows, bins].astype(float)
    img[R > max_range_m] = 0
    return img, half


def cmd_sim(pic_dir):
    terrain = read_csv(os.path.join(pic_dir, "terrain.csv"))
    truth = read_csv(os.path.join(pic_dir, "truth.csv"))
    objects = read_csv(os.path.join(pic_dir, "objects.csv"))
    fig, ax = plt.subplots(figsize=(9, 8))
    sc = ax.scatter(terrain["x"], terrain["y"], c=terrain["height_m"], s=1, cmap="gist_earth", rasterized=True)
    fig.colorbar(sc, ax=ax, label="terrain height (m)", shrink=0.7)
    if len(objects.get("x", [])):
        ax.scatter(objects["x"], objects["y"], s=np.clip(objects["radius_m"], 0.2, 30) * 2, c="k", alpha=0.5,
                   marker="o", label="objects")
    lc = ax.scatter(truth["x"], truth["y"], c=truth["pitch_deg"], cmap="coolwarm", s=3, vmin=-30, vmax=30)
    fig.colorbar(lc, ax=ax, label="pitch (deg)", shrink=0.7)
    ax.set_aspect("equal")
    ax.set_title("simulated world, trajectory coloured by pitch")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(os.path.join(pic_dir, "top_view.png"), dpi=110)
    plt.close(fig)

    fig, axs = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    axs[0].plot(truth["t_s"], truth["pitch_deg"], label="pitch")
    axs[0].plot(truth["t_s"], truth["roll_deg"], label="roll")
    axs[0].set_ylabel("deg")
    axs[0].legend()
    axs[1].plot(truth["t_s"], truth["speed_m_s"])
    axs[1].set_ylabel("speed (m/s)")
    axs[1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(pic_dir, "attitude.png"), dpi=100)
    plt.close(fig)

    scans = read_csv(os.path.join(pic_dir, "scans.csv"))
    for i in range(len(scans.get("scan", []))):
        png = read_png_gray(str(scans["png"][i]))
        img, half = polar_to_cartesian(png)
        fig, ax = plt.subplots(figsize=(7, 7))
        ax.imshow(img, cmap="inferno", extent=[-half, half, -half, half], vmin=0, vmax=160)
        ax.set_title("scan %d   roll %.1f deg   pitch %.1f deg" % (int(scans["scan"][i]), scans["roll_deg"][i],
                                                                    scans["pitch_deg"][i]))
        ax.set_xlabel("radar x, forward (m)")
        ax.set_ylabel("radar y (m)")
        fig.tight_layout()
        fig.savefig(os.path.join(pic_dir, "scan_%04d.png" % int(scans["scan"][i])), dpi=100)
        plt.close(fig)


STATUS_STYLE = {  # scan statuses marked on the track (registered scans are the plain line)
    "registered_fallback": dict(marker="^", color="tab:orange", label="fallback submap (no tilt match)"),
    "registration_failed": dict(marker="x", color="tab:red", label="registration failed (prior kept)"),
    "no_submap": dict(marker="s", color="tab:purple", label="no submap (new one started)"),
}


def read_tum(path):
    rows = np.loadtxt(path, ndmin=2)
    return rows if rows.size else np.zeros((0, 8))


def quat_roll_pitch_deg(q):
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.degrees(np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)))
    pitch = np.degrees(np.arcsin(np.clip(2 * (w * y - z * x), -1, 1)))
    return roll, pitch


def run_tracks(run_dir):
    """Per pose: t, estimate xyz (aligned when there is ground truth), ground truth xyz or None,
    roll/pitch of both, error; from aligned.csv, else from trajectory.tum alone."""
    path = os.path.join(run_dir, "aligned.csv")
    if os.path.exists(path) and os.path.getsize(path) > 100:
        al = read_csv(path)
        est = np.column_stack([al["est_x"], al["est_y"], al["est_z"]])
        gt = np.column_stack([al["gt_x"], al["gt_y"], al["gt_z"]])
        out = dict(t=al["t_s"], est=est, gt=gt, err=al["error_m"])
        if "est_pitch_deg" in al:
            out.update(est_roll=al["est_roll_deg"], est_pitch=al["est_pitch_deg"],
                       gt_roll=al["gt_roll_deg"], gt_pitch=al["gt_pitch_deg"])
        return out
    tum = read_tum(os.path.join(run_dir, "trajectory.tum"))
    roll, pitch = quat_roll_pitch_deg(tum[:, 4:8])
    return dict(t=tum[:, 0], est=tum[:, 1:4], gt=None, err=None, est_roll=roll, est_pitch=pitch)


def path_length(xyz):
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xyz, axis=0), axis=1))])


def segment_errors(tr, seg_m=20.0):
    """Consecutive seg_m segments along the ground truth: (mid time, drift in % of seg_m)."""
    s = path_length(tr["gt"])
    mids, errs = [], []
    start = 0
    for i in range(1, len(s)):
        if s[i] - s[start] >= seg_m:
            d_gt = tr["gt"][i] - tr["gt"][start]
            d_est = tr["est"][i] - tr["est"][start]
            mids.append(0.5 * (tr["t"][start] + tr["t"][i]))
            errs.append(100.0 * np.linalg.norm(d_est - d_gt) / (s[i] - s[start]))
            start = i
    return np.array(mids), np.array(errs)


def cmd_run(run_dir, gt_path=None):
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    tr = run_tracks(run_dir)
    t0 = tr["t"][0] if len(tr["t"]) else 0.0
    title = "%s on %s" % (summary["method"], summary["sequence"])

    # 1. Top view, coloured by error, with the scans that did not register normally.
    fig, ax = plt.subplots(figsize=(8, 7))
    if tr["gt"] is not None:
        ax.plot(tr["gt"][:, 0], tr["gt"][:, 1], "k-", lw=1.2, label="ground truth")
        sc = ax.scatter(tr["est"][:, 0], tr["est"][:, 1], c=tr["err"], cmap="viridis", s=4,
                        label=summary["method"])
        fig.colorbar(sc, ax=ax, label="position error after alignment (m)")
    else:
        ax.plot(tr["est"][:, 0], tr["est"][:, 1], "-", label=summary["method"])
    diag = read_csv(os.path.join(run_dir, "diagnostics.csv"))
    if len(tr["t"]) and len(diag.get("t_s", [])):
        idx = np.clip(np.searchsorted(tr["t"], diag["t_s"]), 0, len(tr["t"]) - 1)
        for status, style in STATUS_STYLE.items():
            sel = idx[diag["status"] == status]
            if len(sel):
                ax.scatter(tr["est"][sel, 0], tr["est"][sel, 1], s=30, zorder=3,
                           **dict(style, label="%s: %d" % (style["label"], len(sel))))
    skipped_path = os.path.join(run_dir, "skipped.csv")
    if os.path.exists(skipped_path) and len(tr["t"]):
        sk = read_csv(skipped_path)
        if len(sk.get("scan", [])):
            after = np.nan_to_num(np.array(sk["after_t_s"], dtype=float), nan=tr["t"][0])
            idx = np.clip(np.searchsorted(tr["t"], after), 0, len(tr["t"]) - 1)
            ax.scatter(tr["est"][idx, 0], tr["est"][idx, 1], marker="X", s=60, c="k", zorder=4,
                       label="skipped scan (unreadable or out of order): %d" % len(idx))
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    ax.set_title("%s: RTE(100 m) %.2f %%, APE %.2f m" % (
        title, summary.get("rte100_pct") or float("nan"), summary.get("ape_rmse_m") or float("nan")))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "trajectory.png"), dpi=110)
    plt.close(fig)

    # 2. Side view: height against distance travelled.
    fig, ax = plt.subplots(figsize=(10, 3.8))
    if tr["gt"] is not None:
        d = path_length(tr["gt"][:, :2])
        ax.plot(d, tr["gt"][:, 2], "k-", lw=1.2, label="ground truth")
        ax.plot(d, tr["est"][:, 2], "-", label=summary["method"] + " (3-D kabsch alignment, as scored)")
        ax.set_xlabel("horizontal distance along the ground truth (m)")
    else:
        ax.plot(path_length(tr["est"][:, :2]), tr["est"][:, 2], "-", label=summary["method"])
        ax.set_xlabel("horizontal distance travelled (m)")
    ax.set_ylabel("height (m)")
    ax.set_title("side view: " + title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "side_view.png"), dpi=110)
    plt.close(fig)

    # 3. Pitch and roll against time, each 20 m segment's error under them (the paper's figure).
    has_gt = tr["gt"] is not None
    fig, axs = plt.subplots(3 if has_gt else 2, 1, figsize=(10, 7 if has_gt else 5), sharex=True)
    for ax, key, name in ((axs[0], "pitch", "pitch"), (axs[1], "roll", "roll")):
        if "est_" + key in tr:
            ax.plot(tr["t"] - t0, tr["est_" + key], label=summary["method"])
        if tr.get("gt_" + key) is not None and np.isfinite(tr["gt_" + key]).any():
            ax.plot(tr["t"] - t0, tr["gt_" + key], "k--", lw=1, label="ground truth")
        ax.set_ylabel(name + " (deg)")
        ax.legend(fontsize=8, loc="upper right")
    if has_gt:
        mids, errs = segment_errors(tr)
        if len(mids):
            width = 0.8 * np.min(np.diff(mids)) if len(mids) > 1 else 5.0
            axs[2].bar(mids - t0, errs, width=width, color="tab:gray")
        axs[2].set_ylabel("20 m segment error (%)")
    axs[-1].set_xlabel("time (s)")
    axs[0].set_title("attitude and error: " + title)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "attitude.png"), dpi=110)
    plt.close(fig)

    with open(os.path.join(run_dir, "report.md"), "w") as f:
        f.write("# tiro run: %s\n\n" % title)
        f.write("![trajectory](trajectory.png)\n\n![side view](side_view.png)\n\n"
                "![attitude](attitude.png)\n\n| metric | value |\n|---|---|\n")
        for k in ["scans", "registration_failures", "no_submap_scans", "skipped_scans", "rte100_pct",
                  "rte100_2d_pct", "kitti_t_err_pct", "kitti_r_err_deg_per_100m", "ape_rmse_m",
                  "ape_rmse_2d_m", "final_error_m", "median_ms_per_scan", "p99_ms_per_scan",
                  "decode_ms_median", "peak_rss_mb"]:
            v = summary.get(k)
            f.write("| %s | %s |\n" % (k, ("%.3f" % v) if isinstance(v, float) else v))
        for w in summary.get("warnings", []):
            f.write("\n- warning: %s" % w)
        f.write("\n")


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    cmd = sys.argv[1]
    if cmd == "sim":
        cmd_sim(sys.argv[2])
    elif cmd == "run":
        cmd_run(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
    elif cmd == "bench":
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import bench_figures
        bench_figures.main(sys.argv[2])
    else:
        print(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
