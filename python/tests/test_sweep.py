"""The sweep example's backends (one process, a concurrent.futures pool, a dask.distributed cluster of
worker processes) give the same simulations, carried to the workers pickled."""

import importlib
import os
import sys

import numpy as np
import pytest

EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples")


@pytest.fixture(scope="module")
def sweep():
    # Imported by name (not from a path), so that a spawned worker process can import it too: its
    # functions travel to the pool by reference.
    if EXAMPLES not in sys.path:
        sys.path.insert(0, EXAMPLES)
    return importlib.import_module("sweep")


@pytest.fixture(scope="module")
def case(sweep):
    cp, gain = sweep.make_model()
    params, theta0 = sweep.draws(24, seed=11)
    return cp, gain, params, theta0


def test_the_serial_sweep_balances_every_case(sweep, case):
    cp, gain, params, theta0 = case
    out = sweep.serial(cp, gain, params, theta0, 1, 8)
    assert out.shape == (24, 5)
    assert np.all(out[:, 0] >= np.abs(theta0) - 1e-12)
    assert np.all(np.abs(out[:, 2]) < 0.05)


def test_a_process_pool_gives_the_serial_results(sweep, case):
    cp, gain, params, theta0 = case
    out, seconds = sweep.futures(cp, gain, params, theta0, 2, 8)
    assert seconds > 0
    assert np.array_equal(out, sweep.serial(cp, gain, params, theta0, 1, 8))


def test_a_dask_cluster_of_worker_processes_gives_the_serial_results(sweep, case):
    import dask.distributed  # noqa: F401  (installed by .ci/run: missing is a failure, not a skip)

    cp, gain, params, theta0 = case
    out, seconds = sweep.dask(cp, gain, params, theta0, 2, 8)
    assert seconds > 0
    assert np.array_equal(out, sweep.serial(cp, gain, params, theta0, 1, 8))
