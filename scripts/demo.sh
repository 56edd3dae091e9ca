#!/usr/bin/env bash
# Sets up, builds in Release and runs the demo: trains on the embedded synthetic motions for a few
# minutes, then samples, reconstructs, interpolates and evaluates (files under out/demo/).
set -euo pipefail
cd "$(dirname "$0")/.."
# Only the program the demo runs: the tests and benchmarks are scripts/test.sh's to build.
scripts/setup.sh build/release --target motion-wae
build/release/apps/motion-wae demo "$@"
