#!/usr/bin/env python3
"""Side-by-side criterion comparison of two checkouts of this repository (A = before,
B = after), interleaved so both see the same machine load.

    python3 benches/ab_compare.py --a ../before --b . \\
        --bench mm-dynamics:rnea --bench mm-dynamics:aba --rounds 3 [--cpu N] [--filter RE]

For each round and each bench target, the A binary runs, then the B binary (criterion,
`--warm-up-time`/`--measurement-time` as given), each pinned to one core with `taskset`
when `--cpu` is given. After every run the median of every benchmark is read from that
checkout's `target/criterion/<id>/new/estimates.json`. Output: per benchmark the median
over rounds of A and B and of the per-round ratio B/A, and a summary line (median and
range of the ratios); `--json FILE` writes everything.

Both checkouts must have their bench binaries built (`cargo bench -p CRATE --no-run`);
the script finds them with `cargo bench --no-run --message-format=json`.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path


def bench_binary(checkout: Path, crate: str, bench: str) -> Path:
    out = subprocess.run(
        ["cargo", "bench", "-p", crate, "--bench", bench, "--no-run", "--message-format=json"],
        cwd=checkout,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    for line in out.splitlines():
        try:
            msg = json.loads(line)
        except json.JSONDecodeError:
            continue
        if (
            msg.get("reason") == "compiler-artifact"
            and msg.get("executable")
            and msg["target"]["name"] == bench
            and "bench" in msg["target"]["kind"]
        ):
            return Path(msg["executable"])
    sys.exit(f"{checkout}: no bench binary {crate}:{bench}")


def read_medians(checkout: Path) -> dict:
    root = checkout / "target" / "criterion"
    res = {}
    for est in root.rglob("new/estimates.json"):
        bench_id = str(est.parent.parent.relative_to(root))
        res[bench_id] = (est.stat().st_mtime, json.loads(est.read_text())["median"]["point_estimate"])
    return res


def run(binary: Path, checkout: Path, args, cpu) -> dict:
    before = read_medians(checkout)
    cmd = [str(binary), "--bench", "--noplot", "--warm-up-time", str(args.warm_up),
           "--measurement-time", str(args.measurement)]
    if args.filter:
        cmd.append(args.filter)
    if cpu is not None:
        cmd = ["taskset", "-c", str(cpu)] + cmd
    subprocess.run(cmd, cwd=checkout, check=True, stdout=subprocess.DEVNULL)
    after = read_medians(checkout)
    return {k: v[1] for k, v in after.items() if k not in before or before[k][0] != v[0]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--a", required=True, type=Path, help="checkout A (before)")
    ap.add_argument("--b", required=True, type=Path, help="checkout B (after)")
    ap.add_argument("--bench", action="append", required=True, help="CRATE:BENCH (repeatable)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--warm-up", type=float, default=0.5, help="criterion warm-up time, s")
    ap.add_argument("--measurement", type=float, default=1.5, help="criterion measurement time, s")
    ap.add_argument("--filter", default=None, help="criterion benchmark filter (regex)")
    ap.add_argument("--cpu", type=int, default=None, help="pin both to this core (taskset)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    a, b = args.a.resolve(), args.b.resolve()
    targets = []
    for spec in args.bench:
        crate, bench = spec.split(":")
        targets.append((spec, bench_binary(a, crate, bench), bench_binary(b, crate, bench)))
    rounds = []
    for r in range(args.rounds):
        for spec, ba, bb in targets:
            ma = run(ba, a, args, args.cpu)
            mb = run(bb, b, args, args.cpu)
            rounds.append({"round": r, "bench": spec, "a": ma, "b": mb})
            print(f"round {r + 1}/{args.rounds} {spec}: {len(set(ma) & set(mb))} benchmarks", file=sys.stderr)
    ids = sorted({k for x in rounds for k in x["a"] if k in x["b"]})
    rows = []
    for k in ids:
        pa = [x["a"][k] for x in rounds if k in x["a"] and k in x["b"]]
        pb = [x["b"][k] for x in rounds if k in x["a"] and k in x["b"]]
        ratios = [y / z for y, z in zip(pb, pa)]
        rows.append((k, statistics.median(pa), statistics.median(pb), statistics.median(ratios), min(ratios), max(ratios)))
    print("| benchmark | A median ns | B median ns | B/A (median of rounds) | min | max |")
    print("|---|---|---|---|---|---|")
    for k, pa, pb, r, lo, hi in rows:
        print(f"| `{k}` | {pa:.1f} | {pb:.1f} | {r:.3f} | {lo:.3f} | {hi:.3f} |")
    med = [r[3] for r in rows]
    if med:
        print(f"\n{len(rows)} benchmarks, {args.rounds} rounds: B/A median {statistics.median(med):.3f}, "
              f"range {min(med):.3f}-{max(med):.3f}, within 5 %: {sum(abs(x - 1) <= 0.05 for x in med)}")
    if args.json:
        args.json.write_text(json.dumps({"rounds": rounds, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
