#!/usr/bin/env python3
"""Generate random, physically valid URDF kinematic trees for cross-checks.

    random_urdf.py --seed S [--links N] [--out FILE]

The tree has a random depth and branching; joints are revolute, continuous,
prismatic or fixed; axes are random (unit or not, aligned or not, possibly
negative) or left out (the URDF default (1, 0, 0)); joint origins and inertial
origins carry random xyz and rpy, or are left out (identity); inertia
tensors are full (random principal moments satisfying the triangle inequality,
rotated by a random rotation), so every one is physically valid. Some links have
no <inertial>, but every movable joint's subtree (after merging fixed joints) has
mass, so the joint-space mass matrix is positive definite.

All numbers are written with Python's repr (shortest round-trip), so every
parser reads exactly the same values.
"""
import argparse
import math
import random
import sys


def rand_rotation(rng):
    """A uniformly random rotation matrix (from a random unit quaternion)."""
    u1, u2, u3 = rng.random(), rng.random(), rng.random()
    qx = math.sqrt(1 - u1) * math.sin(2 * math.pi * u2)
    qy = math.sqrt(1 - u1) * math.cos(2 * math.pi * u2)
    qz = math.sqrt(u1) * math.sin(2 * math.pi * u3)
    qw = math.sqrt(u1) * math.cos(2 * math.pi * u3)
    return [
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ]


def fmt(x):
    return repr(float(x))


def vec(v):
    return " ".join(fmt(x) for x in v)


def rand_rpy(rng):
    return [rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5), rng.uniform(-math.pi, math.pi)]


def rand_axis(rng):
    kind = rng.random()
    if kind < 0.3:
        # Aligned with a coordinate axis, possibly negative, possibly non-unit.
        a = [0.0, 0.0, 0.0]
        a[rng.randrange(3)] = rng.choice([1.0, -1.0, 2.5, -0.5])
        return a
    while True:
        a = [rng.uniform(-1, 1) for _ in range(3)]
        n = math.sqrt(sum(x * x for x in a))
        if n > 0.2:
            break
    if kind < 0.65:
        return [x / n for x in a]  # unit, non-aligned
    return a  # non-unit, non-aligned


def inertial_xml(rng, indent):
    m = rng.uniform(0.2, 5.0)
    # Principal moments satisfying the triangle inequality (a valid rigid body).
    while True:
        d = [rng.uniform(0.005, 0.5) for _ in range(3)]
        if d[0] + d[1] > d[2] and d[1] + d[2] > d[0] and d[0] + d[2] > d[1]:
            break
    R = rand_rotation(rng)
    Ic = [[sum(R[i][k] * d[k] * R[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
    xyz = [rng.uniform(-0.3, 0.3) for _ in range(3)]
    rpy = rand_rpy(rng)
    p = indent
    # Sometimes no <origin> (identity) or an origin without rpy.
    r = rng.random()
    if r < 0.1:
        origin = ""
    elif r < 0.2:
        origin = f'{p}  <origin xyz="{vec(xyz)}"/>\n'
    else:
        origin = f'{p}  <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>\n'
    return (
        f"{p}<inertial>\n"
        f"{origin}"
        f'{p}  <mass value="{fmt(m)}"/>\n'
        f'{p}  <inertia ixx="{fmt(Ic[0][0])}" ixy="{fmt(Ic[0][1])}" ixz="{fmt(Ic[0][2])}" '
        f'iyy="{fmt(Ic[1][1])}" iyz="{fmt(Ic[1][2])}" izz="{fmt(Ic[2][2])}"/>\n'
        f"{p}</inertial>\n"
    )


def generate(seed, n_links):
    rng = random.Random(seed)
    # links[i] = (name, parent index or None, joint type)
    links = [("root", None, None)]
    for i in range(1, n_links):
        # Prefer deep chains but allow branches anywhere.
        if rng.random() < 0.6:
            parent = len(links) - 1
        else:
            parent = rng.randrange(len(links))
        jt = rng.choices(["revolute", "continuous", "prismatic", "fixed"], [4, 2, 2, 1.5])[0]
        links.append((f"link{i}", parent, jt))
    # Ensure at least one movable joint.
    if all(l[2] == "fixed" for l in links[1:]):
        name, parent, _ = links[1]
        links[1] = (name, parent, "revolute")
    children = {i: [] for i in range(len(links))}
    for i, (_, parent, _) in enumerate(links):
        if parent is not None:
            children[parent].append(i)
    # Which links carry mass: every link with a movable joint gets mass unless one of
    # its fixed-joint descendants does (then it may be massless); others are random.
    has_inertial = [rng.random() < 0.8 for _ in links]
    for i, (_, parent, jt) in enumerate(links):
        if jt in ("revolute", "continuous", "prismatic") and not has_inertial[i]:
            fixed_kids = [c for c in children[i] if links[c][2] == "fixed"]
            if fixed_kids:
                has_inertial[rng.choice(fixed_kids)] = True
            else:
                has_inertial[i] = True

    out = [f'<?xml version="1.0"?>\n<robot name="random_{seed}">\n']
    link_xml = []
    for i, (name, _, _) in enumerate(links):
        if has_inertial[i]:
            link_xml.append(f'  <link name="{name}">\n{inertial_xml(rng, "    ")}  </link>\n')
        else:
            link_xml.append(f'  <link name="{name}"/>\n')
    joint_xml = []
    for i, (name, parent, jt) in enumerate(links):
        if parent is None:
            continue
        xyz = [rng.uniform(-0.5, 0.5) for _ in range(3)]
        rpy = rand_rpy(rng) if rng.random() < 0.8 else [0.0, 0.0, 0.0]
        s = f'  <joint name="j{i}_{jt}" type="{jt}">\n'
        s += f'    <parent link="{links[parent][0]}"/>\n    <child link="{name}"/>\n'
        if rng.random() >= 0.1:  # else no <origin>: identity
            s += f'    <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>\n'
        if jt != "fixed" and rng.random() >= 0.1:  # else no <axis>: (1, 0, 0)
            s += f'    <axis xyz="{vec(rand_axis(rng))}"/>\n'
        if jt in ("revolute", "prismatic"):
            s += '    <limit lower="-3.0" upper="3.0" effort="100.0" velocity="10.0"/>\n'
        s += "  </joint>\n"
        joint_xml.append(s)
    # Half of the files list links and joints in a shuffled order, so that "children in
    # file order" differs from the order the links were created in.
    if rng.random() < 0.5:
        rng.shuffle(link_xml)
        rng.shuffle(joint_xml)
    out.extend(link_xml)
    out.extend(joint_xml)
    out.append("</robot>\n")
    leaves = [links[i][0] for i in range(len(links)) if not children[i]]
    return "".join(out), leaves


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--links", type=int, default=None, help="number of links (default: random 2-12)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    n = args.links if args.links else random.Random(args.seed * 7919 + 1).randint(2, 12)
    xml, leaves = generate(args.seed, n)
    if args.out:
        with open(args.out, "w") as f:
            f.write(xml)
    else:
        sys.stdout.write(xml)
    print(" ".join(leaves), file=sys.stderr)


if __name__ == "__main__":
    main()
