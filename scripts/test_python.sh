#!/usr/bin/env bash
# Python tests of mm: creates .venv in the repository (gitignored), installs maturin, numpy,
# pytest, dask[distributed] and the package crates/mm-py (built from source), builds the
# mm-sim binary the tests compare against, and runs the pytest suite.
# Needs Rust and Python >= 3.11 (PYTHON overrides the interpreter).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
python="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
    "$python" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "maturin>=1.9,<2" numpy pytest "dask[distributed]"
.venv/bin/python -m pip install --quiet --force-reinstall --no-deps ./crates/mm-py
cargo build --quiet -p mm-cli --bin mm-sim
target="${CARGO_TARGET_DIR:-$root/target}"
export MM_SIM="$target/debug/mm-sim"
cd crates/mm-py
exec ../../.venv/bin/python -m pytest -q tests "$@"
