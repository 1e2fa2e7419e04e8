"""The compiled models' numeric surface under random input, 10,000 cases from a fixed seed: arrays of
random shapes (0-d to 3-d, empty ones), dtypes (float64, float32, ints, bools, complex, objects),
values (NaN, infinities, huge), parameters by dict and by array, and calls from several threads at
once. Every call returns a result of the documented shape or raises a SymdynError, TypeError or
ValueError: never a panic, a SystemError, or a quiet wrong shape."""

import concurrent.futures

import numpy as np
import pytest

import symdyn

ALLOWED = (symdyn.SymdynError, TypeError, ValueError)

# A warning is a failure: numpy's ComplexWarning was a complex array cast to real, quietly.
pytestmark = pytest.mark.filterwarnings("error")


def random_array(rng):
    kind = rng.integers(0, 10)
    if kind == 0:
        return None
    if kind == 1:
        return float(rng.normal())
    if kind == 2:
        return [float(v) for v in rng.normal(size=rng.integers(0, 6))]
    ndim = int(rng.integers(0, 4))
    shape = tuple(int(s) for s in rng.integers(0, 6, size=ndim))
    dtype = [np.float64, np.float32, np.int64, np.bool_, np.complex128, object][rng.integers(0, 6)]
    a = rng.normal(size=shape) * 10.0 ** rng.integers(-3, 4)
    if a.size and rng.random() < 0.2:
        a.flat[rng.integers(0, a.size)] = [np.nan, np.inf, -np.inf, 1e300][rng.integers(0, 4)]
    with np.errstate(all="ignore"):  # the generator's own casts (inf to int) are not under test
        return a.astype(dtype)


def call(cp, rng):
    nx, nr = len(cp.states), len(cp.inputs)
    which = rng.integers(0, 8)
    args = [random_array(rng) for _ in range(3)]
    if rng.random() < 0.5:  # a well-formed state, to reach the evaluation itself
        args[0] = rng.normal(size=nx) * 0.5
    if which == 0:
        out = cp.rhs(float(rng.normal()), args[0], args[1])
        assert out.shape == (nx,)
    elif which == 1:
        m = int(rng.integers(0, 5))
        x = rng.normal(size=(m, nx)) if rng.random() < 0.5 else args[0]
        out = cp.rhs_batch(args[2] if rng.random() < 0.3 else 0.0, x, args[1] if rng.random() < 0.5 else None)
        assert out.shape == (np.asarray(x).shape[0], nx)
    elif which == 2:
        m, f = cp.mass_matrix_and_forcing(args[0], args[1])
        assert m.shape[0] == m.shape[1] == f.shape[0]
    elif which == 3:
        a, b = cp.linearize(args[0], args[1])
        assert a.shape[0] == a.shape[1] and b.shape[0] == a.shape[0]
    elif which == 4:
        before = cp.parameter_values.copy()
        names = cp.parameters + ["nope"]
        d = {names[rng.integers(0, len(names))]: float(v) for v in rng.normal(size=rng.integers(0, 3))}
        if rng.random() < 0.3 and d:
            d[next(iter(d))] = float("nan")
        try:
            cp.set_parameters(d if rng.random() < 0.6 else args[2])
        except ALLOWED:
            np.testing.assert_array_equal(cp.parameter_values, before)
            raise
        # Keep the models' values sane for the next cases.
        cp.set_parameters(before)
    elif which == 5:
        t, x, names = cp.simulate(args[0], float(rng.uniform(-0.01, 0.02)), h=float(rng.choice([1e-3, 0.0, -1.0, np.nan])), r=args[1])
        assert x.shape == (len(t), nx) and names == cp.states
    elif which == 6:
        cp.rhs(0.0, args[0], args[1], args[2])
    else:
        cp.make_consistent(args[0])


@pytest.mark.parametrize("model", ["cart_pole", "four_bar"])
def test_random_calls_raise_only_typed_errors(model):
    cp = symdyn.compile(getattr(symdyn.models, model)())
    defaults = cp.parameter_values.copy()
    rng = np.random.default_rng(0xF022 + len(model))
    pool = concurrent.futures.ThreadPoolExecutor(3)
    pending = []
    for case in range(5_000):
        if case % 7 == 0:
            pending.append(pool.submit(call, cp, np.random.default_rng(case)))
            continue
        try:
            call(cp, rng)
        except ALLOWED:
            pass
        cp.set_parameters(defaults)
    for f in pending:
        try:
            f.result()
        except ALLOWED:
            pass
    pool.shutdown()
