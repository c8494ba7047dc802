#!/usr/bin/env python3
"""Side-by-side timings: `mm-sim bench` (release) vs Pinocchio C++ (benches/pinocchio).

    benches/compare.py [--n N] [--bin target/release/mm-sim] [--repeat R]

For each built-in model, runs `mm-sim bench MODEL --n N` and benches/pinocchio/run.sh on
the URDF of the same robot, R times each (alternating), keeps the best median of each
algorithm, and prints a Markdown table with the ratio t_pinocchio / t_ours (> 1: ours is
faster; the target is >= 1.25, i.e. mm takes at most 0.8x the time). Both sides time the same way (chunks of 100 calls on
different random states, median over chunks).
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = [  # built-in, URDF, EE, gravity
    ("planar3", "crates/mm-kinematics/models/planar3.urdf", "ee_link", "0,-9.81,0"),
    ("spatial6", "crates/mm-kinematics/models/spatial6.urdf", "ee_link", "0,0,-9.81"),
    ("ur10", "crates/mm-kinematics/models/ur10.urdf", "tool0", "0,0,-9.81"),
    ("ridgeback_ur10", "crates/mm-kinematics/models/ridgeback_ur10.urdf", "tool0", "0,0,-9.81"),
]
KEYS = ["fk_ns", "jacobian_ns", "rnea_ns", "crba_ns", "aba_ns", "rnea_derivatives_ns",
        "aba_derivatives_ns"]


def best(runs):
    return {k: min(r[k] for r in runs) for k in KEYS}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100000)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "mm-sim"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = []
    for name, urdf, ee, g in MODELS:
        ours, pin = [], []
        for _ in range(args.repeat):
            out = subprocess.run([args.bin, "bench", name, "--n", str(args.n)],
                                 check=True, capture_output=True, text=True).stdout
            ours.append(json.loads(out))
            out = subprocess.run([os.path.join(ROOT, "benches", "pinocchio", "run.sh"), "--n",
                                  str(args.n), f"{os.path.join(ROOT, urdf)}:{name}:{ee}:{g}"],
                                 check=True, capture_output=True, text=True).stdout
            pin.append(json.loads(out))
        rows.append((name, ours[0]["nv"], best(ours), best(pin)))
        print(f"{name}: ours {best(ours)} pinocchio {best(pin)}", file=sys.stderr)
    print("| model | nv | algorithm | mm (ns) | Pinocchio (ns) | ratio t_pin / t_mm |")
    print("|---|---|---|---|---|---|")
    worst = []
    for name, nv, o, p in rows:
        for k in KEYS:
            ratio = p[k] / o[k]
            flag = "" if ratio >= 1.25 else " **< 1.25**"
            print(f"| {name} | {nv} | {k[:-3]} | {o[k]:.0f} | {p[k]:.0f} | {ratio:.2f}{flag} |")
            if ratio < 1.25:
                worst.append(f"{name} {k[:-3]} ({ratio:.2f})")
    print()
    print("below 1.25: " + (", ".join(worst) if worst else "none"))


if __name__ == "__main__":
    main()
