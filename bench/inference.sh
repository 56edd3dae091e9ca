#!/usr/bin/env bash
# Inference, ours against PyTorch's (docs/performance.md): the model's work in `sample` (decoding
# 1,000 prior samples), in `reconstruct` and `evaluate` (encoding and decoding 256 clips) and in
# `predict` (an iteration of the code fit: 120 windows × 4 starts through the decoder, forward and
# backward, Adam on the codes), at H = 256 and 1024, T 50. motion-wae bench --inference and
# bench/torch_wae.py --inference (torch.no_grad() for the first two) alternate, ROUNDS times.
#
# Usage: bench/inference.sh   Environment: ROUNDS (3), FIT_256 (5), FIT_1024 (2) timed fit iterations,
#   MWAE_BINARY (build/release/apps/motion-wae), OUT (out/inference)
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${MWAE_BINARY:-build/release/apps/motion-wae}
py=/usr/bin/python3  # Debian's, the one with torch
rounds=${ROUNDS:-3}
out=${OUT:-out/inference}
scripts/install-packages.sh python3-torch libopenblas0-pthread
[[ -x $bin ]] || { echo "no $bin: build first (scripts/setup.sh build/release) or set MWAE_BINARY" >&2; exit 2; }
mkdir -p "$out"
rm -f "$out"/*.json

last_json() { tail -n 1 "$1" > "$2"; $py -c 'import json, sys; json.load(open(sys.argv[1]))' "$2"; }

for H in 256 1024; do
  fit_var=FIT_$H
  fit=${!fit_var:-$([[ $H == 256 ]] && echo 5 || echo 2)}
  for ((r = 1; r <= rounds; r++)); do
    echo "== H $H, round $r of $rounds: ours, then pytorch"
    "$bin" bench --inference --hidden "$H" --fit-iterations "$fit" --json --out "$out/ours" > "$out/ours-$H-$r.log"
    last_json "$out/ours-$H-$r.log" "$out/ours-$H-$r.json"
    $py bench/torch_wae.py --inference --hidden "$H" --fit-iterations "$fit" --threads -1 --json > "$out/torch-$H-$r.log"
    last_json "$out/torch-$H-$r.log" "$out/torch-$H-$r.json"
  done
done

$py - "$out" "$rounds" <<'PY'
import json, os, socket, statistics, sys, time
out, rounds = sys.argv[1], int(sys.argv[2])
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print(f"Inference, T 50, D 54, Z 64, float32; medians of {rounds} alternating rounds; {socket.gethostname()}: {cpu}, "
      f"{os.cpu_count()} cores; {time.strftime('%Y-%m-%d')}.\n")
print("| H | work | ours ms | PyTorch ms | speed-up |")
print("|---:|---|---:|---:|---:|")
work = [("decode_1000_ms", "decode 1,000 prior samples (sample)"),
        ("reconstruct_256_ms", "encode and decode 256 clips (reconstruct, evaluate)"),
        ("fit_iteration_ms", "one code-fit iteration, 480 codes (predict runs 200)")]
for H in (256, 1024):
    ours = [json.load(open(f"{out}/ours-{H}-{r}.json")) for r in range(1, rounds + 1)]
    torch = [json.load(open(f"{out}/torch-{H}-{r}.json")) for r in range(1, rounds + 1)]
    for key, name in work:
        a = statistics.median(j[key] for j in ours)
        b = statistics.median(j[key] for j in torch)
        print(f"| {H} | {name} | {a:.1f} | {b:.1f} | {b / a:.2f}× |")
PY
