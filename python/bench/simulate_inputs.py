"""What an input source costs in a simulation: the cart-pole for 10 s with 1 ms RK4 steps (10,000
steps, 40,000 evaluations), its input held constant, as linear feedback in Rust (``gain=K``), and as
the same law in a Python callable (``r=lambda t, x: -K @ x``). Best of ``--repeat``.

    python python/bench/simulate_inputs.py [--repeat 5]

prints ``simulate inputs=<constant|gain|callable> ms=<> us_per_evaluation=<>`` and the callable's
cost against the gain's.
"""

import argparse
import time

import numpy as np

import symdyn


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    cp = symdyn.compile(symdyn.models.cart_pole())
    a, b = cp.linearize(np.zeros(4))
    k = symdyn.lqr(a, b, np.eye(4), np.eye(1))
    x0 = [0.0, 0.2, 0.0, 0.0]
    cases = {
        "constant": dict(r=[0.0]),
        "gain": dict(gain=k),
        "callable": dict(r=lambda t, x: -k @ x),
    }
    best = {}
    for name, kw in cases.items():
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            cp.simulate(x0, 10.0, h=1e-3, every=100, **kw)
            times.append(time.perf_counter() - t0)
        best[name] = min(times)
        print(f"simulate inputs={name} ms={best[name] * 1e3:.2f} us_per_evaluation={best[name] / 40000 * 1e6:.3f}",
              flush=True)
    print(f"# a Python callable per evaluation costs {best['callable'] / best['gain']:.1f}x the same feedback as gain=K",
          flush=True)


if __name__ == "__main__":
    main()
