"""Times sympy.physics.mechanics on the constrained anchors, by running sympy's own tests:
the Whipple bicycle (equations and linearization, test_kane3.test_bicycle) and the rolling disc
with dependent speeds (equations and linearization, test_linearize.test_linearize_rolling_disc_kane).

Usage: python3 compare/sympy_constrained.py   (needs sympy; compare/venv.sh makes a venv with it)
Prints one line per test: `sympy <name>: <seconds> s`.
"""
import time

import sympy
from sympy.physics.mechanics.tests import test_kane3, test_linearize

for name, fn in [("rolling_disc", test_linearize.test_linearize_rolling_disc_kane), ("bicycle", test_kane3.test_bicycle)]:
    t = time.perf_counter()
    fn()
    print(f"sympy {sympy.__version__} {name}: {time.perf_counter() - t:.2f} s", flush=True)
