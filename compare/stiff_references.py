"""Reference solutions for `examples/stiff.rs`, from scipy's Radau, LSODA and BDF at rtol = 1e-12 (three
independent codes; the example keeps the digits on which they agree), with their analytic Jacobians.

    python compare/stiff_references.py            # prints each method's final state and evaluations
    python compare/stiff_references.py --time      # also scipy's Radau and BDF at rtol = 1e-6, timed (best of 3)
"""
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

MU = 1000.0


def vdp(t, y):
    return [y[1], MU * (1 - y[0] ** 2) * y[1] - y[0]]


def vdp_jac(t, y):
    return [[0.0, 1.0], [-2 * MU * y[0] * y[1] - 1.0, MU * (1 - y[0] ** 2)]]


def robertson(t, y):
    return [-0.04 * y[0] + 1e4 * y[1] * y[2], 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2, 3e7 * y[1] ** 2]


def robertson_jac(t, y):
    return [[-0.04, 1e4 * y[2], 1e4 * y[1]], [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]], [0.0, 6e7 * y[1], 0.0]]


PROBLEMS = {
    "vdp1000": (vdp, vdp_jac, (0.0, 3000.0), [2.0, 0.0], 1e-14),
    "robertson": (robertson, robertson_jac, (0.0, 1e11), [1.0, 0.0, 0.0], [1e-20, 1e-24, 1e-20]),
}

for name, (f, jac, span, y0, atol) in ([] if "--chain" in sys.argv else PROBLEMS.items()):
    for method in ["Radau", "LSODA", "BDF"]:
        s = solve_ivp(f, span, y0, method=method, rtol=1e-12, atol=atol, jac=jac)
        print(name, method, [repr(v) for v in s.y[:, -1]], "nfev", s.nfev, flush=True)
    if "--time" in sys.argv:
        for method in ["Radau", "BDF"]:
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                s = solve_ivp(f, span, y0, method=method, rtol=1e-6, atol=1e-6 if name == "vdp1000" else [1e-12, 1e-16, 1e-12], jac=jac)
                best = min(best, time.perf_counter() - t0)
            print(f"scipy_{method.lower()} problem={name} rtol=1e-6 steps={s.t.size - 1} ms={best * 1e3:.3f} y={s.y[:, -1]}", flush=True)

# The stiff chain of examples/stiff.rs: twenty unit masses from a wall, springs 10^(6 i / 19) N/m, each
# critically damped; x' = A x with A written out here, its Jacobian A. scipy's Radau at rtol = 1e-6
# with atol = 1e-8, timed as the example times its runs (best of 3).
if "--time" in sys.argv:
    n = 20
    k = [10 ** (6 * i / (n - 1)) for i in range(n)]
    a = np.zeros((2 * n, 2 * n))
    for i in range(n):
        a[i, n + i] = 1.0
        for j, sign in ((i, 1), (i + 1, -1)):
            if j >= n:
                continue
            kk, cc = k[j], 2 * np.sqrt(k[j])
            a[n + i, i] -= kk
            a[n + i, n + i] -= cc
            other = i - 1 if sign == 1 else i + 1
            if 0 <= other < n:
                a[n + i, other] += kk
                a[n + i, n + other] += cc
    x0 = np.concatenate([0.1 * np.arange(1, n + 1), np.zeros(n)])
    for method in ["Radau", "BDF"]:
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            s = solve_ivp(lambda t, x: a @ x, (0.0, 10.0), x0, method=method, rtol=1e-6, atol=1e-8, jac=lambda t, x: a)
            best = min(best, time.perf_counter() - t0)
        print(f"scipy_{method.lower()} problem=chain20 rtol=1e-6 steps={s.t.size - 1} ms={best * 1e3:.3f}", flush=True)
