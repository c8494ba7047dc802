#!/usr/bin/env bash
# Builds benches/pinocchio/bench.cpp against the headers of pip's `pin` (and its cmeel
# packages: Eigen, boost) and runs it on the given URDFs.
#
#   benches/pinocchio/run.sh [--n N] URDF[:NAME[:EE[:GX,GY,GZ]]] ...
#
# Compiled with g++ -O3 -march=native -DNDEBUG, header-only algorithms (no
# PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, so everything is inlined for this CPU). The
# URDF is turned into a Pinocchio model by Python (scripts/inspect_pinocchio.py's
# build_model: buildModelFromXML, fixed root) and
# handed over as a text archive (see bench.cpp). Needs `pip install pin cmeel-eigen`.
# Prints one JSON line per model.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
PREFIX="$(python3 -c 'import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), "cmeel.prefix"))')"
[ -d "$PREFIX/include/pinocchio" ] || { echo "run.sh: no Pinocchio headers under $PREFIX (pip install pin)" >&2; exit 2; }
[ -d "$PREFIX/include/eigen3" ] || { echo "run.sh: no Eigen headers under $PREFIX (pip install cmeel-eigen)" >&2; exit 2; }
WORK="${TMPDIR:-/tmp}/mm_pinocchio_bench.d"
mkdir -p "$WORK"
OUT="$WORK/bench"
if [ ! -x "$OUT" ] || [ "$HERE/bench.cpp" -nt "$OUT" ]; then
  echo "building $OUT (a few minutes) ..." >&2
  g++ -std=c++17 -O3 -march=native -DNDEBUG \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -isystem "$PREFIX/include" -isystem "$PREFIX/include/eigen3" \
    "$HERE/bench.cpp" -o "$OUT" -L "$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lboost_serialization
fi
N=100000
if [ "${1:-}" = "--n" ]; then N="$2"; shift 2; fi
for spec in "$@"; do
  IFS=: read -r urdf name ee grav <<<"$spec"
  txt="$WORK/$(basename "$urdf" .urdf).txt"
  python3 -c 'import sys; sys.path.insert(0, sys.argv[3]); import inspect_pinocchio as p; p.build_model(sys.argv[1]).saveToText(sys.argv[2])' \
    "$urdf" "$txt" "$HERE/../../scripts"
  args=("$txt" --n "$N")
  [ -n "${name:-}" ] && args+=(--model "$name")
  [ -n "${ee:-}" ] && args+=(--ee "$ee")
  [ -n "${grav:-}" ] && args+=(--gravity "$grav")
  "$OUT" "${args[@]}"
done
