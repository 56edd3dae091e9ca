#!/usr/bin/env bash
# How a training step's cost grows with the work (docs/performance.md): batch B ∈ {8, 32, 128},
# frames T ∈ {25, 50, 100}, H ∈ {256, 512, 1024}, ours (motion-wae bench) and PyTorch's
# (bench/torch_wae.py at its default threads, the best setting of compare.sh) one after the other for
# each size: median ms a step, peak memory, the step's FLOP count and our fraction of the GEMM ceiling
# that motion-wae bench measures in the same run. Then the table and a plot.
#
# Usage: bench/scaling.sh   Environment: MWAE_BINARY (build/release/apps/motion-wae), OUT (out/scaling),
#   HIDDEN ("256 512 1024"), BATCH ("8 32 128"), FRAMES ("25 50 100"), BUDGET (seconds of our steps a
#   size, 3: the steps are chosen from the FLOP count so that each size costs about the same time)
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${MWAE_BINARY:-build/release/apps/motion-wae}
py=/usr/bin/python3  # Debian's, the one with torch
out=${OUT:-out/scaling}
budget=${BUDGET:-3}
scripts/install-packages.sh python3-torch libopenblas0-pthread python3-matplotlib
[[ -x $bin ]] || { echo "no $bin: build first (scripts/setup.sh build/release) or set MWAE_BINARY" >&2; exit 2; }
mkdir -p "$out"
rm -f "$out"/*.json

last_json() { tail -n 1 "$1" > "$2"; $py -c 'import json, sys; json.load(open(sys.argv[1]))' "$2"; }

for H in ${HIDDEN:-256 512 1024}; do
  for B in ${BATCH:-8 32 128}; do
    for T in ${FRAMES:-25 50 100}; do
      # Timed steps: about `budget` seconds of ours at 100 GFLOP/s, between 2 and 20 (bench_command.cpp's count).
      steps=$($py -c "
H, B, T, D, Z = $H, $B, $T, 54, 64
flop = 3 * (B * T * (2 * 6 * H * (D + H) + 2 * H * D) + B * 4 * H * Z)
print(max(2, min(20, int($budget / (flop / 100e9)))))")
      echo "== H $H B $B T $T: $steps steps, ours then pytorch"
      "$bin" bench --hidden "$H" --batch "$B" --frames "$T" --steps "$steps" --warmup 1 --json \
        --out "$out/ours" > "$out/ours-$H-$B-$T.log"
      last_json "$out/ours-$H-$B-$T.log" "$out/ours-$H-$B-$T.json"
      $py bench/torch_wae.py --hidden "$H" --batch "$B" --frames "$T" --steps "$steps" --warmup 1 --threads -1 --json \
        > "$out/torch-$H-$B-$T.log"
      last_json "$out/torch-$H-$B-$T.log" "$out/torch-$H-$B-$T.json"
    done
  done
done

$py bench/scaling_table.py "$out" | tee "$out/table.md"
