"""A Monte Carlo sweep of the cart-pole: thousands of 10 s simulations (RK4, 1 ms steps) over random
parameters and initial angles, each balanced by the same LQR gain, run in one process, across a
``concurrent.futures`` process pool, and on a ``dask.distributed`` cluster. The compiled model goes to
the workers pickled (its equations as text, rebuilt there); each worker runs a chunk of simulations
and sends back one row per simulation: the largest angle and the final state.

    python python/examples/sweep.py --sims 10000            # all three backends, 2 workers
    python python/examples/sweep.py --sims 2000 --backends serial futures --workers 2
    python python/examples/sweep.py --scheduler tcp://host:8786   # dask on a cluster of yours

Each backend prints one line of a fixed form (read by machine):

    sweep backend=<serial|futures|dask> workers=<n> sims=<n> seconds=<s>

and a line saying that every backend's results agree with the serial run, and what the pickled
model weighs.
"""

import argparse
import concurrent.futures
import multiprocessing
import pickle
import time

import numpy as np

import symdyn

T_END, H = 10.0, 1e-3


def make_model():
    """The compiled cart-pole and an LQR gain about upright."""
    cp = symdyn.compile(symdyn.models.cart_pole())
    a, b = cp.linearize([0.0, 0.0, 0.0, 0.0])
    gain = symdyn.lqr(a, b, np.diag([1.0, 10.0, 1.0, 1.0]), np.eye(1))
    return cp, gain


def draws(n, seed=2026):
    """``n`` random cases: the parameters within 10 % of their defaults, the angle within 0.3 rad."""
    cp, _ = make_model()
    rng = np.random.default_rng(seed)
    base = cp.parameter_values
    params = base * rng.uniform(0.9, 1.1, size=(n, len(base)))
    theta0 = rng.uniform(-0.3, 0.3, size=n)
    return params, theta0


def run_chunk(cp, gain, params, theta0):
    """The simulations of one chunk: a row ``[max |theta|, final x...]`` per case."""
    out = np.empty((len(theta0), 1 + len(cp.states)))
    for i, (p, th) in enumerate(zip(params, theta0)):
        res = cp.simulate([0.0, th, 0.0, 0.0], T_END, h=H, gain=gain, p=p, every=100)
        out[i, 0] = np.abs(res["theta"]).max()
        out[i, 1:] = res.x[-1]
    return out


def chunks(params, theta0, size):
    for s in range(0, len(theta0), size):
        yield params[s:s + size], theta0[s:s + size]


def serial(cp, gain, params, theta0, workers, chunk):
    return np.vstack([run_chunk(cp, gain, p, t) for p, t in chunks(params, theta0, chunk)])


def futures(cp, gain, params, theta0, workers, chunk):
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=ctx) as pool:
        # The pool's processes start (and import symdyn) before the clock: warm them up.
        list(pool.map(_warm, range(workers)))
        t0 = time.perf_counter()
        parts = list(pool.map(run_chunk, *zip(*[(cp, gain, p, t) for p, t in chunks(params, theta0, chunk)])))
        return np.vstack(parts), time.perf_counter() - t0


def dask(cp, gain, params, theta0, workers, chunk, scheduler=None):
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        client.run(_warm, 0)
        t0 = time.perf_counter()
        model = client.scatter((cp, gain), broadcast=True)
        futs = [client.submit(_run_scattered, model, p, t, pure=False) for p, t in chunks(params, theta0, chunk)]
        parts = client.gather(futs)
        return np.vstack(parts), time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_scattered(model, params, theta0):
    cp, gain = model
    return run_chunk(cp, gain, params, theta0)


def _warm(_):
    import symdyn  # noqa: F401

    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sims", type=int, default=10000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--chunk", type=int, default=250)
    ap.add_argument("--backends", nargs="+", default=["serial", "futures", "dask"])
    ap.add_argument("--scheduler", help="a dask scheduler's address (default: a local cluster)")
    args = ap.parse_args()
    cp, gain = make_model()
    params, theta0 = draws(args.sims)
    blob = pickle.dumps(cp)
    results = {}
    for backend in args.backends:
        if backend == "serial":
            t0 = time.perf_counter()
            out = serial(cp, gain, params, theta0, 1, args.chunk)
            seconds, workers = time.perf_counter() - t0, 1
        elif backend == "futures":
            out, seconds = futures(cp, gain, params, theta0, args.workers, args.chunk)
            workers = args.workers
        elif backend == "dask":
            out, seconds = dask(cp, gain, params, theta0, args.workers, args.chunk, args.scheduler)
            workers = args.workers
        else:
            raise SystemExit(f"unknown backend {backend} (serial, futures or dask)")
        results[backend] = out
        print(f"sweep backend={backend} workers={workers} sims={args.sims} seconds={seconds:.3f}", flush=True)
    first = next(iter(results.values()))
    same = all(np.array_equal(first, r) for r in results.values())
    balanced = int(np.sum(np.abs(first[:, 2]) < 0.05))
    print(f"# results identical across backends: {same}; balanced: {balanced} of {args.sims}; "
          f"largest angle {first[:, 0].max():.3f} rad; pickled model {len(blob)} bytes", flush=True)
    if not same:
        raise SystemExit("the backends disagree")


if __name__ == "__main__":
    main()
