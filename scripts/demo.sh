#!/usr/bin/env bash
# Sets up, builds in Release and runs the demo.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build/release
build/release/apps/tape-example
