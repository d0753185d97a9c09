"""Figures and Markdown report of `tiro bench`, from OUT/results.csv and the per-run CSVs."""
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ORDER = ["tiro", "tiro-tilt-filter", "tiro-nearest-submap", "tiro-no-deskew", "tiro-rotation-deskew",
         "radar-only", "gyro-prior", "cfear", "orora"]


def load_rows(out):
    with open(os.path.join(out, "results.csv")) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            try:
                r[k] = float(v)
            except ValueError:
                pass
    return rows


def methods_of(rows):
    present = {r["method"] for r in rows}
    return [m for m in ORDER if m in present] + sorted(present - set(ORDER))


def load_aligned(path):
    if not os.path.exists(path):
        return None
    d = np.genfromtxt(path, delimiter=",", names=True)
    return d if d.size > 1 else None


def load_truth(path):
    return np.genfromtxt(path, delimiter=",", names=True) if os.path.exists(path) else None


def segment_errors(al, delta=100.0):
    """Consecutive 100 m segments on the ground truth (FoMo/evo rule); error of each segment."""
    p = np.stack([al["gt_x"], al["gt_y"]], 1)
    e = np.stack([al["est_x"], al["est_y"]], 1)
    ids, acc = [], 0.0
    for i in range(1, len(p)):
        acc += np.linalg.norm(p[i] - p[i - 1])
        if acc >= delta:
            ids.append(i)
            acc = 0.0
    t, err = [], []
    for i, j in zip(ids, ids[1:]):
        t.append(0.5 * (al["t_s"][i] + al["t_s"][j]))
        err.append(100 * np.linalg.norm((e[j] - e[i]) - (p[j] - p[i])) / delta)
    return np.array(t), np.array(err)


def fig_boxplot(rows, methods, out):
    fig, ax = plt.subplots(figsize=(max(8, 1.2 * len(methods)), 4.5))
    pos, data, colors = [], [], []
    for k, m in enumerate(methods):
        for off, traj, col in [(-0.18, "red", "0.6"), (0.18, "orange", "tab:orange")]:
            v = [r["rte100_pct"] for r in rows if r["method"] == m and r["trajectory"] == traj
                 and isinstance(r["rte100_pct"], float) and math.isfinite(r["rte100_pct"])]
            if v:
                pos.append(k + off)
                data.append(v)
                colors.append(col)
    if data:
        bp = ax.boxplot(data, positions=pos, widths=0.3, patch_artist=True, showfliers=True)
        for patch, c in zip(bp["boxes"], colors):
            patch.set_facecolor(c)
    ax.set_xticks(range(len(methods)))
    ax.set_xticklabels(methods, rotation=25, ha="right")
    ax.set_ylabel("RTE on 100 m segments (%)")
    ax.set_yscale("log")
    ax.set_title("RTE per method: Red-like (grey) vs Orange-like (orange)")
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_boxplot.png"), dpi=110)
    plt.close(fig)


def pick_orange(rows):
    seqs = [r["sequence"] for r in rows if r["trajectory"] == "orange"]
    winter = [s for s in seqs if "winter" in s]
    return (winter or seqs or [None])[0]


def fig_trajectories(rows, methods, out, seq, zoom=False):
    fig, ax = plt.subplots(figsize=(8, 8))
    truth = load_truth(os.path.join(out, "runs", seq, "truth.csv"))
    window = None
    if zoom and truth is not None:
        steep = np.where(np.abs(truth["pitch_deg"]) > 10)[0]
        if len(steep):
            window = (truth["t_s"][steep[0]] - 25, truth["t_s"][steep[-1]] + 60)
    drawn_gt = False
    for m in methods:
        al = load_aligned(os.path.join(out, "runs", seq, m, "aligned.csv"))
        if al is None:
            continue
        sel = np.ones(len(al), bool) if window is None else (al["t_s"] >= window[0]) & (al["t_s"] <= window[1])
        if not drawn_gt:
            ax.plot(al["gt_x"][sel], al["gt_y"][sel], "k-", lw=2.5, label="ground truth")
            drawn_gt = True
        ax.plot(al["est_x"][sel], al["est_y"][sel], lw=1.2, label=m)
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(("quarry section (|pitch| > 10 deg and after), " if zoom else "all methods, ") + seq)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_quarry_zoom.png" if zoom else "fig_trajectories.png"), dpi=110)
    plt.close(fig)


def fig_tilt_errors(methods, out, seq):
    truth = load_truth(os.path.join(out, "runs", seq, "truth.csv"))
    if truth is None:
        return
    fig, axs = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True, gridspec_kw={"height_ratios": [1, 1.4]})
    t0 = truth["t_s"][0]
    axs[0].plot(truth["t_s"] - t0, truth["pitch_deg"], label="pitch")
    axs[0].plot(truth["t_s"] - t0, truth["roll_deg"], label="roll")
    axs[0].set_ylabel("deg")
    axs[0].legend(loc="upper right")
    axs[0].set_title("ground-truth tilt and each method's error per 20 m segment, " + seq)
    for m in methods:
        al = load_aligned(os.path.join(out, "runs", seq, m, "aligned.csv"))
        if al is None:
            continue
        t, e = segment_errors(al, 20.0)
        if len(t):
            axs[1].plot(t - t0, e, ".-", lw=0.8, ms=3, label=m)
    axs[1].set_yscale("log")
    axs[1].set_ylabel("segment error (% of 20 m)")
    axs[1].set_xlabel("time (s)")
    axs[1].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_tilt_errors.png"), dpi=110)
    plt.close(fig)


def fmt(v, d=2):
    return "%.*f" % (d, v) if isinstance(v, float) and math.isfinite(v) else "–"


def write_report(rows, methods, out, seq):
    meta = {}
    if os.path.exists(os.path.join(out, "bench_meta.json")):
        import json
        meta = json.load(open(os.path.join(out, "bench_meta.json")))
    coverage = ""
    if meta.get("runs_missing"):
        coverage = ("**Partial benchmark: %d of %d runs finished** (%d not run yet; `tiro bench --out` on this folder "
                    "resumes them)." % (meta["runs_expected"] - meta["runs_missing"], meta["runs_expected"],
                                        meta["runs_missing"]))
    lines = ["# tiro benchmark report", "", coverage, "",
             "Simulated FoMo-format sequences (tiro's simulator), scored with FoMo's RTE on consecutive 100 m "
             "segments (kabsch alignment, 3-D) unless stated. `failed` = aborted or final error > 10 % of the "
             "distance travelled. Produced by `tiro bench` from `results.csv` in this folder.", "",
             "## Summary (median over runs)", "",
             "| method | Red RTE % | Orange RTE % | Orange RTE 2-D % | Orange KITTI t_err % | failed (red/orange) | ms/scan |",
             "|---|---|---|---|---|---|---|"]
    for m in methods:
        def med(traj, key):
            v = [r[key] for r in rows if r["method"] == m and r["trajectory"] == traj
                 and isinstance(r[key], float) and math.isfinite(r[key])]
            return float(np.median(v)) if v else float("nan")
        nf = lambda traj: sum(int(r["failed"]) for r in rows if r["method"] == m and r["trajectory"] == traj)
        nt = lambda traj: sum(1 for r in rows if r["method"] == m and r["trajectory"] == traj)
        lines.append("| %s | %s | %s | %s | %s | %d/%d red, %d/%d orange | %s |" % (
            m, fmt(med("red", "rte100_pct")), fmt(med("orange", "rte100_pct")), fmt(med("orange", "rte100_2d_pct")),
            fmt(med("orange", "kitti_t_err_pct")), nf("red"), nt("red"), nf("orange"), nt("orange"),
            fmt(med("red", "median_ms_per_scan"))))
    if "orora" not in methods:
        lines.append("| orora | not run in this benchmark | | | | | |")
    lines += ["", "## Figures", "",
              "RTE distribution per method and trajectory type (the paper's Fig. 3):", "", "![box plot](fig_boxplot.png)",
              "", "All methods on one orange-like winter run (Fig. 4):", "", "![trajectories](fig_trajectories.png)", "",
              "Zoom on the quarry section (Fig. 5):", "", "![quarry](fig_quarry_zoom.png)", "",
              "Where each method breaks: tilt over time and the error of each 20 m segment:", "",
              "![tilt and errors](fig_tilt_errors.png)", "", "## All runs", "",
              "| method | sequence | RTE % | RTE 2-D % | KITTI t_err % | KITTI r_err deg/100m | APE m | final m | failed | ms/scan |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["sequence"], methods.index(r["method"]) if r["method"] in methods else 99)):
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %d | %s |" % (
            r["method"], r["sequence"], fmt(r["rte100_pct"]), fmt(r["rte100_2d_pct"]), fmt(r["kitti_t_err_pct"]),
            fmt(r["kitti_r_err_deg_per_100m"], 3), fmt(r["ape_rmse_m"]), fmt(r["final_error_m"]), int(r["failed"]),
            fmt(r["median_ms_per_scan"])))
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main(out):
    rows = load_rows(out)
    methods = methods_of(rows)
    fig_boxplot(rows, methods, out)
    seq = pick_orange(rows)
    if seq:
        fig_trajectories(rows, methods, out, seq)
        fig_trajectories(rows, methods, out, seq, zoom=True)
        fig_tilt_errors(methods, out, seq)
    write_report(rows, methods, out, seq)
