#!/usr/bin/env bash
# A two-rank run on the real Human3.6M data, as a user would drive it (docs/distributed.md): train
# under mpirun, stop it with Ctrl-C (SIGINT to mpirun) mid-run, resume it with two ranks to the end,
# and check what it left: the checkpoints load, the log has each step once, and the resumed run
# ends where one process would (its final validation beside a run of one process).
#
# Usage: bench/distributed_run.sh   Environment: H36M_DIR (../shared/data/h36m), STEPS (600),
#   MWAE_BINARY (build/release/apps/motion-wae), OUT (out/distributed-run)
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${MWAE_BINARY:-build/release/apps/motion-wae}
data=${H36M_DIR:-../shared/data/h36m}
steps=${STEPS:-600}
out=${OUT:-out/distributed-run}
[[ -x $bin ]] || { echo "no $bin: build first (scripts/setup.sh build/release) or set MWAE_BINARY" >&2; exit 2; }
[[ -d $data ]] || { echo "no Human3.6M folder $data: set H36M_DIR" >&2; exit 2; }
if [[ $(id -u) -eq 0 ]]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
rm -rf "$out"
mkdir -p "$out"
args=(train --data "$data" --hidden 256 --batch 32 --steps "$steps" --log-every 50 --checkpoint-every 100)

echo "== two ranks, stopped with SIGINT to mpirun at about half the steps"
mpirun --oversubscribe -np 2 "$bin" "${args[@]}" --out "$out/two" > "$out/first.log" 2>&1 &
pid=$!
# Half the run: wait for the log row of step steps/2.
until grep -q "^$((steps / 2))," "$out/two/train_log.csv" 2>/dev/null; do
  kill -0 $pid 2>/dev/null || { cat "$out/first.log"; echo "the run ended before it was stopped" >&2; exit 1; }
  sleep 0.2
done
start=$(date +%s%N)
kill -INT $pid
status=0
wait $pid || status=$?
echo "mpirun exited with $status, $((($(date +%s%N) - start) / 1000000)) ms after SIGINT"
grep -E "interrupted|error" "$out/first.log" || true
stopped=$(python3 -c 'import json, struct, sys
f = open(sys.argv[1], "rb"); n = struct.unpack("<Q", f.read(8))[0]
print(json.loads(f.read(n))["__metadata__"].get("step", "?"))' "$out/two/last.safetensors")
echo "last.safetensors holds step $stopped"

echo "== two ranks, resumed to step $steps"
mpirun --oversubscribe -np 2 "$bin" "${args[@]}" --out "$out/two" --resume "$out/two/last.safetensors" \
  > "$out/resumed.log" 2>&1
tail -n 4 "$out/resumed.log"

echo "== one process, straight to step $steps (the same run)"
"$bin" "${args[@]}" --out "$out/one" > "$out/one.log" 2>&1

python3 - "$out" <<'PY'
import csv, sys
out = sys.argv[1]
rows = {name: list(csv.DictReader(open(f"{out}/{name}/train_log.csv"))) for name in ("two", "one")}
steps = [int(r["step"]) for r in rows["two"]]
assert steps == sorted(set(steps)), f"the resumed log repeats or skips steps: {steps}"
print(f"the two-rank log: {len(steps)} rows, steps {steps[0]} to {steps[-1]}, each once")
print("| step | val_reconstruction, 2 ranks (stopped, resumed) | 1 process | train_mmd, 2 ranks | 1 process |")
print("|---:|---:|---:|---:|---:|")
for a, b in zip(rows["two"], rows["one"]):
    if int(a["step"]) % 100 == 0:
        print(f"| {a['step']} | {a['val_reconstruction']} | {b['val_reconstruction']} | {a['train_mmd']} | {b['train_mmd']} |")
PY
