#!/usr/bin/python3
"""The table and plot of bench/scaling.sh's runs (docs/performance.md).

Usage: bench/scaling_table.py OUT   writes OUT/scaling.png and prints the markdown table.
"""
import glob
import json
import os
import socket
import sys
import time

out = sys.argv[1]
runs = {}
for path in glob.glob(f"{out}/ours-*.json"):
    H, B, T = (int(x) for x in os.path.basename(path)[5:-5].split("-"))
    ours = json.load(open(path))
    torch = json.load(open(f"{out}/torch-{H}-{B}-{T}.json"))
    runs[(H, B, T)] = (ours, torch)

cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print(f"One training step, D 54, Z 64, float32; {socket.gethostname()}: {cpu}, {os.cpu_count()} cores; "
      f"{time.strftime('%Y-%m-%d')}; ours at its default threads, PyTorch at its default.\n")
print("| H | B | T | GFLOP | ours ms | PyTorch ms | speed-up | ours GFLOP/s | of the ceiling | ours MiB | PyTorch MiB |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for (H, B, T), (o, t) in sorted(runs.items()):
    print(f"| {H} | {B} | {T} | {o['gflop_per_step']:.2f} | {o['ms_per_step_median']:.1f} | "
          f"{t['ms_per_step_median']:.1f} | {t['ms_per_step_median'] / o['ms_per_step_median']:.2f}× | "
          f"{o['gflops']:.0f} | {100 * o['ceiling_fraction']:.0f}% | {o['peak_rss_mb']:.0f} | {t['peak_rss_mb']:.0f} |")
ceilings = sorted(o["gemm_ceiling_gflops"] for o, _ in runs.values())
print(f"\nThe GEMM ceiling (1024³, both cores) measured in the runs: {ceilings[0]:.0f} to {ceilings[-1]:.0f} GFLOP/s, "
      f"median {ceilings[len(ceilings) // 2]:.0f}.")

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.4))
colors = {256: "tab:blue", 512: "tab:orange", 1024: "tab:green"}
markers = {8: "o", 32: "s", 128: "^"}
# One line a (H, B), over T: its work grows with T alone, so the lines show batch and size apart.
for H in sorted({k[0] for k in runs}):
    for B in sorted({k[1] for k in runs if k[0] == H}):
        keys = sorted((k for k in runs if k[:2] == (H, B)), key=lambda k: k[2])
        flop = [runs[k][0]["gflop_per_step"] for k in keys]
        c, m = colors.get(H), markers.get(B, "o")
        left.loglog(flop, [runs[k][0]["ms_per_step_median"] for k in keys], "-", marker=m, color=c)
        left.loglog(flop, [runs[k][1]["ms_per_step_median"] for k in keys], "--", marker=m, color=c, alpha=0.45,
                    markerfacecolor="none")
        right.semilogx(flop, [100 * runs[k][0]["ceiling_fraction"] for k in keys], "-", marker=m, color=c)
from matplotlib.lines import Line2D
handles = [Line2D([], [], color=c, label=f"H {H}") for H, c in colors.items()]
handles += [Line2D([], [], color="gray", marker=m, linestyle="none", label=f"B {B}") for B, m in markers.items()]
handles += [Line2D([], [], color="gray", label="ours (T 25, 50, 100)"),
            Line2D([], [], color="gray", linestyle="--", alpha=0.45, label="PyTorch")]
left.set_xlabel("GFLOP a step (products only)")
left.set_ylabel("ms a step (median)")
left.set_title("step time against work")
left.legend(handles=handles, fontsize=7)
left.grid(True, which="both", alpha=0.3)
right.set_xlabel("GFLOP a step")
right.set_ylabel("% of the GEMM ceiling")
right.set_title("ours: fraction of the machine's product rate")
right.set_ylim(0, 100)
right.legend(handles=handles[:6], fontsize=7)
right.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(f"{out}/scaling.png", dpi=110)
