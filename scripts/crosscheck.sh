#!/usr/bin/env bash
# Builds mm-sim and cross-checks `mm-sim inspect` against Pinocchio on random URDF
# trees and the shipped models (see scripts/crosscheck.py for the options).
# Needs `pip install pin`. A development tool, not a CI step.
set -euo pipefail
cd "$(dirname "$0")/.."
# A virtual environment under the repository (gitignored) is used when present:
#   python3 -m venv .venv && .venv/bin/pip install pin
if [ -x .venv/bin/python3 ]; then PATH="$PWD/.venv/bin:$PATH"; fi
python3 -c "import pinocchio" 2>/dev/null || { echo "crosscheck: Pinocchio missing (pip install pin)" >&2; exit 2; }
cargo build -q -p mm-cli --bin mm-sim
exec python3 scripts/crosscheck.py --bin target/debug/mm-sim "$@"
