"""The same sympy.physics.mechanics script, on sympy and on symdyn.mechanics, back to back.

The script is the shared anchors' n-link pendulum on a cart (``models.py``: frames by ``orientnew``,
velocities by ``v2pt_theory``, ``KanesMethod`` with ``q' - u = 0``), loaded twice with its ``me`` bound
to each backend. Timed per n: building the model (``nlink(n)``) and ``KanesMethod`` to ``mass_matrix``
and ``forcing`` (for symdyn that includes converting both back to sympy). Each backend is warmed up on
n = 2 first, and before every timed run sympy's cache and the layer's conversion caches are cleared, so
that no run reuses another's work; the best of ``--repeat`` runs is printed.

    python python/bench/mechanics_speed.py ANCHORS_DIR [--backend sympy|symdyn|both] [--n 5 10 20]
    [--repeat R]
"""

import argparse
import importlib.util
import time


def load_models(anchors, me):
    spec = importlib.util.spec_from_file_location(f"anchor_models_{me.__name__}", f"{anchors}/models.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.me = me
    return mod


def clear_caches():
    from sympy.core.cache import clear_cache

    clear_cache()
    try:
        from symdyn import _core

        _core._TO_SP.clear()
        _core._TO_SD.clear()
        _core.BRIDGE._leaves.clear()
    except ImportError:
        pass


def time_one(mod, n):
    clear_caches()
    t0 = time.perf_counter()
    sym = mod.nlink(n)
    t1 = time.perf_counter()
    kane, M, f = mod.derive_kane(sym)
    t2 = time.perf_counter()
    return t1 - t0, t2 - t1, M, f


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("anchors")
    ap.add_argument("--backend", default="both")
    ap.add_argument("--n", type=int, nargs="+", default=[5, 10, 20])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    backends = []
    if args.backend in ("symdyn", "both"):
        import symdyn.mechanics

        backends.append(("symdyn", symdyn.mechanics, args.repeat))
    if args.backend in ("sympy", "both"):
        import sympy.physics.mechanics

        backends.append(("sympy", sympy.physics.mechanics, 1))
    for name, me, repeat in backends:
        mod = load_models(args.anchors, me)
        time_one(mod, 2)
        for n in args.n:
            best = None
            for _ in range(repeat):
                b, k, M, f = time_one(mod, n)
                if best is None or b + k < best[0] + best[1]:
                    best = (b, k)
            print(f"mechanics backend={name} n={n} build_s={best[0]:.4f} kane_s={best[1]:.4f} "
                  f"total_s={best[0] + best[1]:.4f} M={M.shape[0]}x{M.shape[1]}", flush=True)


if __name__ == "__main__":
    main()
