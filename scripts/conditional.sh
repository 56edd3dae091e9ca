#!/usr/bin/env bash
# Issue 29's measures of a conditional model beside the unconditional model of the same recipe
# (whose samples of an action are draws of a Gaussian fitted to that action's codes, the baseline),
# both judged by one recognizer: S6 first (where choices are made), then S5 (scored once a final
# model), and sixteen samples each of waiting, walking and walking dog from each model.
#
#   scripts/conditional.sh CONDITIONAL_RUN UNCONDITIONAL_RUN RECOGNIZER OUT
#     e.g. out/final_cond out/final_r6 out/recognizer/recognizer.safetensors out/conditional
# Environment: H36M_DIR (../shared/data/h36m), MWAE_BINARY (build/release/apps/motion-wae),
# SUBJECTS ("S6 S5"), ACTIONS sampled ("waiting walking walkingdog"). About 25 minutes on one core of a 2-core EPYC.
set -euo pipefail
cd "$(dirname "$0")/.."
cond=$1 uncond=$2 recognizer=$3 out=$4
data=${H36M_DIR:-../shared/data/h36m}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }
mkdir -p "$out"

for subject in ${SUBJECTS:-S6 S5}; do
  for model in conditional unconditional; do
    run=$([[ $model == conditional ]] && echo "$cond" || echo "$uncond")
    OMP_NUM_THREADS=1 "$bin" evaluate --data "$data" --test-subjects "$subject" --actions all \
      --checkpoint "$run/best.safetensors" --recognizer "$recognizer" --out "$out/${model}_$subject" \
      > "$out/${model}_$subject.txt" 2>&1
  done
done
for model in conditional unconditional; do
  run=$([[ $model == conditional ]] && echo "$cond" || echo "$uncond")
  for action in ${ACTIONS:-waiting walking walkingdog}; do
    OMP_NUM_THREADS=1 "$bin" sample --data "$data" --action "$action" --count 16 --view \
      --checkpoint "$run/best.safetensors" \
      --out "$out/samples_${model}_$action" > "$out/samples_${model}_$action.txt" 2>&1
  done
done

# The targets, from the evaluations' JSON.
python3 - "$out" ${SUBJECTS:-S6 S5} <<'PY'
import json, sys
out, subjects = sys.argv[1], sys.argv[2:]
for s in subjects:
    c = json.load(open(f"{out}/conditional_{s}/evaluation.json"))
    u = json.load(open(f"{out}/unconditional_{s}/evaluation.json"))
    real, cs, us = c["recognized"]["real_held_out"], c["recognized"]["samples"], u["recognized"]["samples"]
    m = lambda x, k: x[k]["mean"]
    print(f"== {s}")
    print(f"{'measure':<44}{'real':>10}{'fitted (uncond.)':>18}{'conditional':>14}")
    for k in ("accuracy", "fid", "diversity", "multimodality"):
        print(f"{k:<44}{m(real, k):>10.3f}{m(us, k):>18.3f}{m(cs, k):>14.3f}")
    print(f"{'accuracy: samples minus real (target ≥ −0.05)':<44}{'':>10}{m(us,'accuracy')-m(real,'accuracy'):>18.3f}"
          f"{m(cs,'accuracy')-m(real,'accuracy'):>14.3f}")
    print(f"{'FID / real FID (target ≤ 2)':<44}{'':>10}{m(us,'fid')/m(real,'fid'):>18.2f}{m(cs,'fid')/m(real,'fid'):>14.2f}")
    for k, lo, hi in (("diversity", 0.9, 1.1), ("multimodality", 0.8, 1.2)):
        print(f"{k + f' / real (target {lo}–{hi})':<44}{'':>10}{m(us,k)/m(real,k):>18.2f}{m(cs,k)/m(real,k):>14.2f}")
    print(f"{'reconstruction / mean pose (target: within 0.02)':<44}{'':>10}{u['ratio_to_mean_pose']:>18.3f}"
          f"{c['ratio_to_mean_pose']:>14.3f}")
    print(f"{'position error, mm':<44}{'':>10}{u['position_error_mm']:>18.1f}{c['position_error_mm']:>14.1f}")
PY
