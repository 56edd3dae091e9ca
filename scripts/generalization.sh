#!/usr/bin/env bash
# Issue 11's runs behind docs/results.md, "Generalization to a new person": the two ablation rounds
# (scripts/ablate.sh) and the final all-action model, evaluated on every action of the held-out S5,
# sampled and reconstructed. Everything is validated on S6; S5 informs no choice.
#
# Usage: scripts/generalization.sh [H36M_DIR] [OUT]   (defaults ../shared/data/h36m, out/generalization)
# About 4 hours on a 2-core machine: round 1 ~25 min, round 2 ~90 min with its second seed, the
# final model ~55 min, the scheduled-sampling run ~40 min, the last part ~40 min. Each part skips the runs it finds finished.
set -euo pipefail
cd "$(dirname "$0")/.."

data=${1:-../shared/data/h36m}
out=${2:-out/generalization}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
export MWAE_BINARY=$bin
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }

# Round 1: the seed's recipe, all actions, and one change at a time, 2000 steps, scored on S5 walking.
STEPS=2000 scripts/ablate.sh "$data" "$out/round1"
SEED=2 STEPS=2000 VARIANTS="all mirror" scripts/ablate.sh "$data" "$out/round1-seed2"
# Round 2: from round 1's winners, 5000 steps, scored on every action of S5.
round2="base res res-velocity1 res-velocity10 res-lr3 res-h512 res-ss1000 res-ss2500 res-dropout res-wd res-batch64 res-decay"
STEPS=5000 LOG_EVERY=1000 EVAL_ACTIONS=all NEAREST_STRIDE=5 VARIANTS=$round2 scripts/ablate.sh "$data" "$out/round2"
SEED=2 STEPS=5000 LOG_EVERY=1000 EVAL_ACTIONS=all NEAREST_STRIDE=5 VARIANTS="res res-ss2500" \
  scripts/ablate.sh "$data" "$out/round2-seed2"

# The final model: round 2's res (all actions, mirrored, residual decoder) for 50000 steps.
final=$out/final
mkdir -p "$final"
if [[ ! -f $final/final.safetensors ]]; then
  "$bin" train --data "$data" --actions all --mirror --residual --hidden 256 --steps 50000 --log-every 1000 \
    --checkpoint-every 5000 --threads 1 --seed 1 --out "$final" > "$final/train.txt" 2>&1 ||
    { cat "$final/train.txt" >&2; exit 1; }
fi
"$bin" evaluate --data "$data" --actions all --checkpoint "$final/best.safetensors" --json --out "$final/evaluate" \
  > "$final/evaluate.txt"
"$bin" sample --checkpoint "$final/best.safetensors" --count 16 --seed 1 --out "$final/samples" > /dev/null
"$bin" reconstruct --data "$data" --actions walking,eating,greeting,sittingdown --checkpoint "$final/best.safetensors" \
  --count 4 --seed 1 --out "$final/reconstruct" > /dev/null
head -n -1 "$final/evaluate.txt"

# Scheduled sampling at a longer budget: 30000 steps, ε from 1 to 0 over the first 5000.
ss=$out/final-ss
mkdir -p "$ss"
if [[ ! -f $ss/final.safetensors ]]; then
  "$bin" train --data "$data" --actions all --mirror --residual --scheduled-sampling 5000 --hidden 256 --steps 30000 \
    --log-every 1000 --checkpoint-every 5000 --threads 1 --seed 1 --out "$ss" > "$ss/train.txt" 2>&1 ||
    { cat "$ss/train.txt" >&2; exit 1; }
fi
"$bin" evaluate --data "$data" --actions all --checkpoint "$ss/best.safetensors" --json --out "$ss/evaluate" > "$ss/evaluate.txt"
head -n -1 "$ss/evaluate.txt"

# Why the sample targets are out of reach: one-action models at the final recipe (their best S6
# checkpoints come at steps 9500 and 1500), and Z = 128 beside the 5000-step all-action model; each
# evaluated, with the references of the real training clips against S5.
one_run() {  # NAME, then train's options (H 256 unless they say)
  local dir=$out/$1
  shift
  mkdir -p "$dir"
  if [[ ! -f $dir/final.safetensors ]]; then
    local hidden=(--hidden 256)
    [[ " $* " == *" --hidden "* ]] && hidden=()
    "$bin" train --data "$data" "${hidden[@]}" --threads 1 --seed 1 --checkpoint-every 5000 --out "$dir" "$@" \
      > "$dir/train.txt" 2>&1 || { cat "$dir/train.txt" >&2; exit 1; }
  fi
  "$bin" evaluate --data "$data" --checkpoint "$dir/best.safetensors" --nearest-stride 5 --json --out "$dir/evaluate" \
    > "$dir/evaluate.txt"
  head -n -1 "$dir/evaluate.txt"
}
one_run walking --actions walking --steps 10000 --log-every 500
one_run walkingdog --actions walkingdog --steps 4000 --log-every 500
one_run all5k --actions all --steps 5000 --log-every 1000
one_run all5k-z128 --actions all --latent 128 --steps 5000 --log-every 1000

# docs/applications.md: predict, complete, denoise and analogy with the final model.
scripts/applications.sh "$final/best.safetensors" "$data" "$out/applications"

# H = 1024 at about round 2's wall time (200 steps; round 2's table).
one_run res-h1024 --actions all --hidden 1024 --steps 200 --log-every 50
