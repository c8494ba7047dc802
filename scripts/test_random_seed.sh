#!/usr/bin/env bash
# Developers' random run of the property tests (the "nightly" run): the workspace's tests
# under a fresh proptest seed instead of the fixed one of .cargo/config.toml that the README's
# test command and CI use. Prints the seed first; a failure reproduces with
#   PROPTEST_RNG_SEED=<seed> cargo test --workspace
# Extra arguments go to `cargo test` (e.g. `-p mm-kinematics`).
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${PROPTEST_RNG_SEED:-$(od -An -N8 -tu8 /dev/urandom | tr -d ' ')}"
echo "PROPTEST_RNG_SEED=$seed"
PROPTEST_RNG_SEED="$seed" cargo test --workspace "$@"
