#!/usr/bin/env bash
# Every test of the project: the workspace (unit, integration and doc tests), the two
# downstream crates that depend on single crates of the workspace (tests/downstream/*) and
# the Python package's pytest suite (scripts/test_python.sh: creates ./.venv, installs what
# it needs from PyPI), the browser tests of the replay page (scripts/test_browser.sh:
# installs Debian's chromium if missing and playwright-core from npm into tests/browser)
# and the Rerun recordings (scripts/test_rerun.sh: the `rerun` feature, the Rerun Python
# SDK and the web viewer in Chromium; MM_TEST_RERUN=0 skips them).
# Needs Rust, Python 3.11 and Node.js with npm.
# They share the workspace's target folder, so their dependencies are built once.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
# No incremental caches for these one-shot builds (they took 2.5 GB of a clean run's
# target/); a developer's own `cargo test` keeps them.
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"
cargo test --workspace
for crate in tests/downstream/*/; do
    cargo fmt --manifest-path "$crate/Cargo.toml" --check
    cargo clippy --manifest-path "$crate/Cargo.toml" --all-targets -- -D warnings
    cargo test --manifest-path "$crate/Cargo.toml"
done
# The Python package (crates/mm-py) and its pytest suite, in the repository's own .venv.
bash scripts/test_python.sh
# The replay pages in a real browser (Chromium from file://).
bash scripts/test_browser.sh
# Rerun recordings (`mm-sim run --rerun`, feature `rerun`): docs/rerun.md. The feature's
# build and tests add about 7 minutes on two cores (crates/mm-sim/benches/README.md, "Build cost of
# the rerun feature"); MM_TEST_RERUN=0 skips it.
bash scripts/test_rerun.sh
