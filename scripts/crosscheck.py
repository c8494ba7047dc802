#!/usr/bin/env python3
"""Cross-check `mm-sim inspect` against Pinocchio, field by field.

    crosscheck.py [--bin PATH] [--n N] [--states K] [--seed S] [--tol T] [--keep DIR]
                  [--max-links L]

For N random URDF trees (scripts/random_urdf.py) and the shipped models, with K
random states each (q, v, a, tau, a random EE link, default or random gravity),
runs `mm-sim inspect --derivatives` and scripts/inspect_pinocchio.py --derivatives
with the same inputs and compares every field of docs/inspect.md (the derivative
fields against Pinocchio's computeRNEADerivatives / computeABADerivatives). The error of a numeric field is

    err = max_i |ours_i - pinocchio_i| / max(max_i |pinocchio_i|, 1e-300)

(relative to the field's magnitude; a field whose reference magnitude is below
1e-9, i.e. zero up to rounding, is compared absolutely: err = max_i |diff_i|); a
field fails when err > T (default 1e-9). Names, sizes and inputs must match
exactly. Prints one line per failure and a summary with the worst error of each
field; exits 1 if anything failed.

A development tool, not a CI step: Pinocchio (`pip install pin`) must be installed.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import random_urdf  # noqa: E402

NUMERIC = ["p_WE", "R_WE", "J_WE", "dJ_v", "M", "C", "G", "tau", "qdd",
           "dtau_dq", "dtau_dv", "dqdd_dq", "dqdd_dv", "dqdd_dtau"]
EXACT = ["nq", "nv", "joints", "ee"]
INPUTS = ["q", "v", "a", "tau_in"]
ZERO_SCALE = 1e-9

# Built-in models and the URDF file describing the same robot (the coordinate order of
# the built-in is taken from its `joints` field), with the built-in's gravity.
SHIPPED_URDFS = [
    "crates/mm-kinematics/models/planar3.urdf",
    "crates/mm-kinematics/models/spatial6.urdf",
    "crates/mm-kinematics/models/ur10.urdf",
    "crates/mm-kinematics/models/ridgeback_ur10.urdf",
    "models/planar3.urdf",
    "models/spatial6.urdf",
    "models/ur10.urdf",
    "models/ridgeback_ur10.urdf",
]
EDGE_CASES = {
    "fixed_only.urdf": """<robot name="fixed_only">
  <link name="a"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="1 2 3" rpy="0.1 0.2 0.3"/></joint>
</robot>
""",
}
BUILTINS = {
    "planar3": ("planar3.urdf", "0,-9.81,0"),
    "spatial6": ("spatial6.urdf", "0,0,-9.81"),
    "ur10": ("ur10.urdf", "0,0,-9.81"),
    "ridgeback_ur10": ("ridgeback_ur10.urdf", "0,0,-9.81"),
}


def flat(x):
    if isinstance(x, list):
        out = []
        for y in x:
            out.extend(flat(y))
        return out
    return [x]


def shape(x):
    if isinstance(x, list):
        return [len(x)] + (shape(x[0]) if x else [])
    return []


def csv(x):
    return ",".join(repr(float(v)) for v in x)


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr.strip()
    return json.loads(p.stdout), None


def links_of(path):
    root = ET.parse(path).getroot()
    return [l.get("name") for l in root.findall("link")]


def compare(label, ours, ref, tol, stats, failures):
    for k in EXACT + INPUTS:
        if ours.get(k) != ref.get(k):
            failures.append(f"{label}: field {k} differs: ours {ours.get(k)} vs pinocchio {ref.get(k)}")
    for k in NUMERIC:
        if k not in ours:
            failures.append(f"{label}: field {k} missing")
            continue
        if shape(ours[k]) != shape(ref[k]):
            failures.append(f"{label}: field {k} shape {shape(ours[k])} vs {shape(ref[k])}")
            continue
        a, b = flat(ours[k]), flat(ref[k])
        diff = max((abs(x - y) for x, y in zip(a, b)), default=0.0)
        scale = max((abs(y) for y in b), default=0.0)
        # A field whose reference is (numerically) zero is compared absolutely.
        err = diff / scale if scale >= ZERO_SCALE else diff
        worst = stats.setdefault(k, (0.0, ""))
        if err > worst[0]:
            stats[k] = (err, label)
        if err > tol:
            failures.append(f"{label}: field {k} relative error {err:.3e} (abs {diff:.3e})")


def one_case(args, label, model_arg, urdf, joints, ee, n, gravity, rng, stats, failures):
    q = [rng.uniform(-math.pi, math.pi) for _ in range(n)]
    v = [rng.uniform(-2, 2) for _ in range(n)]
    a = [rng.uniform(-3, 3) for _ in range(n)]
    tau = [rng.uniform(-10, 10) for _ in range(n)]
    ours_cmd = [args.bin, "inspect", model_arg, "--derivatives", f"--q={csv(q)}", f"--v={csv(v)}", f"--a={csv(a)}",
                f"--tau={csv(tau)}"]
    ref_cmd = [sys.executable, os.path.join(HERE, "inspect_pinocchio.py"), urdf, "--q", csv(q),
               "--v", csv(v), "--a", csv(a), "--tau", csv(tau), "--model-name", model_arg,
               "--derivatives"]
    if ee is not None:
        ours_cmd.append(f"--ee={ee}")
        ref_cmd += ["--ee", ee]
    if gravity is not None:
        ours_cmd.append(f"--gravity={gravity}")
        ref_cmd += ["--gravity", gravity]
    elif model_arg in BUILTINS:
        ref_cmd += ["--gravity", BUILTINS[model_arg][1]]
    if joints is not None:
        ref_cmd += ["--joints", ",".join(joints)]
    ours, err = run(ours_cmd)
    if ours is None:
        failures.append(f"{label}: mm-sim failed: {err}")
        return
    ref, err = run(ref_cmd)
    if ref is None:
        failures.append(f"{label}: pinocchio script failed: {err}")
        return
    compare(label, ours, ref, args.tol, stats, failures)
    stats["_cases"] = stats.get("_cases", 0) + 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "debug", "mm-sim"))
    ap.add_argument("--n", type=int, default=50, help="number of random URDFs")
    ap.add_argument("--states", type=int, default=3, help="random states per model")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--keep", help="directory to keep the generated URDFs in")
    ap.add_argument("--max-links", type=int, default=14, help="largest random tree (links)")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    stats, failures = {}, []
    tmp = args.keep or tempfile.mkdtemp(prefix="mm_crosscheck_")
    os.makedirs(tmp, exist_ok=True)

    for i in range(args.n):
        seed = args.seed * 100003 + i
        n_links = rng.randint(2, max(2, args.max_links))
        xml, leaves = random_urdf.generate(seed, n_links)
        path = os.path.join(tmp, f"random_{seed}.urdf")
        with open(path, "w") as f:
            f.write(xml)
        links = links_of(path)
        n = xml.count('type="revolute"') + xml.count('type="continuous"') + xml.count('type="prismatic"')
        for s in range(args.states):
            # The default EE (unique leaf) when there is one, else (and sometimes anyway)
            # any link of the tree, the root included.
            if len(leaves) == 1 and s == 0:
                ee = None
            else:
                ee = rng.choice(links)
            gravity = None if s == 0 else csv([rng.uniform(-10, 10) for _ in range(3)])
            one_case(args, f"{os.path.basename(path)}#{s} ee={ee}", path, path, None, ee, n,
                     gravity, rng, stats, failures)

    # Edge cases: a tree without movable joints (nv = 0).
    for name, xml in EDGE_CASES.items():
        path = os.path.join(tmp, name)
        with open(path, "w") as f:
            f.write(xml)
        for ee in links_of(path):
            one_case(args, f"{name} ee={ee}", path, path, None, ee, 0, None, rng, stats, failures)

    shipped = [os.path.join(ROOT, p) for p in SHIPPED_URDFS if os.path.exists(os.path.join(ROOT, p))]
    for path in shipped:
        xml = open(path).read()
        n = xml.count('type="revolute"') + xml.count('type="continuous"') + xml.count('type="prismatic"')
        links = links_of(path)
        for s in range(args.states):
            ee = None if s == 0 else rng.choice(links)
            one_case(args, f"{os.path.relpath(path, ROOT)}#{s} ee={ee}", path, path, None, ee, n,
                     None, rng, stats, failures)
    # Built-ins against the URDF of the same robot (coordinate order from `joints`).
    for name, (fname, _) in BUILTINS.items():
        urdf = next((p for p in shipped if os.path.basename(p) == fname), None)
        if urdf is None:
            print(f"note: no URDF for built-in {name}; skipped", file=sys.stderr)
            continue
        info, err = run([args.bin, "inspect", name])
        if info is None:
            failures.append(f"{name}: mm-sim failed: {err}")
            continue
        links = links_of(urdf)
        for s in range(args.states):
            # The documented EE (closed-form kinematics for planar3/spatial6), then any
            # link (the tree, permuted into the built-in's order).
            ee = info["ee"] if s == 0 else rng.choice(links)
            one_case(args, f"builtin {name}#{s} ee={ee}", name, urdf, info["joints"], ee,
                     info["nv"], None, rng, stats, failures)

    for f in failures:
        print("FAIL", f)
    cases = stats.pop("_cases", 0)
    print(f"{cases} cases compared ({args.n} random URDFs x {args.states} states, "
          f"{len(shipped)} shipped URDFs, built-ins); tolerance {args.tol:g} relative")
    overall = (0.0, "")
    for k in NUMERIC:
        e, where = stats.get(k, (0.0, ""))
        print(f"  worst {k:9s} {e:.3e}  {where}")
        if e > overall[0]:
            overall = (e, f"{k} in {where}")
    print(f"worst relative error overall: {overall[0]:.3e} ({overall[1]})")
    print(f"{len(failures)} failures")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
