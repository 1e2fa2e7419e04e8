#!/bin/bash
# Builds compare/pin_robot.cpp header-only with -march=native against the pin wheel's headers, dumps each
# URDF given with compare/pin_dump.py and times Pinocchio's ABA, RNEA and CRBA on it.
# Usage: VENV=<venv with pin> compare/pin_robot.sh <file.urdf> [free]   (Eigen: apt-get install libeigen3-dev)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VENV="${VENV:?set VENV to a virtual environment with pin installed}"
PREFIX="$VENV/lib/python3.11/site-packages/cmeel.prefix"
BIN="${BUILD:-/tmp/symdyn-pin}/pin_robot"
mkdir -p "$(dirname "$BIN")"
if [ ! -x "$BIN" ] || [ "$HERE/pin_robot.cpp" -nt "$BIN" ]; then
  g++ -O3 -march=native -DNDEBUG -std=c++17 -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -isystem /usr/include/eigen3 -isystem "$PREFIX/include" -o "$BIN" "$HERE/pin_robot.cpp"
fi
MODEL="$(mktemp)"
"$VENV/bin/python" "$HERE/pin_dump.py" "$1" ${2:-} > "$MODEL"
"$BIN" "$MODEL" "$(basename "$1" .urdf)${2:+_$2}"
rm -f "$MODEL"
