#!/usr/bin/env bash
# Produces the runs behind docs/results.md. First its generalization section (issue 11), by
# scripts/generalization.sh into OUT_DIR/generalization (about 2.5 hours; GENERALIZATION=0 skips it).
# Then the first runs: for each action, the WAE (λ = 0.1), the same model without the regularizer
# (λ = 0) and the untrained model (its random initial weights, decoding prior noise); each evaluated
# on the held-out subject and sampled 16 times.
#
# Usage: scripts/results.sh [H36M_DATASET_DIR] [OUT_DIR]
#   defaults: ../shared/data/h36m/dataset and out/results. Environment: STEPS (6000), HIDDEN (256).
# The first runs take about 40 minutes on one core of a 2-core EPYC at the defaults.
set -euo pipefail
cd "$(dirname "$0")/.."

data=${1:-../shared/data/h36m/dataset}
out=${2:-out/results}
steps=${STEPS:-6000}
hidden=${HIDDEN:-256}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }

if [[ ${GENERALIZATION:-1} != 0 ]]; then MWAE_BINARY=$bin scripts/generalization.sh "$data" "$out/generalization"; fi

# The first runs predate the validation subject (now S6 by default) and train's current defaults
# (all actions, mirrored, residual): they train one action on all five training subjects,
# validate on none, and give --no-mirror --no-residual to stay as they were. Human3.6M's usual test
# subject is S5; this copy has no S5 (nor S7) waiting files, so waiting holds out S9 and trains on
# S1, S6, S8.
split_of() {
  case $1 in
    waiting) echo "--subjects S1,S6,S8 --test-subjects S9" ;;
    *) echo "--subjects S1,S6,S7,S8,S9 --test-subjects S5" ;;
  esac
}

for action in walking waiting walkingdog; do
  split=$(split_of "$action")
  for variant in wae lambda0 untrained; do
    dir=$out/$action/$variant
    case $variant in
      wae) run_steps=$steps weight=0.1 ;;
      lambda0) run_steps=$steps weight=0 ;;
      untrained) run_steps=0 weight=0.1 ;;
    esac
    mkdir -p "$dir"
    if [[ ! -f $dir/final.safetensors ]]; then
      # shellcheck disable=SC2086
      "$bin" train --data "$data" --actions "$action" $split --validation-subjects "" --no-mirror --no-residual --hidden "$hidden" --mmd-weight "$weight" \
        --steps "$run_steps" --log-every 100 --checkpoint-every 1000 --threads 1 --seed 1 --out "$dir" \
        > "$dir/train.txt" 2>&1 || { cat "$dir/train.txt" >&2; exit 1; }
    fi
    # shellcheck disable=SC2086
    "$bin" evaluate --data "$data" --actions "$action" $split --validation-subjects "" --checkpoint "$dir/final.safetensors" \
      --out "$dir/evaluate" --json > "$dir/evaluate.txt"
    "$bin" sample --checkpoint "$dir/final.safetensors" --count 16 --seed 1 --out "$dir/samples" > /dev/null
  done
  # shellcheck disable=SC2086
  "$bin" reconstruct --data "$data" --actions "$action" $split --validation-subjects "" --checkpoint "$out/$action/wae/final.safetensors" \
    --count 4 --seed 1 --out "$out/$action/wae/reconstruct" > /dev/null
done

# One table: a row per action and variant, from each evaluation's JSON line.
python3 - "$out" <<'EOF'
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
keys = ["reconstruction_error", "euler_error", "code_mmd", "sample_diversity", "real_diversity", "frechet_distance"]
print("| action | model | " + " | ".join(keys) + " |")
print("|---|---|" + "---|" * len(keys))
for action in ["walking", "waiting", "walkingdog"]:
    for variant in ["wae", "lambda0", "untrained"]:
        line = (out / action / variant / "evaluate.txt").read_text().strip().splitlines()[-1]
        r = json.loads(line)
        print(f"| {action} | {variant} | " + " | ".join(f"{r[k]:.4f}" for k in keys) + " |")
EOF
