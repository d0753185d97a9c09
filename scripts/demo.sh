#!/usr/bin/env bash
# The README's main command: simulate the embedded default sequence, run tiro on it, evaluate,
# and write the report under out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/tiro demo --out "${1:-out/demo}"
