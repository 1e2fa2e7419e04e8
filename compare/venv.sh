#!/usr/bin/env bash
# A Python virtual environment for the comparison scripts, inside target/ (which git ignores).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv target/compare-venv
target/compare-venv/bin/pip install --quiet "sympy==1.14.0"
target/compare-venv/bin/python -c "import sympy; print('sympy', sympy.__version__)"
