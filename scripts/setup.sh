#!/usr/bin/env bash
# Installs tiro's build and run dependencies from Debian 12 packages when any is missing.
set -euo pipefail
packages=(cmake g++ make pkg-config libeigen3-dev libnanoflann-dev libpng-dev zlib1g-dev
  libdeflate-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev
  libbenchmark-dev python3-matplotlib libzstd-dev liblz4-dev libsqlite3-dev
  pybind11-dev python3-dev python3-numpy python3-pytest)
# Callers add what only they need (scripts/fuzz.sh: clang for libFuzzer).
read -r -a extra <<<"${TIRO_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing packages and not root; run: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
