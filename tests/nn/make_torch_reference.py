#!/usr/bin/python3
"""Prints the PyTorch reference numbers that tests/nn/*_test.cpp hold, as C++ to paste.

    /usr/bin/python3 tests/nn/make_torch_reference.py > /tmp/reference.txt

Uses Debian's python3-torch (1.13), in float64. Every input is made by filled() below, which
the C++ tests reproduce exactly (same formula, same libm), so no random numbers cross over:
only torch's outputs are pasted. The tests themselves never run Python.
"""
import math

import torch

torch.set_default_dtype(torch.float64)


def filled(rows, cols, phase, amp):
    """Entry e (row-major) = amp · sin(phase + 0.7 e): varied, signed, reproducible in C++."""
    return torch.tensor([amp * math.sin(phase + 0.7 * e) for e in range(rows * cols)]).reshape(rows, cols)


def emit(name, t):
    values = [repr(float(v)) for v in t.detach().reshape(-1).tolist()]
    lines = [", ".join(values[i:i + 4]) for i in range(0, len(values), 4)]
    print(f"const std::vector<double> {name} = {{\n    " + ",\n    ".join(lines) + "};")


def section(title):
    print(f"\n// ---- {title} (torch {torch.__version__}, float64) ----")


def linear():
    section("linear_test.cpp: torch.nn.Linear(3, 4), B = 2")
    lin = torch.nn.Linear(3, 4)
    with torch.no_grad():
        lin.weight.copy_(filled(4, 3, 0.1, 0.5))
        lin.bias.copy_(filled(1, 4, 0.2, 0.3).reshape(4))
    x = filled(2, 3, 0.3, 1.0).requires_grad_()
    y = lin(x)
    y.backward(filled(2, 4, 0.4, 1.0))
    emit("kLinearY", y)
    emit("kLinearGradWeight", lin.weight.grad)
    emit("kLinearGradBias", lin.bias.grad)
    emit("kLinearGradX", x.grad)


def gru_weights(module, suffix):
    with torch.no_grad():
        getattr(module, "weight_ih" + suffix).copy_(filled(12, 3, 0.5, 0.5))
        getattr(module, "weight_hh" + suffix).copy_(filled(12, 4, 0.6, 0.5))
        getattr(module, "bias_ih" + suffix).copy_(filled(1, 12, 0.7, 0.5).reshape(12))
        getattr(module, "bias_hh" + suffix).copy_(filled(1, 12, 0.8, 0.5).reshape(12))


def gru():
    section("gru_test.cpp: torch.nn.GRUCell(3, 4), B = 2")
    cell = torch.nn.GRUCell(3, 4)
    gru_weights(cell, "")
    x = filled(2, 3, 0.9, 1.0).requires_grad_()
    h = filled(2, 4, 1.0, 0.8).requires_grad_()
    h1 = cell(x, h)
    h1.backward(filled(2, 4, 1.1, 1.0))
    emit("kCellH", h1)
    for name in ["weight_ih", "weight_hh", "bias_ih", "bias_hh"]:
        emit("kCellGrad_" + name, getattr(cell, name).grad)
    emit("kCellGradX", x.grad)
    emit("kCellGradH", h.grad)

    section("gru_test.cpp: torch.nn.GRU(3, 4), T = 3, B = 2, time-major")
    seq = torch.nn.GRU(3, 4)
    gru_weights(seq, "_l0")
    X = filled(6, 3, 1.2, 1.0).requires_grad_()
    h0 = filled(2, 4, 1.3, 0.8).requires_grad_()
    states, last = seq(X.reshape(3, 2, 3), h0.reshape(1, 2, 4))
    loss = (states.reshape(6, 4) * filled(6, 4, 1.4, 1.0)).sum() + (last.reshape(2, 4) * filled(2, 4, 1.5, 1.0)).sum()
    loss.backward()
    emit("kSeqStates", states)
    emit("kSeqLast", last)
    for name in ["weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"]:
        emit("kSeqGrad_" + name, getattr(seq, name).grad)
    emit("kSeqGradX", X.grad)
    emit("kSeqGradH0", h0.grad)


def run_optimizer(make, steps, lr_changes={}):
    """θ after each step, from θ₀ = filled(2, 3, 2, 1) and gradients g_t = filled(2, 3, 2 + t, 1)."""
    theta = torch.nn.Parameter(filled(2, 3, 2.0, 1.0))
    opt = make([theta])
    out = []
    for t in range(1, steps + 1):
        if t in lr_changes:
            opt.param_groups[0]["lr"] = lr_changes[t]
        theta.grad = filled(2, 3, 2.0 + t, 1.0)
        opt.step()
        out.append(theta.detach().clone())
    return torch.stack(out)


def optim():
    section("optim_test.cpp: torch.optim.Adam, defaults, 5 steps (rows: θ after step t)")
    emit("kAdamDefault", run_optimizer(lambda p: torch.optim.Adam(p), 5))
    section("optim_test.cpp: Adam lr 0.01, betas (0.8, 0.95), eps 1e-6, weight_decay 0.1; lr 0.005 from step 4")
    emit("kAdamTuned", run_optimizer(
        lambda p: torch.optim.Adam(p, lr=0.01, betas=(0.8, 0.95), eps=1e-6, weight_decay=0.1), 5, {4: 0.005}))
    section("optim_test.cpp: torch.optim.SGD lr 0.1, 4 steps")
    emit("kSgdPlain", run_optimizer(lambda p: torch.optim.SGD(p, lr=0.1), 4))
    section("optim_test.cpp: SGD lr 0.1, momentum 0.9, weight_decay 0.01, 4 steps")
    emit("kSgdMomentum", run_optimizer(lambda p: torch.optim.SGD(p, lr=0.1, momentum=0.9, weight_decay=0.01), 4))

    section("optim_test.cpp: torch.nn.utils.clip_grad_norm_, max_norm 1")
    a = torch.nn.Parameter(torch.zeros(2, 3))
    b = torch.nn.Parameter(torch.zeros(4))
    a.grad = filled(2, 3, 3.0, 2.0)
    b.grad = filled(1, 4, 3.1, 2.0).reshape(4)
    norm = torch.nn.utils.clip_grad_norm_([a, b], 1.0)
    print(f"const double kClipNorm = {float(norm)!r};")
    emit("kClipA", a.grad)
    emit("kClipB", b.grad)

    section("optim_test.cpp: torch.optim.lr_scheduler.ExponentialLR(gamma 0.999) from lr 1e-3; lr after k steps")
    p = torch.nn.Parameter(torch.zeros(1))
    opt = torch.optim.SGD([p], lr=1e-3)
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=0.999)
    lrs = {}
    for k in range(1, 1001):
        opt.step()
        sched.step()
        if k in (1, 10, 1000):
            lrs[k] = opt.param_groups[0]["lr"]
    print("const std::vector<std::pair<long, double>> kExponentialLR = {" +
          ", ".join(f"{{{k}, {v!r}}}" for k, v in lrs.items()) + "};")


if __name__ == "__main__":
    linear()
    gru()
    optim()
