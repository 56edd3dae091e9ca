#!/usr/bin/python3
"""The PyTorch peer of `motion-wae bench`: one training step of the same model (docs/model.md).

Shapes: T frames, B batch, D dims, H hidden, Z latent. Clips are time-major [T, B, D], as ours.

  /usr/bin/python3 bench/torch_wae.py --hidden 256 --steps 20 --json   # tries the thread settings
  /usr/bin/python3 bench/torch_wae.py --hidden 1024 --steps 5 --threads 2
  /usr/bin/python3 bench/torch_wae.py --check [--checkpoint out/run/final.safetensors]

Run it with Debian's /usr/bin/python3 (python3-torch); a pyenv python3 has no torch.

The step mirrors wae::Trainer::run: encode, decode feeding back its own output, reconstruction +
0.1·MMD against fresh prior samples, backward, clip the global gradient norm at 5, Adam (lr 1e-3).
The data are fixed random tensors: the time of a step does not depend on their values.

Threads: torch 1.13 defaults to OMP_NUM_THREADS, else hardware_concurrency() / 2 on x86-64 (it
assumes two hyper-threads a core), which is 1 on a 2-vCPU machine. Its float matrix products go
to whatever libblas.so.3 is (Debian's alternatives: ATLAS here, serial, so torch's threads only
split the elementwise work; OpenBLAS if installed, which has its own pool of as many threads as
cores). Two pools of two threads each on two cores fight, so the settings are pairs: torch's
threads and the BLAS's. --threads 0 therefore measures the default (torch 1, OpenBLAS 2), 1:1, 2:2
and 2:1, each in a fresh process (so that thread pools, allocator state and the peak RSS of one
setting do not leak into the next), and reports the fastest.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

import torch
from torch import nn

MMD_SCALES = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0)


class SequentialWAE(nn.Module):
    # The attribute names are ours (wae/model/model.hpp), so state_dict() names equal our checkpoint's.
    def __init__(self, dims, hidden, latent, residual=True):  # as motion-wae's default
        super().__init__()
        self.residual = residual
        self.encoder = nn.GRU(dims, hidden)          # weight_ih_l0, weight_hh_l0, bias_ih_l0, bias_hh_l0
        self.to_latent = nn.Linear(hidden, latent)   # h_T → z
        self.from_latent = nn.Linear(latent, hidden)  # z → the decoder's h_0
        self.decoder = nn.GRUCell(dims, hidden)      # weight_ih, weight_hh, bias_ih, bias_hh
        self.readout = nn.Linear(hidden, dims)       # h_t → y_t

    def encode(self, X):  # X [T, B, D] → z [B, Z]; h_0 = 0 (torch's default)
        _, h_last = self.encoder(X)
        return self.to_latent(h_last[0])

    def decode(self, z, frames):  # z [B, Z] → Y [T, B, D], the clip in reverse time order
        h = self.from_latent(z)
        y = z.new_zeros(z.shape[0], self.readout.out_features)
        ys = []
        for _ in range(frames):
            h = self.decoder(y, h)  # its own previous output is its next input, in training too
            y = self.readout(h) + y if self.residual else self.readout(h)
            ys.append(y)
        return torch.stack(ys)


def imq_kernel(a, b, latent):
    """Σ_s C_s / (C_s + ‖a_i − b_j‖²), C_s = 2·Z·s   a [n, Z], b [m, Z] → [n, m]"""
    d2 = (a * a).sum(1, keepdim=True) + (b * b).sum(1)[None, :] - 2.0 * a @ b.t()  # as wae/model/mmd.hpp
    return sum(C / (C + d2) for C in (2.0 * latent * s for s in MMD_SCALES))


def mmd(z, p):
    """The unbiased estimator of wae/model/mmd.hpp: i = j terms left out of the within-sample sums.
    k(p, p) does not depend on the parameters, but ours computes it every step, so we do too."""
    n, latent = z.shape
    off_diagonal = 1.0 - torch.eye(n)
    within, across = 1.0 / (n * (n - 1)), 2.0 / (n * n)
    k_zz = (imq_kernel(z, z, latent) * off_diagonal).sum()
    k_pp = (imq_kernel(p, p, latent) * off_diagonal).sum()
    k_zp = imq_kernel(z, p, latent).sum()
    return within * k_zz + within * k_pp - across * k_zp


def wae_loss(model, X, target, prior, mmd_weight=0.1):
    z = model.encode(X)
    Y = model.decode(z, X.shape[0])
    T, B, D = Y.shape
    # the mean over frames, clips and the D/3 joints of the Euclidean distance per joint triple
    reconstruction = (Y - target).reshape(T, B, D // 3, 3).norm(dim=-1).mean()
    return reconstruction + mmd_weight * mmd(z, prior)


def expected_parameter_count(D, H, Z):
    gru = 3 * H * D + 3 * H * H + 2 * 3 * H  # both biases, b_ih and b_hh, as nn/gru.hpp
    return 2 * gru + (H * Z + Z) + (Z * H + H) + (H * D + D)


def loaded_blas():
    """The BLAS libraries this process mapped (sgemm_ comes from here: torch 1.13 uses oneDNN's
    matmul only for bfloat16). The real file, so Debian's alternatives symlinks show their target."""
    libs = set()
    with open("/proc/self/maps") as maps:
        for line in maps:
            path = line.split()[-1]
            name = os.path.basename(path).lower()
            if path.startswith("/") and any(k in name for k in ("blas", "atlas", "mkl", "dnnl")):
                libs.add(os.path.realpath(path))
    return sorted(libs)


def read_safetensors_header(path):
    with open(path, "rb") as f:
        n = int.from_bytes(f.read(8), "little")
        header = json.loads(f.read(n))
    header.pop("__metadata__", None)
    return header


def check(args):
    """Cheap and honest: the parameter set (names, shapes, count) must be ours exactly."""
    model = SequentialWAE(args.dims, args.hidden, args.latent)
    count = sum(p.numel() for p in model.parameters())
    for name, p in model.state_dict().items():
        print(f"  {name:28s} {list(p.shape)}")
    expected = expected_parameter_count(args.dims, args.hidden, args.latent)
    print(f"{count} parameters (ours, by nn/gru.hpp + nn/linear.hpp: {expected})")
    ok = count == expected
    if args.checkpoint:
        # A motion-wae checkpoint names its weights as torch's state_dict: they must load strictly.
        # Skipped, as nn::load_parameters skips them: the optimizer's moments and what only training
        # keeps (the critic's weights, "training.critic.*").
        ours = {k: v for k, v in read_safetensors_header(args.checkpoint).items()
                if not k.startswith(("optimizer.", "training."))}
        theirs = {k: list(v.shape) for k, v in model.state_dict().items()}
        same = {k: v["shape"] for k, v in ours.items()} == theirs and all(v["dtype"] == "F32" for v in ours.values())
        print(f"{args.checkpoint}: {'same' if same else 'DIFFERENT'} names, shapes and dtype (F32)")
        ok = ok and same
    # one step must run and move the loss: the graph is connected and the gradients flow
    torch.manual_seed(0)
    X = torch.randn(args.frames, 4, args.dims)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    losses = []
    for _ in range(3):
        loss = wae_loss(model, X, X.flip(0), torch.randn(4, args.latent))
        loss.backward()
        missing = [n for n, p in model.named_parameters() if p.grad is None or not p.grad.abs().sum() > 0]
        opt.step()
        opt.zero_grad()
        losses.append(loss.item())
    print(f"losses of 3 steps on one batch: {', '.join(f'{l:.4f}' for l in losses)}; parameters without gradient: {missing or 'none'}")
    ok = ok and not missing and all(map(lambda l: l == l, losses))
    print("check:", "ok" if ok else "FAILED")
    return 0 if ok else 1


def thread_setting(text):
    """"-1" or "default": the environment as it is; "n": n threads for torch and the BLAS; "t:b"."""
    if text in ("-1", "default"):
        return None
    torch_threads, _, blas_threads = text.partition(":")
    return int(torch_threads), int(blas_threads or torch_threads)


def run_steps(args):
    """The timed loop at one thread setting, in this process (its BLAS read its variable at load)."""
    setting = thread_setting(args.threads)
    if setting:
        torch.set_num_threads(setting[0])
    torch.manual_seed(1)
    T, B, D, Z = args.frames, args.batch, args.dims, args.latent
    model = SequentialWAE(D, args.hidden, Z)
    params = list(model.parameters())
    opt = torch.optim.Adam(params, lr=1e-3)
    X = torch.randn(T, B, D)
    target = X.flip(0).contiguous()  # the clip reversed in time
    ms = []
    for step in range(args.warmup + args.steps):
        t0 = time.perf_counter()
        prior = torch.randn(B, Z)  # fresh every step, as Trainer::step draws it
        loss = wae_loss(model, X, target, prior)
        loss.backward()
        nn.utils.clip_grad_norm_(params, 5.0)
        opt.step()
        opt.zero_grad()
        if step >= args.warmup:
            ms.append(1e3 * (time.perf_counter() - t0))
    return {
        "threads": torch.get_num_threads(),
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "default"),
        "setting": "default" if setting is None else f"{setting[0]}:{setting[1]}",
        "ms_per_step_median": statistics.median(ms),
        "ms_per_step_min": min(ms),
        "ms_per_step": ms,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,  # Linux: KiB
        "parameters": sum(p.numel() for p in params),
        "blas": loaded_blas(),
    }


def median_seconds(repeats, work):
    """The median of `repeats` timed runs of work() after one untimed run."""
    work()
    s = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        work()
        s.append(time.perf_counter() - t0)
    return statistics.median(s)


def run_inference(args):
    """The peer of `motion-wae bench --inference`: decode 1,000 prior samples and encode and decode
    256 clips under torch.no_grad(), and iterations of predict's code fit: 120 windows × 4 starts,
    the first 40 of 50 frames seen, Adam (lr 0.01) on the codes alone through the frozen decoder."""
    setting = thread_setting(args.threads)
    if setting:
        torch.set_num_threads(setting[0])
    torch.manual_seed(1)
    T, D, Z = args.frames, args.dims, args.latent
    model = SequentialWAE(D, args.hidden, Z)
    for p in model.parameters():
        p.requires_grad_(False)
    codes = torch.randn(1000, Z)
    clips = torch.randn(T, 256, D)
    with torch.no_grad():
        decode_s = median_seconds(3, lambda: model.decode(codes, T))
        reconstruct_s = median_seconds(3, lambda: model.decode(model.encode(clips), T))
    K, B = T * 4 // 5, 120 * 4
    target = torch.randn(T, B, D)
    weight = torch.zeros(T, B, D // 3)
    weight[T - K:] = 1.0 / (K * (D // 3))  # the decoder emits the clip reversed: the seen frames come last
    z = torch.randn(B, Z, requires_grad=True)
    opt = torch.optim.Adam([z], lr=0.01)

    def fit():
        for _ in range(args.fit_iterations):
            Y = model.decode(z, T)
            loss = ((Y - target).reshape(T, B, D // 3, 3).norm(dim=-1) * weight).sum()
            opt.zero_grad()
            loss.backward()
            opt.step()

    fit_s = median_seconds(1, fit)
    return {"framework": "pytorch", "version": torch.__version__, "mode": "inference", "hidden": args.hidden,
            "latent": Z, "frames": T, "dims": D, "threads": torch.get_num_threads(),
            "decode_1000_ms": 1e3 * decode_s, "reconstruct_256_ms": 1e3 * reconstruct_s,
            "fit_iteration_ms": 1e3 * fit_s / args.fit_iterations, "fit_codes": B,
            "fit_iterations": args.fit_iterations, "blas": loaded_blas()}


def run_in_subprocess(args, threads):
    cmd = [sys.executable, os.path.abspath(__file__), "--threads", str(threads), "--json",
           "--hidden", str(args.hidden), "--batch", str(args.batch), "--frames", str(args.frames),
           "--dims", str(args.dims), "--latent", str(args.latent), "--steps", str(args.steps),
           "--warmup", str(args.warmup), "--in-process"]
    # n threads means every pool gets n: torch's OpenMP, and an OpenBLAS or MKL if one is loaded
    # (they read their variable once, at load: one more reason for a fresh process). The default
    # leaves the environment as it is.
    env = dict(os.environ)
    setting = thread_setting(threads)
    if setting:
        env["OMP_NUM_THREADS"] = str(setting[0])
        env.update({v: str(setting[1]) for v in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")})
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hidden", type=int, default=1024)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--frames", type=int, default=50)
    ap.add_argument("--dims", type=int, default=54)
    ap.add_argument("--latent", type=int, default=64)
    ap.add_argument("--steps", type=int, default=None, help="timed steps (default 20 at H ≤ 256, else 5)")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--threads", default="0",
                    help="0: try torch's default, 1, 2 and 2:1, each in its own process, report the fastest; "
                         "-1: torch's default only; n: n threads for torch and for the BLAS; t:b: t and b")
    ap.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    ap.add_argument("--check", action="store_true", help="verify the parameter set is ours, then exit")
    ap.add_argument("--checkpoint", help="with --check: a motion-wae .safetensors to compare names and shapes with")
    ap.add_argument("--in-process", action="store_true", help=argparse.SUPPRESS)  # the child of run_in_subprocess
    ap.add_argument("--inference", action="store_true",
                    help="time decoding, encoding and the code fit instead of a training step (at --threads, "
                         "default: torch's own)")
    ap.add_argument("--fit-iterations", type=int, default=10, help="with --inference: timed iterations of the code fit")
    args = ap.parse_args()
    if args.dims % 3:
        ap.error("--dims must be a multiple of 3 (joint triples)")
    if args.check:
        return check(args)
    if args.inference:
        if args.threads == "0":
            args.threads = "-1"
        result = run_inference(args)
        print(f"torch {torch.__version__}: inference of H {args.hidden}: decode 1000 {result['decode_1000_ms']:.1f} ms, "
              f"encode+decode 256 {result['reconstruct_256_ms']:.1f} ms, fit {result['fit_iteration_ms']:.1f} ms an iteration")
        if args.json:
            print(json.dumps(result))
        return 0
    if args.steps is None:
        args.steps = 20 if args.hidden <= 256 else 5

    print(f"torch {torch.__version__}: training step of H {args.hidden} Z {args.latent} T {args.frames} "
          f"D {args.dims}, batch {args.batch}, {args.steps} timed steps after {args.warmup}")
    if args.in_process:
        runs = [run_steps(args)]
    else:  # even one setting gets its own process, so that n threads means the same as a candidate's n
        runs = [run_in_subprocess(args, t) for t in (("-1", "1", "2", "2:1") if args.threads == "0" else (args.threads,))]
    for r in runs:
        print(f"  threads {r['setting']:8s} (torch:BLAS) median {r['ms_per_step_median']:9.1f} ms  "
              f"min {r['ms_per_step_min']:9.1f} ms  peak RSS {r['peak_rss_mb']:7.1f} MiB")
    best = min(runs, key=lambda r: r["ms_per_step_median"])
    print(f"{best['parameters']} parameters; BLAS: {', '.join(best['blas']) or 'none mapped'}")
    print(f"best: {best['threads']} thread(s), {best['ms_per_step_median']:.1f} ms a step")
    if args.json:
        result = {"framework": "pytorch", "version": torch.__version__, "hidden": args.hidden,
                  "batch": args.batch, "frames": args.frames, "dims": args.dims, "latent": args.latent,
                  "threads": best["threads"], "blas_threads": best["blas_threads"], "setting": best["setting"],
                  "steps": args.steps,
                  "ms_per_step_median": best["ms_per_step_median"], "ms_per_step_min": best["ms_per_step_min"],
                  "ms_per_step": best["ms_per_step"], "peak_rss_mb": best["peak_rss_mb"],
                  "parameters": best["parameters"], "blas": best["blas"]}
        if len(runs) > 1:
            result["candidates"] = [{"threads": r["threads"], "setting": r["setting"], "blas_threads": r["blas_threads"],
                                     "ms_per_step_median": r["ms_per_step_median"],
                                     "peak_rss_mb": r["peak_rss_mb"]} for r in runs]
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
