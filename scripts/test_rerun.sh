#!/usr/bin/env bash
# Tests of `mm-sim run --rerun` (cargo feature `rerun`, docs/rerun.md):
#  1. the Rust tests behind the feature (crates/mm-cli/tests/rerun_cli.rs): a run with --rerun
#     writes a non-empty recording.rrd;
#  2. the 9-DoF scenario is run with --rerun, and its recording.rrd is read back with the
#     Rerun Python SDK (rerun-sdk, same version as the crate, in ./.venv): the end-effector
#     positions equal trajectory.csv (tests/rerun/test_rrd.py, pytest);
#  3. `rerun --serve-web` serves the recording on localhost and Debian's Chromium, driven by
#     Playwright (playwright-core from npm, in tests/browser/node_modules), renders it: the
#     viewer opens the recording on the sim_time timeline of the run and its screenshot
#     (target/rerun-test/rerun_9dof.png) is not blank and shows the robot
#     (tests/browser/rerun_web_viewer.mjs).
# Installs what it needs: rerun-sdk and pytest into ./.venv, playwright-core with npm,
# Debian's chromium with apt-get when it is missing (as root, else through sudo).
#
# MM_UPDATE_SCREENSHOTS=1 also copies the screenshot to docs/img/rerun_9dof.png.
# MM_TEST_RERUN=0 skips everything (the feature's build is the long part, about 6
# minutes on two cores: see crates/mm-sim/benches/README.md, "Build cost of the
# rerun feature").
# The Rerun CLI and viewer are kept off the network: CI=1 turns off the CLI's analytics,
# and the browser refuses every request that is not to localhost.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
if [ "${MM_TEST_RERUN:-1}" = "0" ]; then
    echo "test_rerun.sh: skipped (MM_TEST_RERUN=0)"
    exit 0
fi
# The rerun-sdk release whose version equals the `rerun` crate of crates/mm-sim/Cargo.toml.
RERUN_VERSION=0.36.3
target="${CARGO_TARGET_DIR:-$root/target}"
out="$target/rerun-test"
python="${PYTHON:-python3}"
export CI="${CI:-1}"

# 1. Rust: the feature's tests. They build the mm-sim binary with --features rerun in the
#    profile `rerun-build` (Cargo.toml: the feature's dependencies unoptimised, without debug
#    info; in target/rerun-build), which the next steps use.
cargo test --profile rerun-build -p mm-cli --features rerun --test rerun_cli
mm_sim="$target/rerun-build/mm-sim"

# 2. The 9-DoF run and its recording read back in Python.
scenario=ridgeback_ur10_wall_dynamic
rm -rf "$out"
mkdir -p "$out"
"$mm_sim" run "scenarios/$scenario.toml" --out "$out" --rerun
test -s "$out/$scenario/recording.rrd"
if [ ! -x .venv/bin/python ]; then
    "$python" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "rerun-sdk==$RERUN_VERSION" pytest
MM_RRD_RUN="$out/$scenario" .venv/bin/python -m pytest -q tests/rerun/test_rrd.py

# 3. The web viewer in headless Chromium (Debian's package; playwright-core as for the
#    replay page's tests, tests/browser).
if [ ! -x /usr/bin/chromium ]; then
    if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -q
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q chromium
fi
(cd tests/browser && npm ci --no-audit --no-fund --loglevel=error)
# Free ports on localhost for the gRPC server and the web viewer.
read -r grpc_port web_port < <("$python" - <<'EOF'
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in socks))
EOF
)
# The server runs in a session (and process group) of its own: `.venv/bin/rerun` is a
# launcher whose viewer process outlives a plain `kill` of the launcher, so the whole group
# is stopped on exit, and the script waits until it is gone.
setsid .venv/bin/rerun --serve-web --bind 127.0.0.1 --port "$grpc_port" --web-viewer-port "$web_port" \
    "$out/$scenario/recording.rrd" >"$out/rerun-server.log" 2>&1 &
server=$!
stop_server() {
    kill -TERM -- "-$server" 2>/dev/null || true
    for _ in $(seq 1 50); do
        if ! kill -0 -- "-$server" 2>/dev/null; then
            return 0
        fi
        sleep 0.1
    done
    kill -KILL -- "-$server" 2>/dev/null || true
}
trap stop_server EXIT
for _ in $(seq 1 100); do
    if "$python" -c "import socket,sys; socket.create_connection(('127.0.0.1', int(sys.argv[1])), 1)" "$web_port" 2>/dev/null; then
        break
    fi
    sleep 0.2
done
duration=$(sed -n 's/^duration *= *\([0-9.]*\).*/\1/p' "scenarios/$scenario.toml")
url="http://127.0.0.1:$web_port/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A$grpc_port%2Fproxy"
node tests/browser/rerun_web_viewer.mjs "$url" "$out/rerun_9dof.png" "$duration"
if [ "${MM_UPDATE_SCREENSHOTS:-0}" = "1" ]; then
    cp "$out/rerun_9dof.png" docs/img/rerun_9dof.png
fi
