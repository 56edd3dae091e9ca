#!/usr/bin/env bash
# Data-parallel training on this machine (docs/distributed.md): one training step of the model at
# H = 256 and H = 1024 (batch 32, T 50), as 1 process × 2 threads against 2 processes × 1 thread
# under mpirun, with the time a step spends in the ranks' messages (the gradients' allreduce, the
# codes' gather, and the waiting for the slower rank).
#
# Usage: bench/distributed.sh
# Environment: ROUNDS (5), STEPS_256 (30), STEPS_1024 (8), MWAE_BINARY (build/release/apps/motion-wae),
#   OUT (out/distributed: the raw JSON and the table).
#
# The two settings alternate, ROUNDS times, so that a change in the shared machine's load falls on
# both; each figure is the median over rounds of a run's median step.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${MWAE_BINARY:-build/release/apps/motion-wae}
rounds=${ROUNDS:-5}
out=${OUT:-out/distributed}
scripts/install-packages.sh openmpi-bin python3
[[ -x $bin ]] || { echo "no $bin: build first (scripts/setup.sh build/release) or set MWAE_BINARY" >&2; exit 2; }
if [[ $(id -u) -eq 0 ]]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
mkdir -p "$out"
rm -f "$out"/*.json

last_json() { tail -n 1 "$1" > "$2"; python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$2"; }

for H in 256 1024; do
  steps_var=STEPS_$H
  steps=${!steps_var:-$([[ $H == 256 ]] && echo 30 || echo 8)}
  for ((r = 1; r <= rounds; r++)); do
    echo "== H $H, round $r of $rounds: 1 process × 2 threads, $steps steps"
    "$bin" bench --hidden "$H" --batch 32 --frames 50 --steps "$steps" --threads 2 --json --out "$out/one-$H" \
      > "$out/one-$H-$r.log"
    last_json "$out/one-$H-$r.log" "$out/one-$H-$r.json"
    echo "== H $H, round $r of $rounds: 2 processes × 1 thread, $steps steps"
    mpirun --oversubscribe -np 2 "$bin" bench --hidden "$H" --batch 32 --frames 50 --steps "$steps" --threads 1 --json \
      --out "$out/two-$H" > "$out/two-$H-$r.log"
    last_json "$out/two-$H-$r.log" "$out/two-$H-$r.json"
  done
done

# For the scaling model (bench/scaling_model.py): a step of one machine at the per-rank batches that
# N machines would run, 32 / N clips each.
for H in 256 1024; do
  steps_var=STEPS_$H
  steps=${!steps_var:-$([[ $H == 256 ]] && echo 30 || echo 8)}
  for b in 16 8 4 2; do
    echo "== H $H: 1 process × 2 threads at batch $b, $steps steps"
    "$bin" bench --hidden "$H" --batch "$b" --frames 50 --steps "$steps" --threads 2 --json --out "$out/batch-$H" \
      > "$out/batch-$H-$b.log"
    last_json "$out/batch-$H-$b.log" "$out/batch-$H-$b.json"
  done
done

python3 - "$out" "$rounds" <<'PY'
import json, os, socket, statistics, sys, time

out, rounds = sys.argv[1], int(sys.argv[2])
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
lines = [f"# Data-parallel step on {socket.gethostname()}: {cpu}, {os.cpu_count()} cores",
         f"# {time.strftime('%Y-%m-%d')}, batch 32, T 50; medians over {rounds} alternating rounds",
         "",
         "| H | parameters | 1 × 2 threads ms | 2 × 1 thread ms | steps/s 1 × 2 | steps/s 2 × 1 | 2 × 1 / 1 × 2 | exchanging ms (share) |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|"]
for H in (256, 1024):
    one = [json.load(open(f"{out}/one-{H}-{r}.json")) for r in range(1, rounds + 1)]
    two = [json.load(open(f"{out}/two-{H}-{r}.json")) for r in range(1, rounds + 1)]
    a = statistics.median(j["ms_per_step_median"] for j in one)
    b = statistics.median(j["ms_per_step_median"] for j in two)
    x = statistics.median(j["exchange_ms_per_step_median"] for j in two)
    p = one[0]["parameters"]
    lines.append(f"| {H} | {p:,} | {a:.1f} | {b:.1f} | {1e3 / a:.1f} | {1e3 / b:.1f} | "
                 f"{a / b:.2f} | {x:.2f} ({100 * x / b:.0f}%) |")
text = "\n".join(lines) + "\n"
open(f"{out}/table.md", "w").write(text)
print(text)
PY
python3 bench/scaling_model.py "$out" | tee "$out/scaling.md"
