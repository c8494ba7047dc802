#!/usr/bin/env python3
"""`mm-sim inspect` computed with Pinocchio: the independent oracle for cross-checks.

    inspect_pinocchio.py URDF [--ee LINK] [--q Q] [--v V] [--a A] [--tau TAU]
                              [--gravity GX,GY,GZ] [--joints NAME,NAME,...]
                              [--derivatives]

Prints one JSON object with the fields of docs/inspect.md
(`model, nq, nv, joints, ee, q, v, a, tau_in, p_WE, R_WE, J_WE, dJ_v, M, C, G,
tau, qdd`), in OUR coordinate order: the movable joints depth-first from the root,
children in file order (computed here from the XML), or the order given by
`--joints` (to compare with a built-in model whose order is not the URDF's).

Pinocchio is built from the URDF with a fixed root; its own joint order may differ,
so coordinates are mapped by joint name. Pinocchio's continuous joints have
nq = 2 (cos, sin): angles are converted. Quantities:
  J_WE  = getFrameJacobian(LOCAL_WORLD_ALIGNED), linear rows first
  dJ_v  = getFrameClassicalAcceleration(LOCAL_WORLD_ALIGNED) after
          forwardKinematics(q, v, 0)
  M = crba (symmetrised), G = computeGeneralizedGravity,
  C = nonLinearEffects - G, tau = rnea(q, v, a), qdd = aba(q, v, tau_in).
With --derivatives also (nv x nv, rows = output, columns = input coordinate):
  dtau_dq, dtau_dv = computeRNEADerivatives(q, v, a),
  dqdd_dq, dqdd_dv, dqdd_dtau = computeABADerivatives(q, v, tau_in) (Minv symmetrised).
A development tool: Pinocchio is never a dependency of the crates.
"""
import argparse
import json
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

MOVABLE = ("revolute", "continuous", "prismatic")
DERIVATIVES = ["dtau_dq", "dtau_dv", "dqdd_dq", "dqdd_dv", "dqdd_dtau"]


def die(msg):
    print(f"inspect_pinocchio: {msg}", file=sys.stderr)
    sys.exit(2)


def urdf_tree(path):
    """(movable joint names depth-first with children in file order, leaf links, joint types)."""
    root = ET.parse(path).getroot()
    links = [l.get("name") for l in root.findall("link")]
    joints = root.findall("joint")
    children = {l: [] for l in links}
    has_parent = set()
    jtype = {}
    for j in joints:
        parent = j.find("parent").get("link")
        child = j.find("child").get("link")
        children[parent].append((j.get("name"), child))
        has_parent.add(child)
        jtype[j.get("name")] = j.get("type")
    roots = [l for l in links if l not in has_parent]
    if len(roots) != 1:
        die(f"{path}: expected one root link, found {roots}")
    order = []

    def visit(link):
        for jname, child in children[link]:
            if jtype[jname] in MOVABLE:
                order.append(jname)
            visit(child)

    visit(roots[0])
    leaves = [l for l in links if not children[l]]
    return order, leaves, jtype


def build_model(path):
    """Pinocchio model of the URDF at `path`, fixed root.

    urdfdom insists on the URDF specification's required `effort` and `velocity`
    attributes of `<limit>`; limits never enter kinematics or dynamics, so missing ones
    are filled in with 0 before parsing (our loader accepts their absence).
    """
    tree = ET.parse(path)
    for lim in tree.getroot().iter("limit"):
        for attr in ("effort", "velocity"):
            if lim.get(attr) is None:
                lim.set(attr, "0")
    return pin.buildModelFromXML(ET.tostring(tree.getroot(), encoding="unicode"))


def parse_vec(name, s, n):
    if s is None:
        return np.zeros(n)
    try:
        x = np.array([float(t) for t in s.split(",")]) if s.strip() else np.zeros(0)
    except ValueError:
        die(f"--{name}: not a comma-separated list of numbers: {s!r}")
    if len(x) != n:
        die(f"--{name}: expected length {n}, got {len(x)}")
    if not np.all(np.isfinite(x)):
        die(f"--{name}: not finite")
    return x


def join_values(argv):
    """Lets `--q -0.1,0.2` work (argparse would take `-0.1,0.2` for an option)."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] in ("--q", "--v", "--a", "--tau", "--gravity") and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main():
    ap = argparse.ArgumentParser(description="mm-sim inspect, computed with Pinocchio")
    ap.add_argument("urdf")
    ap.add_argument("--ee")
    ap.add_argument("--q")
    ap.add_argument("--v")
    ap.add_argument("--a")
    ap.add_argument("--tau")
    ap.add_argument("--gravity", default="0,0,-9.81")
    ap.add_argument("--joints", help="coordinate order as comma-separated joint names")
    ap.add_argument("--model-name", help="value of the `model` field (default: the URDF path)")
    ap.add_argument("--derivatives", action="store_true",
                    help="also the RNEA and ABA derivatives (docs/inspect.md)")
    args = ap.parse_args(join_values(sys.argv[1:]))

    order, leaves, jtype = urdf_tree(args.urdf)
    if args.joints:
        names = args.joints.split(",")
        if sorted(names) != sorted(order):
            die(f"--joints {names} is not a permutation of the movable joints {order}")
        order = names
    if args.ee:
        ee = args.ee
    elif len(leaves) == 1:
        ee = leaves[0]
    else:
        die(f"{args.urdf}: {len(leaves)} leaf links {leaves}: --ee is required")

    model = build_model(args.urdf)
    g = parse_vec("gravity", args.gravity, 3)
    model.gravity.linear = g
    data = model.createData()
    if not model.existFrame(ee, pin.BODY):
        die(f"--ee {ee}: no such link")
    fid = model.getFrameId(ee, pin.BODY)

    n = len(order)
    q = parse_vec("q", args.q, n)
    v = parse_vec("v", args.v, n)
    a = parse_vec("a", args.a, n)
    tau_in = parse_vec("tau", args.tau, n)

    # Map our coordinates (by name) onto Pinocchio's.
    if model.nv != n:
        die(f"Pinocchio has nv = {model.nv}, the URDF {n} movable joints")
    qp = pin.neutral(model)
    iv = np.zeros(n, dtype=int)
    for k, name in enumerate(order):
        jid = model.getJointId(name)
        jm = model.joints[jid]
        iv[k] = jm.idx_v
        if jm.nq == 2:  # continuous: (cos, sin)
            qp[jm.idx_q] = np.cos(q[k])
            qp[jm.idx_q + 1] = np.sin(q[k])
        elif jm.nq == 1:
            qp[jm.idx_q] = q[k]
        else:
            die(f"joint {name}: unexpected nq = {jm.nq} in Pinocchio")

    def to_pin(x):
        y = np.zeros(model.nv)
        y[iv] = x
        return y

    vp, ap_, taup = to_pin(v), to_pin(a), to_pin(tau_in)

    pin.forwardKinematics(model, data, qp)
    pin.updateFramePlacements(model, data)
    X = data.oMf[fid]
    if model.nv == 0:
        # Pinocchio's algorithms crash on a model without coordinates: nothing moves.
        J = np.zeros((6, 0))
        dJ_v = np.zeros(6)
        M = np.zeros((0, 0))
        C = G = tau = qdd = np.zeros(0)
        derivs = {k: [] for k in DERIVATIVES}
    else:
        pin.computeJointJacobians(model, data, qp)
        J = np.asarray(pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED))
        J = J.reshape(6, model.nv)[:, iv]  # eigenpy returns a 6 x 1 matrix as 1-D

        pin.forwardKinematics(model, data, qp, vp, np.zeros(model.nv))
        acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        dJ_v = np.concatenate([acc.linear, acc.angular])

        Mp = np.asarray(pin.crba(model, data, qp)).reshape(model.nv, model.nv)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        M = Mp[np.ix_(iv, iv)]
        Gp = pin.computeGeneralizedGravity(model, data, qp).copy()
        nle = pin.nonLinearEffects(model, data, qp, vp).copy()
        C = (nle - Gp)[iv]
        G = Gp[iv]
        tau = pin.rnea(model, data, qp, vp, ap_).copy()[iv]
        qdd = pin.aba(model, data, qp, vp, taup).copy()[iv]
        derivs = {}
        if args.derivatives:
            nv = model.nv

            def ours(m):
                return np.asarray(m).reshape(nv, nv)[np.ix_(iv, iv)].tolist()

            dq, dv, _ = pin.computeRNEADerivatives(model, data, qp, vp, ap_)
            derivs["dtau_dq"], derivs["dtau_dv"] = ours(dq.copy()), ours(dv.copy())
            ddq, ddv, minv = pin.computeABADerivatives(model, data, qp, vp, taup)
            minv = np.asarray(minv).reshape(nv, nv).copy()
            minv = np.triu(minv) + np.triu(minv, 1).T
            derivs["dqdd_dq"], derivs["dqdd_dv"] = ours(ddq.copy()), ours(ddv.copy())
            derivs["dqdd_dtau"] = ours(minv)

    out = {
        "model": args.model_name or args.urdf,
        "nq": n,
        "nv": n,
        "joints": order,
        "ee": ee,
        "q": q.tolist(),
        "v": v.tolist(),
        "a": a.tolist(),
        "tau_in": tau_in.tolist(),
        "p_WE": X.translation.tolist(),
        "R_WE": X.rotation.tolist(),
        "J_WE": J.tolist(),
        "dJ_v": dJ_v.tolist(),
        "M": M.tolist(),
        "C": C.tolist(),
        "G": G.tolist(),
        "tau": tau.tolist(),
        "qdd": qdd.tolist(),
    }
    if args.derivatives:
        out.update(derivs)
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
