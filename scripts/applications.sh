#!/usr/bin/env bash
# docs/applications.md's tables and pictures, all with one trained model: predict's settings chosen
# on the validation subject S6, then predict on every action of the held-out S5; complete (legs, a
# gap) on S6 and S5; denoise and analogy on S5. About 20 minutes on 2 cores.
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

# 1. predict's settings on S6 (walking and walking dog): the defaults are lr 0.01 and motion scale 0.5.
for v in "lr0.05-scale1:--lr 0.05 --motion-scale 1" "scale1:--motion-scale 1" "defaults:" "scale0.25:--motion-scale 0.25" \
         "prior0.01:--prior-weight 0.01" "starts16:--starts 16" "encoder:--iterations 0 --starts 1"; do
  name=${v%%:*}
  # shellcheck disable=SC2086  # the flags are words
  "$bin" predict --checkpoint "$checkpoint" --data "$data" --test-subjects S6 --actions walking,walkingdog ${v#*:} \
    --out "$out/predict-s6-$name" > "$out/predict-s6-$name.txt" 2>&1
  echo "== predict on S6, $name"; sed -n '/^action/,/^the fit/p' "$out/predict-s6-$name.txt"
done
# 2. predict with the defaults on every action of S6, then of S5 (each with its worst windows)
"$bin" predict --checkpoint "$checkpoint" --data "$data" --test-subjects S6 --actions all --out "$out/predict-s6" \
  > "$out/predict-s6.txt" 2>&1
echo "== predict on S6, every action"; sed -n '/^action/,/^the fit/p' "$out/predict-s6.txt"

"$bin" predict --checkpoint "$checkpoint" --data "$data" --actions all --out "$out/predict" > "$out/predict.txt" 2>&1
echo "== predict on S5"; sed -n '/^action/,/^the fit/p' "$out/predict.txt"

# 3. complete: the settings on S6, then S5
for subject in S6 S5; do
  for v in "legs:--joints legs" "legs-prior1:--joints legs --prior-weight 1" "legs-rounds3:--joints legs --rounds 3" \
           "gap:--gap 20,10"; do
    echo "== complete on $subject, ${v%%:*}"
    # shellcheck disable=SC2086
    "$bin" complete --checkpoint "$checkpoint" --data "$data" --test-subjects "$subject" ${v#*:} \
      --out "$out/complete-$subject-${v%%:*}" 2> /dev/null | sed -n '/^method/,$p'
  done
done
echo "== denoise"
"$bin" denoise --checkpoint "$checkpoint" --data "$data" --out "$out/denoise" 2> /dev/null
"$bin" analogy --checkpoint "$checkpoint" --data "$data" --a S1/walking_1:100 --b S1/walkingdog_1:100 \
  --c S5/walking_1:100 --out "$out/analogy"
mkdir -p docs/images/applications
# the picture: the first window of walking and walking dog (the table's fit, these windows alone)
"$bin" predict --checkpoint "$checkpoint" --data "$data" --actions walking,walkingdog --out "$out/predict-walking" > /dev/null 2>&1
cp "$out/predict-walking/predictions.png" docs/images/applications/predictions.png
cp "$out/analogy/analogy.png" docs/images/applications/analogy.png
