#!/usr/bin/env bash
# One training step of the model (docs/model.md), ours against PyTorch's, at H = 256 and H = 1024,
# batch 32, T 50: median ms a step, the ratio, peak memory, and the machine it ran on.
#
# Usage: bench/compare.sh
# Environment: ROUNDS (5), STEPS_256 (40), STEPS_1024 (10), THREADS (ours' --threads; 0: its default),
#   MWAE_BINARY (build/release/apps/motion-wae), OUT (out/compare: the raw JSON and the table),
#   TORCH_LD_LIBRARY_PATH (torch's runs only: another libblas.so.3 to try).
#
# PyTorch's products go through the system's libblas.so.3. With only Ceres's dependencies
# installed, Debian's alternatives point it at ATLAS, a generic serial build that multiplies at a
# third of OpenBLAS's rate; the peer a user would run has OpenBLAS, so this installs it
# (libopenblas0-pthread, which takes over the alternative) with python3-torch when they are missing.
#
# The two sides alternate, ours then torch, ROUNDS times, so that a change in the machine's load
# (it is shared) falls on both rather than on whichever ran second. Each side's figure is the median
# over rounds of its per-run median. PyTorch's thread setting is chosen in the first round of each H
# (bench/torch_wae.py tries its default and torch:BLAS threads 1:1, 2:2, 2:1) and reused after.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=${MWAE_BINARY:-build/release/apps/motion-wae}
py=/usr/bin/python3  # Debian's, the one with torch
rounds=${ROUNDS:-5}
threads=${THREADS:-0}
out=${OUT:-out/compare}
scripts/install-packages.sh python3-torch libopenblas0-pthread
[[ -x $bin ]] || { echo "no $bin: build first (scripts/setup.sh build/release) or set MWAE_BINARY" >&2; exit 2; }
$py -c 'import torch' 2>/dev/null || { echo "$py has no torch: apt-get install python3-torch" >&2; exit 2; }
mkdir -p "$out"
rm -f "$out"/*.json

# The last line of a run is its JSON object; the rest is for the log.
last_json() { tail -n 1 "$1" > "$2"; $py -c 'import json, sys; json.load(open(sys.argv[1]))' "$2"; }

for H in 256 1024; do
  steps_var=STEPS_$H
  steps=${!steps_var:-$([[ $H == 256 ]] && echo 40 || echo 10)}
  torch_threads=0  # round 1: try the candidates
  for ((r = 1; r <= rounds; r++)); do
    echo "== H $H, round $r of $rounds: ours, $steps steps"
    "$bin" bench --hidden "$H" --batch 32 --frames 50 --steps "$steps" --threads "$threads" --json \
      --out "$out/ours-$H" > "$out/ours-$H-$r.log"
    last_json "$out/ours-$H-$r.log" "$out/ours-$H-$r.json"
    echo "== H $H, round $r of $rounds: pytorch, $steps steps, --threads $torch_threads"
    LD_LIBRARY_PATH=${TORCH_LD_LIBRARY_PATH:+$TORCH_LD_LIBRARY_PATH:}${LD_LIBRARY_PATH:-} \
      $py bench/torch_wae.py --hidden "$H" --batch 32 --frames 50 --steps "$steps" --threads "$torch_threads" --json \
      > "$out/torch-$H-$r.log"
    last_json "$out/torch-$H-$r.log" "$out/torch-$H-$r.json"
    if ((r == 1)); then
      # the winner: "default" keeps the environment as it is, "t:b" sets torch and BLAS threads
      torch_threads=$($py -c 'import json, sys; print(json.load(open(sys.argv[1]))["setting"])' "$out/torch-$H-1.json")
    fi
  done
done

$py - "$out" "$rounds" <<'EOF'
import json, os, socket, statistics, sys, time

out, rounds = sys.argv[1], int(sys.argv[2])
load = lambda side, H: [json.load(open(f"{out}/{side}-{H}-{r}.json")) for r in range(1, rounds + 1)]
# A VM's model name may be only "AMD EPYC": the family and model tell its generation (AMD's 25 is
# Zen 3/4, 26 is Zen 5), and AVX-512 doubles Eigen's vector width.
info = {}
for l in open("/proc/cpuinfo"):
    k, _, v = l.partition(":")
    info.setdefault(k.strip(), v.strip())
cpu = (f"{info.get('model name', '?')} (family {info.get('cpu family', '?')}, model {info.get('model', '?')}, "
       f"{'with' if 'avx512f' in info.get('flags', '').split() else 'without'} AVX-512)")
machine = f"{cpu}, {os.cpu_count()} cores, {socket.gethostname()}, {time.strftime('%Y-%m-%d %H:%M %Z')}"

rows, summary = [], {"machine": machine, "rounds": rounds, "sizes": []}
for H in (256, 1024):
    ours, torch = load("ours", H), load("torch", H)
    med = lambda runs: statistics.median(j["ms_per_step_median"] for j in runs)
    o, t = med(ours), med(torch)
    per_round = lambda runs: ", ".join("%.1f" % j["ms_per_step_median"] for j in runs)
    cand = ", ".join("%s: %.0f" % (c["setting"], c["ms_per_step_median"]) for c in torch[0].get("candidates", []))
    print(f"H {H}: ours {o:.1f} ms ({ours[0]['threads']} threads; rounds {per_round(ours)}), "
          f"pytorch {t:.1f} ms (threads torch:BLAS {torch[-1]['setting']}; rounds {per_round(torch)}; "
          f"round 1 tried {cand or '-'})")
    # each round's GEMM ceiling is measured in its own run, so the fraction is a median of rounds too
    frac = [100 * j["ceiling_fraction"] for j in ours]
    peak = [100 * j["peak_fraction"] for j in ours if "peak_fraction" in j]
    speedups = [t_r["ms_per_step_median"] / o_r["ms_per_step_median"] for o_r, t_r in zip(ours, torch)]
    print(f"      ours at {statistics.median(j['gflops'] for j in ours):.1f} GFLOP/s, "
          f"{statistics.median(frac):.0f}% of its GEMM ceiling (rounds {min(frac):.0f}-{max(frac):.0f}%), "
          f"{statistics.median(peak) if peak else float('nan'):.0f}% of the FMA peak; "
          f"PyTorch / ours by round: {', '.join('%.2f' % x for x in speedups)}; "
          f"torch's BLAS: {', '.join(torch[0].get('blas', [])) or '?'}")
    if all("phase_ms_median" in j for j in ours):
        phase = {p: statistics.median(j["phase_ms_median"][p] for j in ours) for p in ("forward", "backward", "update")}
        print("      ours' phases (median of rounds): " + ", ".join(f"{p} {ms:.1f} ms" for p, ms in phase.items()))
    rss_o, rss_t = max(j["peak_rss_mb"] for j in ours), max(j["peak_rss_mb"] for j in torch)
    rows.append(f"| {H} | {o:.1f} | {t:.1f} | {o / t:.2f} | {t / o:.2f}× | {rss_o:.0f} | {rss_t:.0f} |")
    summary["sizes"].append({"hidden": H, "ours_ms": o, "pytorch_ms": t, "ratio_ours_over_pytorch": o / t,
                             "ours_threads": ours[0]["threads"], "pytorch_threads": torch[-1]["setting"],
                             "ours_peak_rss_mb": rss_o,
                             "ceiling_percent_median": statistics.median(frac),
                             "peak_percent_median": statistics.median(peak) if peak else None, "speedup_by_round": speedups, "pytorch_peak_rss_mb": rss_t,
                             "pytorch_version": torch[0]["version"], "pytorch_blas": torch[0].get("blas")})
    blas = sorted({os.path.basename(b) for b in torch[0].get("blas", []) if "dnnl" not in b}) or ["?"]

table = "\n".join([
    f"One training step, batch 32, T 50, D 54, Z 64, float32; median of {rounds} alternating rounds; "
    f"PyTorch {summary['sizes'][0]['pytorch_version']} ({', '.join(blas)}) at its best thread setting. {machine}.",
    "",
    "| H | ours ms/step | PyTorch ms/step | ours / PyTorch | speed-up (PyTorch / ours) | ours peak MiB | PyTorch peak MiB |",
    "|---:|---:|---:|---:|---:|---:|---:|",
    *rows])
print("\n" + table)
open(f"{out}/compare.md", "w").write(table + "\n")
json.dump(summary, open(f"{out}/compare.json", "w"), indent=2)
print(f"\n(raw runs, compare.md and compare.json in {out})")
EOF
