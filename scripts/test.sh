#!/usr/bin/env bash
# The README's test command: installs dependencies, builds, runs every test (unit, fixtures,
# end-to-end, and the quick benchmark's own checks).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
