#!/usr/bin/env bash
# Installs the Debian packages the build needs (sudo when not root), then configures and builds.
# Usage: scripts/setup.sh BUILD_DIR [cmake options...] [--target TARGET...]
# Without --target it builds everything (the tests and benchmarks too); with it, only those targets
# and what they link (the demo builds motion-wae alone).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake libeigen3-dev libfmt-dev libgtest-dev libceres-dev libbenchmark-dev
          nlohmann-json3-dev libcli11-dev libcairo2-dev fonts-dejavu-core zlib1g-dev pkg-config
          libopenmpi-dev openmpi-bin)
scripts/install-packages.sh "${packages[@]}"

build_dir=$1
mkdir -p "$(dirname "$build_dir")"
shift
cmake_options=()
while (($#)) && [[ $1 != --target ]]; do cmake_options+=("$1"); shift; done
targets=()
if (($#)); then
  shift
  (($#)) || { echo "setup.sh: --target needs at least one target" >&2; exit 2; }
  targets=(--target "$@")
fi
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "${cmake_options[@]}" > "$build_dir.configure.log" 2>&1 ||
  { cat "$build_dir.configure.log"; exit 1; }
cmake --build "$build_dir" -j "$(nproc)" "${targets[@]}"
