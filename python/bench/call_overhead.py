"""The Python package's call costs: rhs on the cart-pole and the ten-link chain, and rhs_batch on 1,024
states of the chain, per state; median of 11 batches. Run pinned to one core:

    taskset -c 1 .venv/bin/python python/bench/call_overhead.py

and compare with `cargo run --release --example rhs_speed` (backend=tape lines) in the same session.
"""

import time

import numpy as np

import symdyn


def median(f, n):
    times = []
    for _ in range(11):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        times.append((time.perf_counter() - t0) / n)
    return sorted(times)[5]


cp = symdyn.compile(symdyn.models.cart_pole())
x, r = np.array([0.0, 0.1, 0.0, 0.0]), np.array([0.0])
print(f"python_rhs model=cart_pole ns_per_call={median(lambda: cp.rhs(0.0, x, r), 20000) * 1e9:.1f}")
chain = symdyn.compile(symdyn.models.n_pendulum_cart(10))
xs = np.random.default_rng(0).uniform(-1, 1, (1024, 22))
rs = np.zeros((1024, 1))
print(f"python_rhs model=n_pendulum_cart n=10 ns_per_call={median(lambda: chain.rhs(0.0, xs[0], rs[0]), 2000) * 1e9:.1f}")
per_state = median(lambda: chain.rhs_batch(0.0, xs, rs), 20) * 1e9 / 1024
print(f"python_rhs_batch model=n_pendulum_cart n=10 lanes=1024 ns_per_state={per_state:.1f}")
