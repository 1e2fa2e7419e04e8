"""The third hardening round's findings in the Python package: compiled objects from any thread and
from several at once, the GIL released and signals honoured in long calls, parameters set all or
nothing, arrays of the wrong shape refused by name, the bridge keeping distinct sympy objects distinct
(or refusing them), exact big integers, bounded derivative orders, and compile(km) compiling what
kanes_equations formed."""

import _thread
import concurrent.futures
import gc
import math
import sys
import threading
import time

import numpy as np
import pytest
import sympy as sp

import symdyn
import symdyn.mechanics as me
from symdyn.bridge import Bridge


@pytest.fixture(scope="module")
def cart_pole():
    return symdyn.compile(symdyn.models.cart_pole())


# Threads ------------------------------------------------------------------------------------------


def test_a_compiled_model_is_used_from_other_threads_and_from_several_at_once(cart_pole):
    rng = np.random.default_rng(3)
    states = rng.uniform(-1, 1, (200, 4))
    serial = [cart_pole.rhs(0.0, x, [0.3]) for x in states]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        futures = [pool.submit(cart_pole.rhs, 0.0, x, [0.3]) for x in states]
        batch = pool.submit(cart_pole.rhs_batch, 0.0, states, np.full((200, 1), 0.3))
        lin = pool.submit(cart_pole.linearize, np.zeros(4), [0.0])
        parallel = [f.result() for f in futures]
        np.testing.assert_array_equal(batch.result(), np.array(serial))
        assert lin.result()[0].shape == (4, 4)
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a, b)


def test_a_compiled_model_made_in_one_thread_is_dropped_in_another():
    caught = []
    old = sys.unraisablehook
    sys.unraisablehook = caught.append
    try:
        with concurrent.futures.ThreadPoolExecutor(1) as pool:
            cp = pool.submit(symdyn.compile, symdyn.models.cart_pole()).result()
        assert cp.rhs(0.0, [0.0, 0.1, 0.0, 0.0], [0.0]).shape == (4,)
        del cp
        gc.collect()
    finally:
        sys.unraisablehook = old
    assert caught == []


def test_long_calls_release_the_gil():
    chain = symdyn.compile(symdyn.models.n_pendulum_cart(5))
    ticks = []
    running = threading.Event()
    stop = threading.Event()

    def tick():
        running.set()
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    running.wait()
    before = len(ticks)
    chain.simulate(np.full(12, 0.1), 2.0, h=1e-4)
    during = len(ticks) - before
    stop.set()
    t.join()
    # With the GIL held for the whole run the other thread could not tick at all.
    assert during > 5, during


def test_ctrl_c_stops_a_simulation():
    chain = symdyn.compile(symdyn.models.n_pendulum_cart(10))
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        # About a minute of work: only the signal ends it early.
        chain.simulate(np.full(22, 0.1), 1000.0, h=1e-4, every=1000)
    timer.cancel()
    assert time.perf_counter() - t0 < 30.0


# Parameters and shapes ----------------------------------------------------------------------------


def test_a_failed_set_parameters_changes_nothing(cart_pole):
    cart_pole.set_parameters({"m_A": 10.0, "m_B": 1.0, "L": 0.5, "I_zz": 0.1, "g": 9.81})
    before = cart_pole.parameter_values.copy()
    with pytest.raises(symdyn.NonFiniteError, match="parameter `g`"):
        cart_pole.set_parameters({"m_A": 3.0, "g": float("nan")})
    np.testing.assert_array_equal(cart_pole.parameter_values, before)
    with pytest.raises(symdyn.ParameterError, match="lenght"):
        cart_pole.set_parameters({"m_A": 3.0, "lenght": 2.0})
    np.testing.assert_array_equal(cart_pole.parameter_values, before)
    with pytest.raises(symdyn.NonFiniteError):
        cart_pole.set_parameters([3.0, 1.0, float("inf"), 0.1, 9.81])
    np.testing.assert_array_equal(cart_pole.parameter_values, before)
    with pytest.raises(symdyn.ParameterError):
        cart_pole.rhs(0.0, [0.0, 0.1, 0.0, 0.0], [0.0], {"m_A": 3.0, "nope": 1.0})
    np.testing.assert_array_equal(cart_pole.parameter_values, before)


def test_arrays_of_the_wrong_shape_are_refused_by_name(cart_pole):
    x = np.zeros((3, 4))
    with pytest.raises(symdyn.LengthError, match="batch inputs r"):
        cart_pole.rhs_batch(0.0, x, np.zeros((1, 3)))
    with pytest.raises(symdyn.LengthError, match="batch inputs r"):
        cart_pole.rhs_batch(0.0, np.zeros((2, 4)), np.zeros((3, 1)))
    with pytest.raises(symdyn.LengthError, match="batch inputs r"):
        cart_pole.rhs_batch(0.0, x, np.zeros(3))
    with pytest.raises(symdyn.LengthError, match="batch times"):
        cart_pole.rhs_batch([0.0, 1.0], np.zeros((5, 4)))
    with pytest.raises(symdyn.LengthError, match=r"x: expected a 1-d array of 4, got an array of shape \[4, 1\]"):
        cart_pole.rhs(0.0, np.zeros((4, 1)), [0.0])
    with pytest.raises(symdyn.LengthError, match="batch states x"):
        cart_pole.rhs_batch(0.0, np.zeros((3, 5)))
    # Any real dtype is taken.
    got = cart_pole.rhs_batch(0.0, np.zeros((3, 4), dtype=np.int64), np.zeros((3, 1), dtype=np.float32))
    assert got.shape == (3, 4)
    np.testing.assert_array_equal(cart_pole.rhs(0, np.array([0, 0, 0, 0]), [0]), np.zeros(4))


# The bridge ---------------------------------------------------------------------------------------


def test_distinct_sympy_symbols_of_one_name_stay_distinct():
    x = sp.Symbol("x")
    for other in (sp.Symbol("x", positive=True), sp.Dummy("x")):
        br = Bridge()
        e = br.to_symdyn(x - other)
        assert not e.is_zero
        back = br.to_sympy(e)
        assert back == x - other and other in back.free_symbols and x in back.free_symbols
    t = sp.Symbol("t")
    q, qr = sp.Function("q")(t), sp.Function("q", real=True)(t)
    br = Bridge()
    e = br.to_symdyn(q - qr)
    assert not e.is_zero and br.to_sympy(e) == q - qr
    assert br.name_of(q) != br.name_of(qr)
    a, b = sp.symbols("A B", commutative=False)
    with pytest.raises(NotImplementedError, match="noncommutative"):
        Bridge().to_symdyn(a * b - b * a)
    br = Bridge()
    e = br.to_symdyn(sp.Symbol("pi") - sp.pi)
    assert not e.is_zero
    assert br.to_sympy(e) == sp.Symbol("pi") - sp.pi
    # The same object twice is one symbol.
    assert Bridge().to_symdyn(x - x).is_zero


def test_the_bridge_names_what_it_cannot_take():
    x = sp.Symbol("x")
    cases = [
        (sp.Piecewise((x, x > 0), (0, True)), "Piecewise"),
        (sp.Integral(x, x), "Integral"),
        (sp.Matrix([[x, 1]]), "Matrix"),
    ]
    for e, name in cases:
        with pytest.raises(NotImplementedError, match=name):
            Bridge().to_symdyn(e)
    with pytest.raises(TypeError, match="NoneType"):
        Bridge().to_symdyn(None)


def test_integers_are_exact_at_any_size():
    br = Bridge()
    x = br.to_symdyn(sp.Symbol("x"))
    assert x * (2**63 + 1) - x * 2**63 == x
    assert x * (10**40 + 1) - x * 10**40 == x
    n = 10**30000 + 7
    back = br.to_sympy(br.to_symdyn(sp.Integer(n)))
    assert back == n


def test_derivative_orders_are_bounded():
    t = sp.Symbol("t")
    q = sp.Function("q")(t)
    br = Bridge()
    assert br.to_sympy(br.to_symdyn(q.diff(t, 3))) == q.diff(t, 3)
    for order in (65, 2**31, 2**32 - 1, 2**70):
        with pytest.raises(symdyn.SymdynError, match="order"):
            Bridge().to_symdyn(sp.Derivative(q, (t, order)))


# compile(km) ---------------------------------------------------------------------------------------


def _slider():
    q, u, F = me.dynamicsymbols("q u F")
    m, k = sp.symbols("m k")
    N = me.ReferenceFrame("N")
    P = me.Point("P")
    P.set_vel(N, u * N.x)
    pa = me.Particle("pa", P, m)
    km = me.KanesMethod(N, q_ind=[q], u_ind=[u], kd_eqs=[q.diff() - u])
    km.kanes_equations([pa], [(P, (F - k * q) * N.x)])
    return km, pa, (m, k)


def test_compile_compiles_what_kanes_equations_formed():
    km, pa, (m, k) = _slider()
    formed = km.mass_matrix, km.forcing
    pa.mass = 5 * m  # changed after the equations were formed: sympy keeps what was formed
    assert (km.mass_matrix, km.forcing) == formed
    rhs = symdyn.compile(km, parameters={m: 2.0, k: 3.0})
    # u' = (F - k q) / m with the mass as formed (m = 2), not 5 m.
    got = rhs.rhs(0.0, [0.5, 0.0], [1.0])
    np.testing.assert_allclose(got, [0.0, (1.0 - 3.0 * 0.5) / 2.0], rtol=1e-15)
    with pytest.raises(symdyn.ParameterError, match="lenght"):
        symdyn.compile(km, parameters={m: 2.0, k: 3.0, "lenght": 1.0})
    assert math.isfinite(got[1])


def test_complex_arrays_are_refused_not_cast(cart_pole):
    # numpy's cast to float drops the imaginary part with only a warning: a quiet wrong number.
    with pytest.raises(TypeError, match="complex"):
        cart_pole.rhs(0.0, np.array([0, 0.1 + 1j, 0, 0]), [0.0])
    with pytest.raises(TypeError, match="complex"):
        cart_pole.rhs_batch(0.0, np.zeros((2, 4), dtype=complex))


def test_a_large_batch_runs_in_chunks_and_names_the_right_state(cart_pole):
    # Past the 16,384 states of one chunk (signals are checked between chunks).
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, (40_000, 4))
    whole = cart_pole.rhs_batch(0.0, x)
    np.testing.assert_array_equal(whole[35_000], cart_pole.rhs_batch(0.0, x[35_000:35_001])[0])
    x[35_000, 1] = np.nan
    with pytest.raises(symdyn.NonFiniteError, match="state 35000 of the batch"):
        cart_pole.rhs_batch(0.0, x)
