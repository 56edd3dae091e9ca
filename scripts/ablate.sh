#!/usr/bin/env bash
# Issue 11's ablation: each variant trained alone against the same baseline and budget (H 256,
# one seed, a fixed number of steps), all validated on S6 and evaluated on the held-out S5.
# Writes OUT/<variant>/ (train.txt, train_log.csv, best.safetensors, evaluate.json) and OUT/table.md.
#
# Usage: scripts/ablate.sh [H36M_DIR] [OUT]   environment: STEPS (3000), HIDDEN (256), SEED (1),
#        JOBS (2: variants trained at once, one thread each), VARIANTS (space-separated subset),
#        EVAL_ACTIONS (walking), NEAREST_STRIDE (1), LOG_EVERY (250: steps between validations)
# Round 1: "walking" is the seed's recipe on one action, "all" the fifteen actions in one manifold;
# every other round-1 variant is "all" with one change. Round 2 starts from round 1's winners,
# "res" (all actions, mirrored, residual decoder); each res-* variant is "res" with one change, and
# "base" is res without the residual decoder. res-h512 trains half the steps (about the same time).
set -euo pipefail
cd "$(dirname "$0")/.."

data=${1:-../shared/data/h36m}
out=${2:-out/ablate}
steps=${STEPS:-3000}
hidden=${HIDDEN:-256}
seed=${SEED:-1}
jobs=${JOBS:-2}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }

# Every variant names its mirroring and decoder: train's defaults (mirrored, residual) are round 2's.
seed_recipe="--no-mirror --no-residual"
res="--actions all --mirror --residual"
declare -A extra=(
  [walking]="--actions walking $seed_recipe"
  [all]="--actions all $seed_recipe"
  [mirror]="--actions all --mirror --no-residual"
  [speed]="--actions all $seed_recipe --speed-min 0.8 --speed-max 1.2"
  [noise]="--actions all $seed_recipe --input-noise 0.1"
  [residual]="--actions all --no-mirror --residual"
  [lambda1]="--actions all $seed_recipe --mmd-weight 1"
  [latent16]="--actions all $seed_recipe --latent 16"
  [base]="--actions all --mirror --no-residual"
  [res]="$res"
  [res-velocity1]="$res --velocity-weight 1"
  [res-velocity10]="$res --velocity-weight 10"
  [res-lr3]="$res --lr 0.003"
  [res-h512]="$res"
  [res-ss1000]="$res --scheduled-sampling 1000"
  [res-ss2500]="$res --scheduled-sampling 2500"
  [res-dropout]="$res --dropout 0.1"
  [res-wd]="$res --weight-decay 0.01"
  [res-batch64]="$res --batch 64"
  [res-decay]="$res --lr-decay 0.5 --lr-decay-every 2000"
)
declare -A hidden_of=([res-h512]=512)
declare -A steps_of=([res-h512]=$((steps / 2)))
variants=${VARIANTS:-walking all mirror speed noise residual lambda1 latent16}

train_one() {
  local v=$1 dir=$out/$1
  mkdir -p "$dir"
  [[ -f $dir/final.safetensors ]] && return 0
  # shellcheck disable=SC2086
  "$bin" train --data "$data" ${extra[$v]} --hidden "${hidden_of[$v]:-$hidden}" --steps "${steps_of[$v]:-$steps}" --log-every "${LOG_EVERY:-250}" \
    --checkpoint-every 1000 --threads 1 --seed "$seed" --out "$dir" > "$dir/train.txt" 2>&1 ||
    { echo "training $v failed: $dir/train.txt" >&2; tail -5 "$dir/train.txt" >&2; return 1; }
}
for v in $variants; do
  [[ -n ${extra[$v]+x} ]] || { echo "unknown variant $v (known: ${!extra[*]})" >&2; exit 2; }
done
# At most $jobs at once; every job's status is waited for, so that a failed run stops the script.
pids=()
failed=0
for v in $variants; do
  train_one "$v" &
  pids+=($!)
  if ((${#pids[@]} >= jobs)); then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
((failed == 0)) || exit 1

# Every variant is scored on S5 with its best checkpoint: on walking (the action every variant saw;
# EVAL_ACTIONS=all scores all of S5's actions instead, as round 2 does). Errors in normalized units
# depend on each model's statistics (all actions spread wider than walking), so the table compares
# ratios to the baselines and the Euler error (radians); "speed" is the reconstructions' median
# mean |velocity| against the real clips' (1: they move as much), the still pose each clip's own
# average pose held (a model below 1 of it reconstructs motion, not only the pose).
eval_actions=${EVAL_ACTIONS:-walking}
for v in $variants; do
  "$bin" evaluate --data "$data" --actions "$eval_actions" --nearest-stride "${NEAREST_STRIDE:-1}" \
    --checkpoint "$out/$v/best.safetensors" --json --out "$out/$v/evaluate" > "$out/$v/evaluate.txt" 2>&1 ||
    { cat "$out/$v/evaluate.txt" >&2; exit 1; }
done
python3 - "$out" "$eval_actions" $variants <<'PY'
import json, sys, pathlib, csv
out, actions = pathlib.Path(sys.argv[1]), sys.argv[2]
head = (f"| variant | train rec | S6 val rec (best) | at step | S5 {actions}: model / mean pose | model / nearest clip "
        "| model / still pose | speed | Euler (model) | Euler (mean pose) | C2ST (real vs real) | seconds |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n")
lines = []
for v in sys.argv[3:]:
    d = out / v
    log = list(csv.DictReader(open(d / "train_log.csv")))
    best = min(log, key=lambda r: float(r["val_reconstruction"]))
    ev = json.loads((d / "evaluate.txt").read_text().strip().splitlines()[-1])
    c2st = "-" if ev["c2st_accuracy"] is None else f'{ev["c2st_accuracy"]:.3f} ({ev["c2st_reference"]:.3f})'
    speed = ev.get("reconstruction_to_real_by_feature", {}).get("speed (mean |velocity|)")
    num = lambda x, f: "-" if x is None else format(x, f)
    lines.append(f'| {v} | {float(log[-1]["train_reconstruction"]):.4f} | {float(best["val_reconstruction"]):.4f} | {best["step"]} '
                 f'| {ev["ratio_to_mean_pose"]:.3f} | {num(ev["ratio_to_nearest_clip"], ".3f")} '
                 f'| {num(ev.get("ratio_to_still_pose"), ".3f")} | {num(speed, ".2f")} '
                 f'| {ev["euler_error"]:.3f} | {ev["euler_error_mean_pose"]:.3f} | {c2st} '
                 f'| {float(log[-1]["seconds"]):.0f} |\n')
(out / "table.md").write_text(head + "".join(lines))
print((out / "table.md").read_text())
PY
