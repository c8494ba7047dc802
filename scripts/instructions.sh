#!/usr/bin/env bash
# Instructions retired per call of the rigid-body algorithms (valgrind's callgrind; load-
# independent, unlike wall-clock benchmarks on a shared machine):
#   bash scripts/instructions.sh [MODEL ...]     (default: ur10 ridgeback_ur10 chain24)
# Builds the bench target crates/mm-dynamics/benches/instructions.rs (bench profile, fat
# LTO), runs it under callgrind once per model and prints, per algorithm, the inclusive
# instruction count of its runner function divided by the calls (2000). Needs valgrind
# (Debian: apt-get install valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."
models=("$@")
if [ ${#models[@]} -eq 0 ]; then models=(ur10 ridgeback_ur10 chain24); fi
bin=$(cargo bench -p mm-dynamics --bench instructions --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "instructions":
        print(m["executable"])')
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| model | algorithm | instructions per call |"
echo "|---|---|---|"
for m in "${models[@]}"; do
    valgrind --tool=callgrind --callgrind-out-file="$out/cg.$m" "$bin" "$m" >/dev/null 2>&1
    callgrind_annotate --inclusive=yes "$out/cg.$m" 2>/dev/null |
        python3 -c 'import re,sys
model = sys.argv[1]
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+)\s.*instructions::run_(\w+)", line)
    if m:
        n = int(m.group(1).replace(",", "")) / 2000
        print(f"| {model} | {m.group(2)} | {n:.0f} |")' "$m"
done
