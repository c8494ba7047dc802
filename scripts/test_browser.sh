#!/usr/bin/env bash
# Browser tests of the replay page (tests/browser): runs a planar, a spatial and the 9-DoF
# scenario with mm-sim and drives each replay.html in Chromium from file://.
# Installs what it needs into the project's own folders: Debian's `chromium` package (if
# /usr/bin/chromium is missing; apt-get as root, else through sudo) and playwright-core
# from npm into tests/browser/node_modules (versions pinned by package-lock.json).
# Writes the runs and their screenshots (replay.png) to target/browser-tests/NAME/;
# with MM_UPDATE_SCREENSHOTS=1 also copies the screenshots to docs/img/replay_NAME.png.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"

if [ ! -x /usr/bin/chromium ]; then
    if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -q
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q chromium
fi

(cd tests/browser && npm ci --no-audit --no-fund --loglevel=error)

# The mm-sim binary that `cargo test --workspace` builds (scripts/test.sh has just built it:
# then this is a no-op; MM_SIM=PATH uses another one).
if [ -z "${MM_SIM:-}" ]; then
    cargo test --workspace --no-run --quiet
    export MM_SIM="$CARGO_TARGET_DIR/debug/mm-sim"
fi
export MM_OUT="$CARGO_TARGET_DIR/browser-tests"
rm -rf "$MM_OUT"
(cd tests/browser && node --test --test-concurrency=1 replay.test.mjs)

if [ "${MM_UPDATE_SCREENSHOTS:-0}" = "1" ]; then
    for name in fig5_13_wall_block e1_smooth ridgeback_ur10_wall_dynamic; do
        cp "$MM_OUT/$name/replay.png" "docs/img/replay_$name.png"
    done
fi
