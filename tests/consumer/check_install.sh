#!/usr/bin/env bash
# ctest install_consumer: installs BUILD into a scratch prefix, then builds and runs the consumer
# project (tests/consumer) against it with find_package(tiro), as another project would.
set -euo pipefail
build=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -x "$work/prefix/bin/tiro"
test -f "$work/prefix/include/tiro/core/odometry.hpp"
cmake -S "$here" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log"
cmake --build "$work/consumer" -j2 >"$work/build.log"
"$work/consumer/consumer"
