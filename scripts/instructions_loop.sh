#!/usr/bin/env bash
# Instructions retired per control step of the closed loop (valgrind's callgrind; load-
# independent, unlike wall-clock benchmarks on a shared machine), for this checkout and,
# optionally, a git revision to compare with:
#   bash scripts/instructions_loop.sh [--before REV] [SCENARIO.toml ...]
# (default scenarios: fig5_11_ellipse, fig5_13_wall_block, e1_smooth, e2_robust_observer).
# Builds `mm-sim` in release without LTO (so that `Simulation::run_with`, the loop, is one
# function; REV in a temporary git worktree with its own target folder), runs
# `mm-sim run SCENARIO` under callgrind collecting only inside `Simulation::run_with` (the
# loop and the streamed output it feeds: CSV, summary, decimated plot/replay rows) and
# prints its instructions divided by the number of control steps. Needs valgrind (Debian:
# apt-get install valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
before=""
if [ "${1:-}" = "--before" ]; then
    before=$2
    shift 2
fi
scenarios=("$@")
if [ ${#scenarios[@]} -eq 0 ]; then
    scenarios=(scenarios/fig5_11_ellipse.toml scenarios/fig5_13_wall_block.toml
        scenarios/e1_smooth.toml scenarios/e2_robust_observer.toml)
fi
out=$(mktemp -d)
cleanup() {
    if [ -n "$before" ] && [ -d "$out/before" ]; then
        git -C "$root" worktree remove --force "$out/before" >/dev/null 2>&1 || true
    fi
    rm -rf "$out"
}
trap cleanup EXIT
export CARGO_PROFILE_RELEASE_LTO=false
build() { # DIR TARGET_DIR -> path of mm-sim
    (cd "$1" && CARGO_TARGET_DIR="$2" cargo build --quiet --release --bin mm-sim)
    echo "$2/release/mm-sim"
}
now_bin=$(build "$root" "$root/target/instructions")
if [ -n "$before" ]; then
    git -C "$root" worktree add --detach "$out/before" "$before" >/dev/null 2>&1
    before_bin=$(build "$out/before" "$root/target/instructions-before")
fi
# Instructions per control step of BIN on SCENARIO.
per_step() {
    local bin=$1 scenario=$2 tag=$3
    valgrind --tool=callgrind --toggle-collect='*Simulation*run_with*' \
        --callgrind-out-file="$out/cg.$tag" "$bin" run "$scenario" --out "$out/runs.$tag" \
        >/dev/null 2>&1
    python3 - "$out/cg.$tag" "$scenario" <<'EOF'
import re, sys, tomllib
total = 0
for line in open(sys.argv[1]):
    m = re.match(r"summary:\s+(\d+)", line)
    if m:
        total = int(m.group(1))
s = tomllib.load(open(sys.argv[2], "rb"))
steps = round(s["duration"] / s.get("control_dt", 0.01))
print(f"{total / steps:.0f}")
EOF
}
if [ -n "$before" ]; then
    echo "| scenario | instructions per step, $before | this checkout | ratio |"
    echo "|---|---|---|---|"
else
    echo "| scenario | instructions per step |"
    echo "|---|---|"
fi
for s in "${scenarios[@]}"; do
    name=$(basename "$s" .toml)
    now=$(per_step "$now_bin" "$s" "now.$name")
    if [ -n "$before" ]; then
        b=$(per_step "$before_bin" "$s" "before.$name")
        python3 -c "import sys; print(f'| {sys.argv[1]} | {int(sys.argv[2]):,} | {int(sys.argv[3]):,} | {int(sys.argv[3])/int(sys.argv[2]):.3f} |')" "$name" "$b" "$now"
    else
        echo "| $name | $now |"
    fi
done
