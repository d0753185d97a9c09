#!/usr/bin/python3
"""Figures for tiro, drawn with matplotlib from the CSV files tiro writes.

  figures.py sim PICTURES_DIR          top view coloured by pitch, Cartesian scans with tilt
  figures.py run RUN_DIR [GT_TUM]      trajectory over ground truth coloured by error, report.md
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


def cmd_run(run_dir, gt_path=None):
    al = read_csv(os.path.join(run_dir, "aligned.csv"))
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    fig, ax = plt.subplots(figsize=(8, 7))
    ax.plot(al["gt_x"], al["gt_y"], "k-", lw=1.2, label="ground truth")
    sc = ax.scatter(al["est_x"], al["est_y"], c=al["error_m"], cmap="viridis", s=4, label=summary["method"])
    fig.colorbar(sc, ax=ax, label="position error after alignment (m)")
    ax.set_aspect("equal")
    ax.legend()
    ax.set_title("%s on %s: RTE(100 m) %.2f %%, APE %.2f m" % (
        summary["method"], summary["sequence"], summary.get("rte100_pct") or float("nan"),
        summary.get("ape_rmse_m") or float("nan")))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "trajectory.png"), dpi=110)
    plt.close(fig)
    with open(os.path.join(run_dir, "report.md"), "w") as f:
        f.write("# tiro run: %s on %s\n\n" % (summary["method"], summary["sequence"]))
        f.write("![trajectory](trajectory.png)\n\n| metric | value |\n|---|---|\n")
        for k in ["scans", "registration_failures", "no_submap_scans", "rte100_pct", "rte100_2d_pct",
                  "kitti_t_err_pct", "kitti_r_err_deg_per_100m", "ape_rmse_m", "final_error_m",
                  "median_ms_per_scan", "p99_ms_per_scan", "decode_ms_median", "peak_rss_mb"]:
            v = summary.get(k)
            f.write("| %s | %s |\n" % (k, ("%.3f" % v) if isinstance(v, float) else v))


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
