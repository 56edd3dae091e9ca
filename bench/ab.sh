#!/usr/bin/env bash
# Two builds of motion-wae side by side: the training step of each, alternating A then B, ROUNDS
# times, at each size; per size the median of each side's per-run medians and the ratio B/A of
# each round. For a change to the step's code: build A from the commit before it (git worktree)
# and B from the change, then run this with nothing else on the machine.
#
# Usage: bench/ab.sh A_BINARY B_BINARY [SIZE...]   a SIZE is H:B:T (default: 256:32:50 1024:32:50 1024:8:50)
# Environment: ROUNDS (5), STEPS (motion-wae bench's --steps: 40 at H ≤ 256, 10 above), OUT (out/ab)
set -euo pipefail
(($# >= 2)) || { sed -n '2,9p' "$0" >&2; exit 2; }
a=$1 b=$2
shift 2
sizes=("$@")
((${#sizes[@]})) || sizes=(256:32:50 1024:32:50 1024:8:50)
rounds=${ROUNDS:-5}
out=${OUT:-out/ab}
mkdir -p "$out"
rm -f "$out"/*.json
for bin in "$a" "$b"; do [[ -x $bin ]] || { echo "ab.sh: no executable $bin" >&2; exit 2; }; done

for size in "${sizes[@]}"; do
  IFS=: read -r H B T <<< "$size"
  steps=${STEPS:-$((H <= 256 ? 40 : 10))}
  for ((r = 1; r <= rounds; r++)); do
    for side in A B; do
      bin=$a
      [[ $side == B ]] && bin=$b
      "$bin" bench --hidden "$H" --batch "$B" --frames "$T" --steps "$steps" --json --out "$out/run" |
        tail -n 1 > "$out/$side-$H-$B-$T-$r.json"
    done
  done
done

python3 - "$out" "$rounds" "$a" "$b" "${sizes[@]}" <<'EOF'
import json, os, statistics, sys

out, rounds, a, b, sizes = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5:]
def run(side, size, r):
    return json.load(open(os.path.join(out, f"{side}-{size.replace(':', '-')}-{r}.json")))
print(f"A: {a}\nB: {b}\n{rounds} alternating rounds; ms a step (median of each run's steps)\n")
print("| H:B:T | A ms | B ms | B/A (median) | B/A each round | A of ceiling | B of ceiling |")
print("|---|---:|---:|---:|---|---:|---:|")
for size in sizes:
    A = [run("A", size, r) for r in range(1, rounds + 1)]
    B = [run("B", size, r) for r in range(1, rounds + 1)]
    ratios = [y["ms_per_step_median"] / x["ms_per_step_median"] for x, y in zip(A, B)]
    med = lambda runs, key: statistics.median(x[key] for x in runs)
    print(f"| {size} | {med(A, 'ms_per_step_median'):.1f} | {med(B, 'ms_per_step_median'):.1f} | "
          f"{statistics.median(ratios):.3f} | {' '.join(f'{q:.2f}' for q in ratios)} | "
          f"{med(A, 'ceiling_fraction'):.0%} | {med(B, 'ceiling_fraction'):.0%} |")
EOF
