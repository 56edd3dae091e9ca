#!/usr/bin/env bash
# The recognizer's settings, chosen on the validation subject S6 (issue 29): each variant's best
# S6 accuracy over its 6,000 steps. The test subject S5 is not read (no --score-test).
#   scripts/recognizer_ablation.sh BINARY DATA OUT SEED [VARIANT...]   (default: every variant)
set -euo pipefail
bin=$1 data=$2 out=$3 seed=$4
shift 4
declare -A flags=(
  [default]=""
  [no_mirror]="--no-mirror"
  [speed]="--speed-min 0.8 --speed-max 1.25"
  [decay]="--weight-decay 0.1"
  [offsets]="--person-offsets 1"
  [offsets_half]="--person-offsets 0.5"
)
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(default no_mirror speed decay)
mkdir -p "$out"
for name in "${variants[@]}"; do
  # shellcheck disable=SC2086
  "$bin" recognizer train --data "$data" --threads 1 --seed "$seed" --out "$out/${name}_seed$seed" ${flags[$name]} \
    > "$out/${name}_seed$seed.log" 2>&1
  best=$(grep -o 'validation accuracy [0-9.]*' "$out/${name}_seed$seed.log" | awk '{print $3}' | sort -g | tail -1)
  echo "$name seed $seed: best S6 accuracy $best"
done
