"""What every part of ``symdyn.vector`` and ``symdyn.mechanics`` shares: one bridge between sympy and symdyn (so that a name
means one symbol everywhere), the conversions with their caches, and the registry that maps symdyn's
frames back to the layer's.

Scalars the user gives are sympy; the layer keeps symdyn ``Expression`` handles (a canonical DAG in
Rust) and converts back to sympy only where a result is returned. In the layer's own expressions every
function of time is of kind ``dynamic``; ``KanesMethod`` and ``LagrangesMethod`` rebuild what they use
with the kinds they learn (coordinates, speeds, inputs) through a ``Realm``.
"""

import weakref

import sympy as sp
from sympy.core.function import AppliedUndef

from . import _symdyn
from .bridge import Bridge

BRIDGE = Bridge(time=sp.Symbol("t"))
_TO_SD = {}
_TO_SP = {}
_FRAMES = weakref.WeakValueDictionary()

ZERO = BRIDGE.to_symdyn(0)


def sd(x):
    """A sympy scalar (or number) as a symdyn Expression, cached."""
    if isinstance(x, _symdyn.Expression):
        return x
    if isinstance(x, int) and not isinstance(x, bool):
        return BRIDGE.to_symdyn(sp.Integer(x))
    try:
        return _TO_SD[x]
    except KeyError:
        pass
    except TypeError:  # unhashable
        raise TypeError(f"{x!r} is not a scalar") from None
    if getattr(x, "_symdyn_tensor", False):
        raise TypeError(f"a {type(x).__name__} where a scalar was expected")
    s = sp.sympify(x)
    if not isinstance(s, sp.Expr):
        raise TypeError(f"{x!r} is not a scalar expression")
    e = BRIDGE.to_symdyn(s)
    _TO_SD[x] = e
    return e


def sym(e):
    """A symdyn Expression as a sympy expression, cached (each distinct node built once)."""
    try:
        return _TO_SP[e]
    except KeyError:
        pass
    s = BRIDGE.to_sympy(e)
    _TO_SP[e] = s
    # The way back is remembered too, except for numbers: sympy evaluates what symdyn keeps exact
    # (symdyn's cos(pi) is -1 to sympy), and -1 must then come back as -1, not as cos(pi).
    if len(_TO_SD) < 1_000_000 and not s.is_Number:
        _TO_SD.setdefault(s, e)
    return s


def tidy(e, limit=48):
    """``e`` simplified by symdyn where it is small (so that a result such as ``Iz - a**2*m +
    a**2*m*(sin(q)**2 + cos(q)**2)`` reads ``Iz``); large expressions are left as derived."""
    if e.dag_size > limit:
        return e
    try:
        s = e.simplify()
    except _symdyn.SymdynError:
        return e
    return s if s.dag_size <= e.dag_size else e


def sym_many(exprs):
    """Several symdyn Expressions as sympy expressions, converted together (shared parts once)."""
    todo = [e for e in exprs if e not in _TO_SP]
    if todo:
        for e, s in zip(todo, BRIDGE.to_sympy_many(todo)):
            _TO_SP[e] = s
    return [_TO_SP[e] for e in exprs]


def register(frame, rust):
    """Records that ``rust`` (a symdyn Frame) is the layer's ``frame``."""
    _FRAMES[rust.id] = frame


def frame_of(rust):
    """The layer's frame for a symdyn Frame."""
    try:
        return _FRAMES[rust.id]
    except KeyError:
        raise RuntimeError(f"symdyn frame {rust.name} is not one of the layer's") from None


def is_dynamicsymbol(x):
    """True for ``q(t)`` as ``dynamicsymbols`` makes it."""
    return isinstance(x, AppliedUndef) and x.args == (BRIDGE.time,)


class Realm:
    """The layer's objects rebuilt with known kinds: each function of time named in ``kinds``
    (``coordinate``, ``speed``, ``input``) becomes a symbol of that kind, and every frame is rebuilt on
    those symbols (once per realm)."""

    def __init__(self, kinds):
        self.kinds = dict(kinds)
        self.frames = {}
        self._cache = {}

    def ex(self, e):
        """``e`` (an Expression of the layer) with this realm's kinds."""
        try:
            return self._cache[e]
        except KeyError:
            pass
        (out,) = _symdyn.rekind([e], BRIDGE.table, self.kinds)
        self._cache[e] = out
        return out

    def many(self, exprs):
        """Several expressions at once (one pass over their leaves)."""
        todo = [e for e in exprs if e not in self._cache]
        if todo:
            for e, out in zip(todo, _symdyn.rekind(todo, BRIDGE.table, self.kinds)):
                self._cache[e] = out
        return [self._cache[e] for e in exprs]

    def frame(self, f):
        """The layer's frame ``f`` built in this realm."""
        return f._rust(self)

    def terms(self, v):
        """A layer vector's terms in this realm."""
        out = []
        for f, c in v._t.items():
            a, b, d = self.many(c)
            out.append((self.frame(f), a, b, d))
        return out
