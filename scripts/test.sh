#!/usr/bin/env bash
# The README's test command: installs dependencies, builds, runs every test (unit, fixtures,
# end-to-end, and the quick benchmark's own checks), then says which tests were skipped and why
# (the real FoMo fixtures are not redistributable: tests/data/PROVENANCE.md).
#
# --sanitize: builds with AddressSanitizer + UndefinedBehaviorSanitizer into build-sanitize/ and
# runs the unit, reader, fault and short end-to-end tests there. Left out, because they take
# minutes under the sanitizers and run the same code as the short ones: the quick benchmark and
# the long end-to-end runs (listed in long_tests below).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=release
[ "${1:-}" = "--sanitize" ] && mode=sanitize
if [ "$mode" = sanitize ]; then
  bash scripts/setup.sh
  build=build-sanitize
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DTIRO_SANITIZE=ON \
    -DTIRO_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$build" -j"$(nproc)"
  long_tests="bench_quick|ImuOffsetEstimate.RecoversASimulated|ImuTimeOffset.AKnownOffset|YawPrior.LetsTheMapHold|YoungSubmaps.LeanOnThePrior|Reliability.TwoSecondImuGap|Reliability.HeadingRegisteredAfterATiltReset|Reliability.UnreadableScan|Reliability.SessionThatStarts|EndToEnd.ShortQuarry|Datasets.BoreasSequence|Datasets.OxfordSequence"
  exclude=(-E "$long_tests")
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  echo "test.sh --sanitize: not run under the sanitizers: ${long_tests//|/, }"
else
  bash scripts/build.sh
  build=build
  exclude=()
fi
# The tests write their sessions to the temporary directory, about 0.5 GB at once at most (two
# tests in parallel); a CI machine has been seen with less than that free.
tmp=${TMPDIR:-/tmp}
free_mb=$(df -Pm "$tmp" | awk 'NR == 2 { print $4 }')
if [ "${free_mb:-0}" -lt 1000 ]; then
  echo "test.sh: warning: only ${free_mb} MB free in $tmp; the tests need about 500 MB there" \
    "(TMPDIR=elsewhere moves them)" >&2
fi
log=$build/ctest.log
set +e
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "${exclude[@]}" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
skipped=$(grep -c "(Skipped)" "$log" || true)
if [ "$skipped" -gt 0 ]; then
  echo "test.sh: $skipped test(s) skipped:"
  grep "(Skipped)" "$log" | sed 's/^/  /'
  reasons=$(grep -ho "\[fixture\] fixture [^ ]* is not in this clone" "$build"/Testing/Temporary/LastTest*.log 2>/dev/null | sort -u || true)
  [ -n "$reasons" ] && echo "$reasons" | sed 's/^\[fixture\] /  why: /'
  echo "  (the real FoMo fixtures are not redistributable, see tests/data/PROVENANCE.md;"
  echo "   they run when ../shared/fixtures is beside the clone or TIRO_FIXTURES points at them)"
fi
exit "$status"
