"""Simulation from Python as control people use it (inputs as callables, on a time grid or as linear
feedback; events; dense output; named results), compiled objects across threads, and pickling into a
fresh process."""

import concurrent.futures
import multiprocessing
import pickle

import numpy as np
import pytest

import symdyn


@pytest.fixture(scope="module")
def cp():
    return symdyn.compile(symdyn.models.cart_pole())


@pytest.fixture(scope="module")
def gain(cp):
    a, b = cp.linearize([0.0, 0.0, 0.0, 0.0])
    return symdyn.lqr(a, b, np.diag([1.0, 10.0, 1.0, 1.0]), np.eye(1))


def test_the_result_is_named_and_still_unpacks_as_before(cp):
    res = cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, h=1e-3)
    t, x, names = res
    assert names == cp.states == res.names
    assert x.shape == (1001, 4) and t.shape == (1001,)
    assert np.array_equal(res["theta"], x[:, 1])
    assert np.array_equal(res["F_c"], res.r[:, 0]) and res.input_names == ["F_c"]
    assert res[0] is not None and np.array_equal(res[1], x)
    assert res.status == "finished"
    with pytest.raises(KeyError, match="not a state"):
        res["nope"]


def test_feedback_in_rust_is_the_same_run_as_the_same_law_in_python(cp, gain):
    x_op = np.zeros(4)
    r_op = np.array([0.5])
    fed = cp.simulate([0.0, 0.2, 0.0, 0.0], 5.0, gain=gain, x_op=x_op, r_op=r_op)
    called = cp.simulate([0.0, 0.2, 0.0, 0.0], 5.0, r=lambda t, x: r_op - gain @ (x - x_op))
    assert np.abs(fed.x - called.x).max() < 1e-12
    # The inputs recorded are the law at each sample.
    assert np.abs(fed.r[:, 0] - (r_op[0] - fed.x @ gain[0])).max() < 1e-12
    # And the law balances the pole: the angle is small at the end.
    assert abs(fed["theta"][-1]) < 0.2 / 10


def test_inputs_on_a_time_grid_are_interpolated_linearly_and_held_at_the_ends(cp):
    grid_t = np.array([0.0, 0.5, 1.0])
    grid_r = np.array([[0.0], [2.0], [-1.0]])
    res = cp.simulate([0.0, 0.0, 0.0, 0.0], 1.5, r=grid_r, r_times=grid_t)
    want = np.interp(res.t, grid_t, grid_r[:, 0])
    assert np.abs(res.r[:, 0] - want).max() < 1e-12
    assert res.r[-1, 0] == -1.0


def test_dense_output_gives_the_times_asked_for(cp):
    times = np.linspace(0.0, 2.0, 9)
    dense = cp.simulate([0.0, 0.1, 0.0, 0.0], 2.0, method="dopri", t_eval=times, rtol=1e-10, atol=1e-10)
    assert np.array_equal(dense.t, times)
    fine = cp.simulate([0.0, 0.1, 0.0, 0.0], 2.0, h=1e-4)
    idx = np.rint(times / 1e-4).astype(int)
    assert np.abs(dense.x - fine.x[idx]).max() < 1e-8


def test_the_implicit_methods_agree_with_dormand_prince_and_take_the_tapes_jacobian(cp):
    times = np.linspace(0.0, 2.0, 9)
    dopri = cp.simulate([0.0, 0.1, 0.0, 0.0], 2.0, method="dopri", t_eval=times, rtol=1e-11, atol=1e-11)
    for method, within in (("radau", 1e-7), ("bdf", 1e-6)):
        run = cp.simulate([0.0, 0.1, 0.0, 0.0], 2.0, method=method, t_eval=times, rtol=1e-10, atol=1e-10)
        assert np.array_equal(run.t, times)
        assert np.abs(run.x - dopri.x).max() < within, method
    with pytest.raises(symdyn.SymdynError, match="radau or bdf"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, method="euler")


class ThetaReaches:
    """scipy's event protocol: a callable with ``terminal`` and ``direction``."""

    def __init__(self, level, terminal, direction):
        self.level, self.terminal, self.direction = level, terminal, direction

    def __call__(self, t, x):
        return x[1] - self.level


def test_a_terminal_event_stops_the_run_on_the_crossing(cp):
    res = cp.simulate([0.0, 0.1, 0.0, 0.0], 10.0, events=[ThetaReaches(1.0, True, 1)])
    assert res.status == "event"
    (te,) = res.t_events[0]
    assert res.t[-1] == te and abs(res["theta"][-1] - 1.0) < 1e-9
    # The same crossing located independently: a fine fixed-step run, interpolated.
    fine = cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, h=1e-5)
    k = np.argmax(fine["theta"] >= 1.0)
    t0, t1, y0, y1 = fine.t[k - 1], fine.t[k], fine["theta"][k - 1], fine["theta"][k]
    assert abs(te - (t0 + (1.0 - y0) * (t1 - t0) / (y1 - y0))) < 1e-8


def test_recorded_events_count_each_crossing_in_its_direction(cp, gain):
    # Balanced from 0.2 rad the angle overshoots through zero; every crossing is recorded and the
    # run goes on to the end.
    down = ThetaReaches(0.0, False, -1)
    both = ThetaReaches(0.0, False, 0)
    res = cp.simulate([0.0, 0.2, 0.0, 0.0], 5.0, gain=gain, events=[down, both])
    assert res.status == "finished" and res.t[-1] == 5.0
    theta = res["theta"]
    signs = np.sign(theta[1:]) != np.sign(theta[:-1])
    falling = np.sum(signs & (theta[1:] < theta[:-1]))
    assert len(res.t_events[0]) == falling >= 1
    assert len(res.t_events[1]) == np.sum(signs)


def test_bad_inputs_and_events_are_refused_by_name(cp, gain):
    def boom(t, x):
        raise RuntimeError("the controller failed")

    with pytest.raises(RuntimeError, match="the controller failed"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, r=boom)
    with pytest.raises(symdyn.LengthError, match=r"r\(t, x\)"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, r=lambda t, x: [1.0, 2.0])
    with pytest.raises(TypeError, match="callable"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, events=[3.0])
    with pytest.raises(symdyn.LengthError, match="gain"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, gain=np.ones((2, 4)))
    with pytest.raises(symdyn.SymdynError, match="r_times"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, r=[[0.0], [1.0]], r_times=[1.0, 0.0])
    with pytest.raises(symdyn.SymdynError, match="without a gain"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, x_op=np.zeros(4))

    def bad_event(t, x):
        raise ValueError("event trouble")

    with pytest.raises(ValueError, match="event trouble"):
        cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, events=[bad_event])


@pytest.mark.parametrize("make", [symdyn.models.cart_pole, lambda: symdyn.models.n_pendulum_cart(3),
                                  symdyn.models.four_bar, symdyn.models.bicycle])
def test_a_compiled_model_pickles_and_evaluates_the_same(make):
    a = symdyn.compile(make())
    a.set_parameters({a.parameters[0]: 1.2345})
    b = pickle.loads(pickle.dumps(a))
    assert b.states == a.states and b.inputs == a.inputs and b.parameters == a.parameters
    assert np.array_equal(b.parameter_values, a.parameter_values)
    rng = np.random.default_rng(7)
    for _ in range(20):
        x = rng.normal(size=len(a.states)) * 0.3
        r = rng.normal(size=len(a.inputs))
        try:
            want = a.rhs(0.0, x, r)
        except symdyn.SymdynError as e:  # a constrained model at a state off its constraints
            with pytest.raises(type(e)):
                b.rhs(0.0, x, r)
            continue
        assert np.array_equal(want, b.rhs(0.0, x, r))


def test_a_pickle_that_is_not_one_is_refused():
    with pytest.raises(symdyn.SymdynError, match="line"):
        symdyn._symdyn._rebuild_state_derivative("symdyn-eom 1\nx 1 2\n", [], [], False)


def _rhs_in_child(blob, x, r):
    obj = pickle.loads(blob)
    return obj.rhs(0.0, np.asarray(x), np.asarray(r)).tolist()


def test_a_pickled_model_rebuilds_in_a_fresh_process(cp):
    blob = pickle.dumps(cp)
    x, r = [0.1, 0.2, 0.3, 0.4], [0.5]
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=ctx) as pool:
        got = pool.submit(_rhs_in_child, blob, x, r).result(timeout=120)
    assert got == cp.rhs(0.0, np.asarray(x), np.asarray(r)).tolist()


def test_one_compiled_object_serves_many_threads_at_once(cp, gain):
    rng = np.random.default_rng(3)
    starts = [np.array([0.0, a, 0.0, 0.0]) for a in rng.uniform(-0.3, 0.3, size=16)]
    serial = [cp.simulate(x0, 2.0, gain=gain).x[-1] for x0 in starts]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda x0: cp.simulate(x0, 2.0, gain=gain).x[-1], starts))
    for a, b in zip(serial, threaded):
        assert np.array_equal(a, b)
