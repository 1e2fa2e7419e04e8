"""sympy expressions across the boundary: values kept (random points), sharing kept (a DAG of 2**40
paths crosses as its few distinct nodes, in well under a second), symdyn's canonical form on the way
(sin^2 + cos^2 of the same angle is not simplified, but x - x is 0), and what has no counterpart raises
NotImplementedError naming it."""

import random
import time

import pytest

sp = pytest.importorskip("sympy")

from symdyn.bridge import Bridge  # noqa: E402

t = sp.Symbol("t")
q1, q2, u1 = [sp.Function(n)(t) for n in ("q1", "q2", "u1")]
m, g, length = sp.symbols("m g L")


def values_equal(a, b, symbols, trials=20):
    rng = random.Random(3)
    for _ in range(trials):
        point = {s: rng.uniform(0.3, 1.7) for s in symbols}
        va, vb = complex(a.subs(point).evalf()), complex(b.subs(point).evalf())
        assert abs(va - vb) <= 1e-12 * (1 + abs(vb)), (a, b, va, vb)


def test_round_trips_keep_values():
    b = Bridge()
    b.declare([q1, q2], "coordinate")
    b.declare([u1], "speed")
    dq1 = sp.Derivative(q1, t)
    exprs = [
        m * g * length * sp.sin(q1) + sp.Rational(3, 7) * u1**2,
        sp.cos(q1 - q2) / (m + length**2) - sp.exp(-q2) * sp.log(m),
        sp.sqrt(m**2 + length**2) + sp.Abs(q1 - 1) + sp.atan2(q2, q1),
        sp.tan(q1) * dq1 + sp.Derivative(q2, (t, 2)) * m,
        sp.Float(0.125) * q1 + 2**70 * m,
    ]
    leaves = [m, g, length, q1, q2, u1, dq1, sp.Derivative(q2, (t, 2))]
    for e in exprs:
        back = b.to_sympy(b.to_symdyn(e))
        values_equal(back, e, leaves)


def test_canonical_form_on_the_way():
    b = Bridge()
    assert b.to_sympy(b.to_symdyn(m - m)) == 0
    assert b.to_sympy(b.to_symdyn(2 * m + 3 * m)) == 5 * m
    # The same name is the same symbol in every conversion.
    assert str(b.to_symdyn(m) ) == str(b.to_symdyn(m))
    assert b.to_symdyn(m) == b.to_symdyn(m)


def test_sharing_crosses_as_a_dag():
    x = sp.Symbol("x")
    e = x
    for _ in range(40):
        e = e * e + x  # 2**40 paths, 41 distinct sums
    b = Bridge()
    start = time.perf_counter()
    s = b.to_symdyn(e)
    back = b.to_sympy(s)
    assert time.perf_counter() - start < 2.0
    assert s.dag_size < 200
    # Sharing kept on the way back: the innermost square is one object.
    inner = back
    while isinstance(inner, sp.Add):
        inner = next(a for a in inner.args if isinstance(a, sp.Pow)).base
    assert inner == x


def test_what_has_no_counterpart_is_refused_by_name():
    b = Bridge()
    x = sp.Symbol("x")
    with pytest.raises(NotImplementedError, match="asinh"):
        b.to_symdyn(sp.asinh(x))
    with pytest.raises(NotImplementedError, match="symbolic exponent"):
        b.to_symdyn(x**m)
    with pytest.raises(NotImplementedError, match="derivative"):
        b.to_symdyn(sp.Derivative(q1, m))
    with pytest.raises(NotImplementedError):
        b.to_symdyn(sp.Function("f")(x))
    with pytest.raises(ValueError):
        b.declare([q1], "wheel")


def test_inverse_trigonometric_functions_cross_as_atan2():
    """atan, asin and acos become symdyn's atan2 of the same value (and atan comes back as atan)."""
    x = sp.Symbol("x")
    b = Bridge()
    assert b.to_sympy(b.to_symdyn(sp.atan(x))) == sp.atan(x)
    rng = random.Random(4)
    for f in (sp.atan(3 * x), sp.asin(x), sp.acos(x), sp.asin(x / 2) * sp.acos(x) + sp.atan(x) ** 2):
        back = b.to_sympy(b.to_symdyn(f))
        for _ in range(20):
            v = rng.uniform(-0.99, 0.99)
            assert abs(float(back.subs(x, v)) - float(f.subs(x, v))) < 1e-13


def test_inverse_trig_functions_come_back_as_themselves():
    # asin and acos cross as atan2 forms (exact identities) and are read back as the functions.
    from symdyn import _core

    x, y = sp.symbols("x y")
    for e in (sp.asin(x), sp.acos(x), sp.atan(x), sp.asin(x * y) + sp.acos(y)):
        back = _core.sym(_core.sd(e))
        assert back.atoms(sp.asin, sp.acos, sp.atan, sp.atan2) == e.atoms(sp.asin, sp.acos, sp.atan, sp.atan2)
        assert sp.simplify(back - e) == 0
    # A different root is a different function: atan2 stays.
    e = sp.atan2(x, sp.sqrt(2 - x**2))
    assert _core.sym(_core.sd(e)) == e
