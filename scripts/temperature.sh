#!/usr/bin/env bash
# The prior's temperature at sampling (sample/evaluate --temperature), chosen on the validation
# subject: one model evaluated with the recognizer at each temperature, and a table of ACTOR's
# measures against the real held-out clips' and the real training clips' (the people it learned).
#
#   scripts/temperature.sh RUN RECOGNIZER OUT [TEMPERATURE...]
#     e.g. out/final_cond2 out/recognizer/recognizer.safetensors out/temperature 0.7 0.8 0.9 1
# Environment: H36M_DIR (../shared/data/h36m), MWAE_BINARY (build/release/apps/motion-wae),
# SUBJECT (S6), EVALUATE_FLAGS (more options of evaluate, e.g. --fitted-codes). About 4 minutes a temperature on one core of a 2-core EPYC.
set -euo pipefail
cd "$(dirname "$0")/.."
run=$1 recognizer=$2 out=$3
shift 3
temperatures=${*:-0.7 0.8 0.9 1}
data=${H36M_DIR:-../shared/data/h36m}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
subject=${SUBJECT:-S6}
read -ra flags <<< "${EVALUATE_FLAGS:-}"
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }
mkdir -p "$out"
for t in $temperatures; do
  OMP_NUM_THREADS=1 "$bin" evaluate --data "$data" --test-subjects "$subject" --actions all --temperature "$t" \
    --checkpoint "$run/best.safetensors" --recognizer "$recognizer" --out "$out/${subject}_t$t" "${flags[@]}" \
    > "$out/${subject}_t$t.txt" 2>&1
done
python3 - "$out" "$subject" $temperatures <<'PY'
import json, sys
out, subject, temps = sys.argv[1], sys.argv[2], sys.argv[3:]
print(f"{subject}: ACTOR's measures of each action's samples, and the realism of prior samples, by temperature")
print(f"{'t':>5} {'accuracy':>9} {'FID':>7} {'div/real':>9} {'mm/real':>8} {'div/train':>10} {'mm/train':>9} "
      f"{'C2ST tr.':>9} {'Frechet tr.':>12} {'speed':>6} {'accel':>6}")
for t in temps:
    j = json.load(open(f"{out}/{subject}_t{t}/evaluation.json"))
    r = j["recognized"]
    real, s, train = r["real_held_out"], r["samples"], r["real_training"]
    m = lambda d, k: d[k]["mean"]
    f = j["sample_to_real_by_feature"]
    print(f"{t:>5} {m(s,'accuracy'):9.3f} {m(s,'fid'):7.2f} {m(s,'diversity')/m(real,'diversity'):9.2f} "
          f"{m(s,'multimodality')/m(real,'multimodality'):8.2f} {m(s,'diversity')/m(train,'diversity'):10.2f} "
          f"{m(s,'multimodality')/m(train,'multimodality'):9.2f} {j['c2st_samples_vs_training']:9.3f} "
          f"{j['frechet_samples_vs_training']:12.2f} {f['speed (mean |velocity|)']:6.2f} "
          f"{f['acceleration (mean |acceleration|)']:6.2f}")
PY
