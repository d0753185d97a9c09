#!/usr/bin/env bash
# Fuzzes every parser with libFuzzer + ASan + UBSan: scripts/fuzz.sh [SECONDS per harness, 20].
# Builds the harnesses with clang into build-fuzz/, seeds each from tests/fuzz/make_seeds.py, the
# real fixtures (when present) and a short `tiro sim` session, then fails on any crash, leak,
# timeout (10 s per input) or memory blow-up (2 GB). Crash inputs are kept in build-fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
harnesses=(polar_png cdr imu_csv trajectory transforms_json config_yaml rosbag ros2_messages
  dataset_text)

TIRO_EXTRA_PACKAGES="clang" bash scripts/setup.sh
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTIRO_FUZZ=ON -DTIRO_BUILD_TESTS=OFF -DTIRO_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${harnesses[@]/#/fuzz_}"
# `tiro sim` writes seeds; the release build's binary when there is one, else an instrumented one.
tiro=build/tiro
if [ ! -x "$tiro" ]; then
  cmake --build build-fuzz -j"$(nproc)" --target tiro
  tiro=build-fuzz/tiro
fi

seeds=build-fuzz/seeds
rm -rf "$seeds" && mkdir -p "$seeds"
/usr/bin/env python3 tests/fuzz/make_seeds.py "$seeds"
# A short simulated session: a full-size scan, IMU, ground truth and calibration as tiro writes them.
sim=build-fuzz/sim_session
rm -rf "$sim"
"$tiro" sim --scenario quarry --duration 1 --out "$sim" --quiet >/dev/null
cp "$(ls "$sim"/navtech/*.png | head -1)" "$seeds/polar_png/sim.png"
head -40 "$sim/vectornav.csv" >"$seeds/imu_csv/sim.csv"
{ printf '\0'; head -20 "$sim/gt.txt"; } >"$seeds/trajectory/sim_gt.txt"
cp "$sim/calib/transforms.json" "$seeds/transforms_json/sim.json"
cp config/tiro.yaml "$seeds/config_yaml/defaults.yaml"
# Bags as `tiro sim` writes them, with 64-bin scans so that each seed stays small to mutate.
mkdir -p "$seeds/rosbag"
printf 'radar:\n  bins: 64\n' >build-fuzz/small_radar.yaml
for c in none zstd lz4; do
  "$tiro" sim --scenario quarry --duration 0.6 --config build-fuzz/small_radar.yaml \
    --compression "$c" --out "$seeds/rosbag/sim_$c.mcap" --force --quiet >/dev/null
  rm -f "$seeds/rosbag/sim_$c.mcap.gt_6dof.txt"
done
# The real fixtures, wherever the tests find them.
for root in "${TIRO_FIXTURES:-}" tests/data ../shared/fixtures; do
  [ -n "$root" ] && [ -d "$root" ] || continue
  for f in "$root"/fomo/*/navtech/*.png; do [ -f "$f" ] && cp "$f" "$seeds/polar_png/real.png"; done
  [ -f "$root/fomo/cdr/radar_bscan.cdr" ] && cp "$root/fomo/cdr/radar_bscan.cdr" "$seeds/cdr/real.cdr"
  for f in "$root"/fomo/*/transforms.json; do [ -f "$f" ] && cp "$f" "$seeds/transforms_json/real.json"; done
  for f in "$root"/fomo/*/gt.txt; do [ -f "$f" ] && { printf '\0'; head -20 "$f"; } >"$seeds/trajectory/real_gt.txt"; done
  [ -f "$root/eval/kitti/KITTI_00_gt.txt" ] && { printf '\1'; head -20 "$root/eval/kitti/KITTI_00_gt.txt"; } >"$seeds/trajectory/kitti_gt.txt"
done

mkdir -p build-fuzz/artifacts
failed=()
for h in "${harnesses[@]}"; do
  corpus=build-fuzz/corpus/$h
  mkdir -p "$corpus"
  echo "fuzz: $h for ${seconds} s ($(ls "$seeds/$h" | wc -l) seeds)"
  if ! build-fuzz/fuzz_"$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/"$h"- \
      "$corpus" "$seeds/$h" >build-fuzz/"$h".log 2>&1; then
    failed+=("$h")
    tail -40 build-fuzz/"$h".log
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" build-fuzz/"$h".log | sed 's/^/  /'
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs in build-fuzz/artifacts/, logs in build-fuzz/*.log)" >&2
  exit 1
fi
echo "fuzz: ${#harnesses[@]} harnesses, ${seconds} s each, no crash, leak or timeout"
