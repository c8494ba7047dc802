#!/usr/bin/env python3
"""Per-step cost of a force law / redundancy resolver written in Python in the Rust pipeline.

    python crates/mm-py/benches/python_blocks.py [--rounds 30] [--steps 1000]

Needs the package `mm` (``pip install ./crates/mm-py``). Two measurements, each with the
Fig. 5.14 blocks (planar model, analytic resolver, threshold observer, PI law with decay,
parallel composition, inverse dynamics), the Rust blocks against their Python
re-implementations in `mm.python_blocks` (same numbers: `crates/mm-py/tests/test_blocks.py` checks them to
1e-12):

1. `mm.Controller.step` from Python, `--steps` steps on recorded states per round; the
   per-step time of each variant (median over `--rounds` interleaved rounds);
2. the closed loop of `scenarios/fig5_14_kd001.toml` (3000 control steps), the wall time
   of the loop (`summary.wall_time_s`) per control step, median over rounds.

The Python block's cost per step is its row minus the all-Rust row (the Rust block's own
cost, 25 ns for the PI law and 0.13 µs for the resolver, is in the Rust row; see
`crates/mm-force/benches/README.md`, `crates/mm-redundancy/benches/README.md`). A
trivial Python law (returns a constant) and a trivial resolver (returns a fixed split)
separate the call overhead from the block's own Python code.
"""

import argparse
import os
import pathlib
import platform
import statistics
import time

import numpy as np

import mm
from mm.blocks import Composer, ForceLaw, Motion, Observer, Resolver
from mm.python_blocks import PiDecay, PiDecayNumPy, PlanarAnalytic

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENARIO = ROOT / "scenarios" / "fig5_14_kd001.toml"
Q0 = [0.988828903669, -1.570796326795, 1.152320142584]
BLOCKS = dict(
    resolver=Resolver("analytic", band=True, rho_min=1.0, delta=1.5),
    observer=Observer("threshold", f_desired=[0.0, 10.0, 0.0], threshold=0.0),
    force_law=ForceLaw("pi_decay", k_p=0.0, k_i=0.01, k_d=0.01),
    composer=Composer("parallel"),
    motion=Motion("inverse_dynamics", k_p=1200.0, k_d=70.0),
)


class Constant:
    """The cheapest force law: the cost of the callback itself."""

    P = (0.0, 0.0, 0.0)

    def reset(self):
        pass

    def update(self, dt, f_desired, f_measured):
        return self.P


class ConstantSplit:
    """The cheapest resolver: the cost of the callback and of building an `mm.Split`."""

    def __init__(self, model, q):
        (x, y), rho = model.rho_of_q(q)
        self.split = mm.Split(arm_p=(rho, y - model.offset[1], 0.0), base_p=(q[2], 0.0, 0.0), rho=(rho, 0.0, 0.0),
                              rho_limits=model.rho_bounds(y), rho_band=model.manipulability_band(y))

    def reset(self):
        pass

    def resolve(self, t, dt, reference, measurement):
        return self.split


def variants():
    planar = mm.PlanarModel(rho_min=1.0, delta=1.5)
    law = (0.0, 0.01, 0.01)
    return {
        "all Rust blocks": {},
        "Python force law: constant (call only)": {"force_law": Constant()},
        "Python force law: PI with decay, NumPy ops": {"force_law": PiDecayNumPy(*law)},
        "Python force law: PI with decay, scalar loop": {"force_law": PiDecay(*law)},
        "Python resolver: constant split (call only)": {"resolver": ConstantSplit(planar, Q0)},
        "Python resolver: analytic (Eq. 4.7)": {"resolver": PlanarAnalytic(planar)},
    }


def states(sc, steps):
    """Inputs of `steps` control steps recorded from a run of the scenario."""
    res = sc.run()
    tr = res.trajectory
    n = min(steps, len(tr["t"]))
    q = np.stack([tr[f"q{i}"] for i in range(3)], axis=1)
    v = np.stack([tr[f"v{i}"] for i in range(3)], axis=1)
    f = np.stack([tr[f"f_meas_{c}"] for c in "xyz"], axis=1)
    p = np.stack([tr[f"ref_{c}"] for c in "xyz"], axis=1)
    zero = np.zeros(3)
    return [(tr["t"][k], q[k].copy(), v[k].copy(), f[k].copy(), p[k].copy(), zero, zero) for k in range(n)]


def step_time(ctrl, sts):
    ctrl.reset()
    t0 = time.perf_counter_ns()
    for t, q, v, f, p, vr, ar in sts:
        ctrl.step(t, q, v, f, p, vr, ar)
    return (time.perf_counter_ns() - t0) / len(sts)


def table(title, times):
    base = statistics.median(times["all Rust blocks"])
    print(f"\n{title}\n")
    print("| variant | median per step (µs) | p10 | p90 | Python block's cost per step (µs) |")
    print("|---|---|---|---|---|")
    for k, ts in times.items():
        ts = sorted(ts)
        med = statistics.median(ts)
        p = lambda x: ts[min(len(ts) - 1, int(x * len(ts)))]
        extra = "—" if k == "all Rust blocks" else f"{(med - base) / 1e3:.2f}"
        print(f"| {k} | {med / 1e3:.2f} | {p(0.1) / 1e3:.2f} | {p(0.9) / 1e3:.2f} | {extra} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--steps", type=int, default=1000)
    args = ap.parse_args()
    sc = mm.load_scenario(SCENARIO)
    sts = states(sc, args.steps)
    ctrls = {k: mm.Controller("planar3", **dict(BLOCKS, **b), control_dt=0.01, q0=Q0) for k, b in variants().items()}
    runs = variants()
    steps = round(sc.duration / sc.control_dt)
    for c in ctrls.values():  # warm-up
        step_time(c, sts)
    t_step = {k: [] for k in ctrls}
    t_run = {k: [] for k in runs}
    for _ in range(args.rounds):
        for k, c in ctrls.items():
            t_step[k].append(step_time(c, sts))
        for k, b in runs.items():
            res = mm.run(sc, **b)
            t_run[k].append(res.summary["wall_time_s"] * 1e9 / steps)
    print(f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, NumPy {np.__version__}; "
          f"{args.rounds} interleaved rounds")
    table(f"`mm.Controller.step` from Python ({len(sts)} recorded states of {SCENARIO.name} per round)", t_step)
    table(f"Closed loop of {SCENARIO.name} ({steps} control steps, loop wall time per step)", t_run)


if __name__ == "__main__":
    main()
