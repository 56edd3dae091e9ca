#!/usr/bin/env python3
"""A model of a data-parallel step on N machines (docs/distributed.md), from the steps that
bench/distributed.sh measured on this one.

Usage: bench/scaling_model.py OUT   (OUT: bench/distributed.sh's folder, out/distributed)

The step of N machines, each with this machine's two cores, the global batch B = 32 split over them:

  T(N) = C(B / N) + A(N)
  C(b)  the step of one machine at batch b: measured (bench/distributed.sh, batch 32, 16, ..., 2)
  A(N)  a ring allreduce of the gradients: 2(N - 1) messages, each of S / N bytes, one after the
        other, S = 4 bytes × parameters; A(N) = 2(N - 1) · (alpha + S / (N · bw))

Assumptions, stated: the machines are alike and their network is a ring at full duplex bandwidth bw
with a per-message latency alpha; nothing overlaps (the sum is taken after the backward sweep, as
nn/distributed does); the gather of the codes (B × Z floats) and the loss's few values cost one
latency each, counted in A as 2 messages more; a machine's step at batch b is C(b), whatever the
others do (no straggler). With a batch per machine of 32 (weak scaling, B = 32 N) C stays C(32).
"""
import json
import sys

out = sys.argv[1]
networks = [("10 Gb/s Ethernet", 1.1e9, 30e-6), ("100 Gb/s InfiniBand", 11e9, 3e-6)]
nodes = [1, 2, 4, 8, 16]

def load(path):
    with open(path) as f:
        return json.load(f)

print("# The scaling model (bench/scaling_model.py; C from this machine, 2 cores a machine)\n")
for H in (256, 1024):
    one = load(f"{out}/one-{H}-1.json")
    params = one["parameters"]
    S = 4.0 * params
    C = {32: sorted(load(f"{out}/one-{H}-{r}.json")["ms_per_step_median"] for r in range(1, 6))[2] / 1e3}
    for b in (16, 8, 4, 2):
        C[b] = load(f"{out}/batch-{H}-{b}.json")["ms_per_step_median"] / 1e3
    print(f"## H {H}: {params:,} parameters, S = {S / 1e6:.1f} MB a step's gradients; "
          f"C(32) = {1e3 * C[32]:.1f} ms\n")
    print("| N | batch a machine | C ms | " + " | ".join(f"A ms, {n}" for n, _, _ in networks) + " | "
          + " | ".join(f"speed-up, {n}" for n, _, _ in networks) + " | "
          + " | ".join(f"weak-scaling efficiency, {n}" for n, _, _ in networks) + " |")
    print("|---:" * (3 + 3 * len(networks)) + "|")
    for N in nodes:
        b = 32 // N
        row = [str(N), str(b), f"{1e3 * C[b]:.1f}"]
        A = [0.0 if N == 1 else 2 * (N - 1) * (alpha + S / (N * bw)) + 2 * alpha for _, bw, alpha in networks]
        row += [f"{1e3 * a:.1f}" for a in A]
        row += [f"{C[32] / (C[b] + a):.2f}×" for a in A]
        row += [f"{100 * C[32] / (C[32] + a):.0f}%" for a in A]
        print("| " + " | ".join(row) + " |")
    print()
