#!/usr/bin/env bash
# docs/applications.md's tables and pictures: predict (with how the fit's settings move it),
# complete, denoise and analogy, all with one trained model. About 5 minutes on 2 cores.
#
# Usage: scripts/applications.sh CHECKPOINT [H36M_DIR] [OUT]   (defaults ../shared/data/h36m, out/applications)
set -euo pipefail
cd "$(dirname "$0")/.."

checkpoint=${1:?usage: scripts/applications.sh CHECKPOINT [H36M_DIR] [OUT]}
data=${2:-../shared/data/h36m}
out=${3:-out/applications}
bin=${MWAE_BINARY:-build/release/apps/motion-wae}
[[ -x $bin ]] || { echo "build first: scripts/setup.sh build/release (or set MWAE_BINARY)" >&2; exit 2; }
mkdir -p "$out"

for v in "defaults:" "iterations500:--iterations 500" "starts16:--starts 16" "lr0.01:--lr 0.01" \
         "prior0.01:--prior-weight 0.01" "encoder:--iterations 0 --starts 1"; do
  name=${v%%:*}
  # shellcheck disable=SC2086  # the flags are words
  "$bin" predict --checkpoint "$checkpoint" --data "$data" --actions walking,walkingdog ${v#*:} \
    --out "$out/predict-$name" > "$out/predict-$name.txt"
  echo "== predict $name"; sed -n '/^action/,/^the fit/p' "$out/predict-$name.txt"
done
for v in "legs:--joints legs" "legs-prior0.01:--joints legs --prior-weight 0.01" \
         "legs-prior0.1:--joints legs --prior-weight 0.1" "gap:--gap 20,10"; do
  echo "== complete ${v%%:*}"
  # shellcheck disable=SC2086
  "$bin" complete --checkpoint "$checkpoint" --data "$data" ${v#*:} --out "$out/complete-${v%%:*}" 2> /dev/null
done
echo "== denoise"
"$bin" denoise --checkpoint "$checkpoint" --data "$data" --out "$out/denoise" 2> /dev/null
"$bin" analogy --checkpoint "$checkpoint" --data "$data" --a S1/walking_1:100 --b S1/walkingdog_1:100 \
  --c S5/walking_1:100 --out "$out/analogy"
mkdir -p docs/images/applications
cp "$out/predict-defaults/predictions.png" docs/images/applications/predictions.png
cp "$out/analogy/analogy.png" docs/images/applications/analogy.png
