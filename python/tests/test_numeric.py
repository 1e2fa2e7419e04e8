"""The numeric half of the Python package against independent references: the chapter's matrix form of
the cart-pole (30.11), energy conservation, the hand linearization upright, the Whipple bicycle's
published weave speed, batches against single calls; and every error as a SymdynError subclass."""

import math

import numpy as np
import pytest

import symdyn


@pytest.fixture(scope="module")
def cart_pole():
    return symdyn.compile(symdyn.models.cart_pole())


def chapter_xdot(x, force, p):
    """x' of the cart-pole from the chapter's 30.11: M [x''; th''] = [F + mB L s th'^2; mB g L s]."""
    m_a, m_b, length, izz, g = p
    _, th, xd, thd = x
    c, s = math.cos(th), math.sin(th)
    mass = np.array([[m_a + m_b, m_b * length * c], [m_b * length * c, izz + m_b * length**2]])
    forcing = np.array([force + m_b * length * s * thd**2, m_b * g * length * s])
    return np.concatenate([[xd, thd], np.linalg.solve(mass, forcing)])


def test_cart_pole_is_the_chapters_matrix_form(cart_pole):
    assert cart_pole.states == ["x", "theta", "x'", "theta'"]
    assert cart_pole.inputs == ["F_c"]
    assert cart_pole.parameters == ["m_A", "m_B", "L", "I_zz", "g"]
    rng = np.random.default_rng(1)
    for _ in range(200):
        x = rng.uniform(-2, 2, 4)
        force = rng.uniform(-5, 5)
        p = rng.uniform(0.5, 2.0, 5)
        got = cart_pole.rhs(0.0, x, [force], p)
        np.testing.assert_allclose(got, chapter_xdot(x, force, p), rtol=1e-12, atol=1e-12)
    # Parameters by name keep the others.
    cart_pole.set_parameters({"m_A": 10.0, "m_B": 1.0, "L": 0.5, "I_zz": 1.0 / 12.0, "g": 9.81})
    assert cart_pole.parameter_values[4] == 9.81


def test_energy_is_conserved_without_force():
    cp = symdyn.compile(symdyn.models.cart_pole())
    m_a, m_b, length, izz, g = cp.parameter_values

    def energy(x):
        _, th, xd, thd = x
        kinetic = 0.5 * (m_a + m_b) * xd**2 + m_b * length * math.cos(th) * xd * thd + 0.5 * (izz + m_b * length**2) * thd**2
        return kinetic + m_b * g * length * math.cos(th)

    for method in ["rk4", "dopri"]:
        t, x, names = cp.simulate([0.0, 0.1, 0.0, 0.0], 10.0, h=1e-3, method=method, rtol=1e-11, atol=1e-11)
        assert names == cp.states
        assert x.shape == (len(t), 4)
        assert abs(t[-1] - 10.0) < 1e-9
        drift = max(abs(energy(row) - energy(x[0])) for row in x)
        assert drift < 1e-7, (method, drift)


def test_linearization_upright_is_the_hand_one(cart_pole):
    p = np.array([10.0, 1.0, 0.5, 1.0 / 12.0, 9.8])
    cart_pole.set_parameters(p)
    a, b = cart_pole.linearize(np.zeros(4), [0.0])
    m_a, m_b, length, izz, g = p
    m0 = np.array([[m_a + m_b, m_b * length], [m_b * length, izz + m_b * length**2]])
    want_a = np.zeros((4, 4))
    want_a[0, 2] = want_a[1, 3] = 1.0
    want_a[2:, 1] = np.linalg.solve(m0, [0.0, m_b * g * length])
    want_b = np.zeros((4, 1))
    want_b[2:, 0] = np.linalg.solve(m0, [1.0, 0.0])
    np.testing.assert_allclose(a, want_a, atol=1e-12)
    np.testing.assert_allclose(b, want_b, atol=1e-12)
    k = symdyn.lqr(a, b, np.eye(4), np.eye(1))
    assert np.all(np.linalg.eigvals(a - b @ k).real < 0)


def test_a_batch_is_one_call_per_state():
    chain = symdyn.compile(symdyn.models.n_pendulum_cart(10))
    assert len(chain.states) == 22
    rng = np.random.default_rng(2)
    x = rng.uniform(-1.5, 1.5, (1000, 22))
    r = rng.uniform(-3, 3, (1000, 1))
    t = rng.uniform(0, 1, 1000)
    batch = chain.rhs_batch(t, x, r)
    assert batch.shape == (1000, 22)
    for k in range(0, 1000, 37):
        # The batch's fused solve sums in another order than eval's loops: equal to round-off, and
        # any mix-up of rows, inputs or times would differ at order one.
        want = chain.rhs(t[k], x[k], r[k])
        np.testing.assert_allclose(batch[k], want, rtol=0, atol=1e-10 * (1 + np.abs(want).max()))


def test_the_bicycle_weaves_below_its_published_weave_speed():
    bike = symdyn.compile(symdyn.models.bicycle())
    assert bike.is_constrained
    assert len(bike.states) == 16

    # The lateral subsystem: roll, steer and their rates, among the independent states.
    names = [bike.states[i] for i in bike.independent_states]
    lateral = [names.index(n) for n in ["phi", "delta", "phi'", "delta'"]]

    def most_unstable(v):
        a, _ = bike.linearize(bike.upright(v), [0.0, 0.0])
        return max(np.linalg.eigvals(a[np.ix_(lateral, lateral)]).real)

    # Published (Meijaard et al. 2007): weave speed 4.29238253634111 m/s.
    assert most_unstable(4.28) > 0 > most_unstable(4.31)
    # A simulation keeps the state on the constraints and runs upright at 5 m/s.
    x0 = bike.upright(5.0)
    t, x, _ = bike.simulate(x0, 1.0, h=1e-3, r=[0.0, 0.0], every=100)
    assert abs(x[-1][3]) < 1e-9  # no roll from an upright start


def test_errors_are_symdyn_errors_with_the_rust_message(cart_pole):
    with pytest.raises(symdyn.LengthError) as e:
        cart_pole.rhs(0.0, [1.0, 2.0])
    assert e.value.kind == "LengthMismatch"
    assert "expected length 4, got 2" in str(e.value)
    with pytest.raises(symdyn.NonFiniteError):
        cart_pole.rhs(0.0, [0.0, float("nan"), 0.0, 0.0])
    with pytest.raises(symdyn.NonFiniteError):
        cart_pole.rhs(float("inf"), [0.0, 0.0, 0.0, 0.0])
    with pytest.raises(symdyn.ParameterError):
        cart_pole.set_parameters({"no_such_parameter": 1.0})
    with pytest.raises(symdyn.LengthError):
        cart_pole.set_parameters([1.0, 2.0])
    with pytest.raises(symdyn.SingularError):
        cart_pole.rhs(0.0, [0.0, 0.0, 0.0, 0.0], [0.0], [0.0, 0.0, 0.5, 0.0, 9.8])
    with pytest.raises(symdyn.SymdynError):
        symdyn.compile(symdyn.models.cart_pole(), method="newton")
    with pytest.raises(symdyn.SymdynError):
        symdyn.models.n_pendulum_cart(0)
    with pytest.raises(symdyn.SimulationError):
        symdyn.compile(symdyn.models.cart_pole()).simulate([0.0, 0.1, 0.0, 0.0], 1.0, method="dopri", rtol=-1.0)
    with pytest.raises(symdyn.LengthError):
        cart_pole.rhs_batch(0.0, np.zeros((3, 5)))
    with pytest.raises(TypeError):
        cart_pole.rhs(0.0, "not numbers")
    for cls in [symdyn.LengthError, symdyn.NonFiniteError, symdyn.SingularError, symdyn.ParameterError,
                symdyn.ConvergenceError, symdyn.SimulationError]:
        assert issubclass(cls, symdyn.SymdynError)


def test_emitted_c_carries_the_layout(cart_pole):
    header, source = cart_pole.emit_c("cp")
    assert "#define CP_NX 4" in header and "#define CP_P_m_A 0" in header
    assert '#include "cp.h"' in source
    assert "pub fn rhs(" in cart_pole.emit_rust("rhs")
    with pytest.raises(symdyn.SymdynError):
        cart_pole.emit_c("not-a-name")
