#!/usr/bin/env bash
# Builds compare/cartpole.c with gcc -O3 and runs it pinned to one core when taskset exists.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p target/compare
gcc -std=c11 -O3 -DNDEBUG -o target/compare/cartpole compare/cartpole.c -lm
if command -v taskset >/dev/null; then taskset -c 1 target/compare/cartpole; else target/compare/cartpole; fi
