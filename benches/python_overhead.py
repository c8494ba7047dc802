#!/usr/bin/env python3
"""RNEA on the UR10 from Python: `mm.rnea` (new array and `out=`) vs Pinocchio's `pin.rnea`.

    python benches/python_overhead.py [--states 100] [--chunk 1000] [--rounds 200]

Needs the package `mm` (``pip install ./crates/mm-py``) and, for the comparison only,
Pinocchio (``pip install pin``) in the same interpreter; Pinocchio is never a dependency
of mm. Without Pinocchio the mm rows are printed alone.

Method: the same `--states` random states (q ∈ [−π, π], v, a ∈ [−1, 1], float64,
C-contiguous) for every variant; one round times one chunk of `--chunk` calls of each
variant in turn (interleaved, so that every variant sees the same machine load), cycling
through the states; the per-call time of a round is the chunk's time / chunk; the table
gives the median (and the 10th/90th percentiles) over `--rounds` rounds. Every variant
runs the same Python loop (`for q, v, a in states: f(q, v, a)`), so the loop's own cost
(the `noop` row: a call of a builtin that does nothing with the three arrays) is in every
row. Before timing, the script checks that mm and Pinocchio compute the same τ (same
joint order, relative error ≤ 1e-12).
"""

import argparse
import os
import platform
import statistics
import sys
import time

import numpy as np

import mm

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UR10_URDF = os.path.join(ROOT, "crates", "mm-kinematics", "models", "ur10.urdf")


def states(n, nv, seed=2026):
    rng = np.random.default_rng(seed)
    return [
        (
            np.ascontiguousarray(rng.uniform(-np.pi, np.pi, nv)),
            np.ascontiguousarray(rng.uniform(-1.0, 1.0, nv)),
            np.ascontiguousarray(rng.uniform(-1.0, 1.0, nv)),
        )
        for _ in range(n)
    ]


def chunk_time(f, sts, chunk):
    """Seconds per call of `f(q, v, a)` over `chunk` calls cycling through `sts`."""
    reps = max(1, chunk // len(sts))
    t0 = time.perf_counter_ns()
    for _ in range(reps):
        for q, v, a in sts:
            f(q, v, a)
    return (time.perf_counter_ns() - t0) / (reps * len(sts))


def pinocchio_variant(nv):
    try:
        import pinocchio as pin
    except ImportError:
        return None, None
    model = pin.buildModelFromUrdf(UR10_URDF)
    data = model.createData()
    names = [model.names[i] for i in range(1, model.njoints)]
    return (lambda q, v, a: pin.rnea(model, data, q, v, a)), (pin, model, data, names)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=100)
    ap.add_argument("--chunk", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=200)
    args = ap.parse_args()

    model = mm.Model.built_in("ur10")
    data = mm.Data(model)
    nv = model.nv
    sts = states(args.states, nv)
    out = np.empty(nv)

    variants = {
        "noop (loop + call of a builtin)": lambda q, v, a: max(0, 0),
        "mm.rnea → new array": lambda q, v, a: mm.rnea(model, data, q, v, a),
        "mm.rnea(out=…)": lambda q, v, a: mm.rnea(model, data, q, v, a, out=out),
    }
    pin_f, pin_ctx = pinocchio_variant(nv)
    if pin_f is not None:
        pin, pmodel, pdata, names = pin_ctx
        # Same robot, same coordinates (both in the URDF's joint order), same τ.
        if names != model.joint_names:
            sys.exit(f"joint orders differ: mm {model.joint_names}, Pinocchio {names}")
        worst = 0.0
        for q, v, a in sts:
            t_mm = mm.rnea(model, data, q, v, a)
            t_pin = np.asarray(pin.rnea(pmodel, pdata, q, v, a))
            worst = max(worst, np.max(np.abs(t_mm - t_pin)) / np.max(np.abs(t_pin)))
        if worst > 1e-12:
            sys.exit(f"mm and Pinocchio disagree: relative error {worst:.1e}")
        variants["pin.rnea (Pinocchio " + pin.__version__ + ")"] = pin_f
        print(f"mm vs Pinocchio τ on {args.states} states: worst relative error {worst:.1e}", file=sys.stderr)

    for f in variants.values():  # warm-up
        chunk_time(f, sts, args.chunk)
    times = {k: [] for k in variants}
    for _ in range(args.rounds):
        for k, f in variants.items():
            times[k].append(chunk_time(f, sts, args.chunk))

    print(f"UR10 (nv = {nv}), {args.rounds} rounds × {args.chunk} calls, {args.states} states; "
          f"Python {platform.python_version()}, NumPy {np.__version__}, {platform.machine()}")
    print()
    print("| variant | median (ns/call) | p10 | p90 |")
    print("|---|---|---|---|")
    for k, ts in times.items():
        ts = sorted(ts)
        p = lambda x: ts[min(len(ts) - 1, int(x * len(ts)))]
        print(f"| {k} | {statistics.median(ts):.0f} | {p(0.1):.0f} | {p(0.9):.0f} |")
    if pin_f is not None:
        pin_key = [k for k in times if k.startswith("pin.rnea")][0]
        t_pin = statistics.median(times[pin_key])
        for k in ("mm.rnea → new array", "mm.rnea(out=…)"):
            print(f"\n{k}: {statistics.median(times[k]) / t_pin:.2f} × the time of pin.rnea", end="")
        print()


if __name__ == "__main__":
    main()
