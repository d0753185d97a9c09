#!/usr/bin/env bash
# `tiro bench --quick` must run every method on every sequence, complete its files and figures.
set -euo pipefail
tiro="$1"
out="$2"
rm -rf "$out"
"$tiro" bench --quick --out "$out"
fail() { echo "bench_quick_check: $*" >&2; exit 1; }
[ -f "$out/results.csv" ] || fail "no results.csv"
methods=$(tail -n +2 "$out/results.csv" | cut -d, -f1 | sort -u | wc -l)
rows=$(tail -n +2 "$out/results.csv" | wc -l)
seqs=$(tail -n +2 "$out/results.csv" | cut -d, -f2 | sort -u | wc -l)
[ "$methods" -ge 9 ] || fail "only $methods methods in results.csv"
tail -n +2 "$out/results.csv" | cut -d, -f1 | grep -qx orora || fail "orora did not run"
[ "$rows" -eq $((methods * seqs)) ] || fail "$rows rows for $methods methods x $seqs sequences"
tail -n +2 "$out/results.csv" | cut -d, -f3 | sort -u | tr '\n' ' ' | grep -q "orange red" || fail "need red and orange-like runs"
head -1 "$out/results.csv" | tr ',' '\n' > "$out/cols.txt"
for c in method sequence trajectory season seed rte100_pct kitti_t_err_pct kitti_r_err_deg_per_100m ape_rmse_m \
  final_error_m failed median_ms_per_scan; do
  grep -qx "$c" "$out/cols.txt" || fail "results.csv lacks column $c"
done
for f in report.md fig_boxplot.png fig_trajectories.png fig_quarry_zoom.png fig_tilt_errors.png; do
  [ -s "$out/$f" ] || fail "missing $f"
done
for d in "$out"/runs/*/*/; do
  for f in trajectory.tum trajectory.kitti diagnostics.csv config.yaml summary.json; do
    [ -s "$d/$f" ] || fail "missing $d$f"
  done
done
# Resumable: a second invocation redoes nothing.
"$tiro" bench --quick --out "$out" --no-report | grep -q "($rows resumed)" || fail "re-run did not resume"
echo "bench_quick_check: $rows runs, $methods methods, $seqs sequences, report and figures present"
