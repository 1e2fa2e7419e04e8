"""``Dyadic``: sympy.physics.vector's dyadic, a dict from pairs of the layer's frames to nine measure
numbers (row by row) held as symdyn expressions."""

import sympy as sp
from sympy.physics.vector import Dyadic as SpDyadic

from .._core import sd, sym
from . import vector as _vector_module
from .vector import Vector, _basis, _is_zero, _operand, _vec


class Dyadic:
    """A dyadic: ``sum over pairs (A, B) of sum_ij m_ij (a_i | b_j)``."""

    __slots__ = ("_t",)
    _symdyn_tensor = True

    def __init__(self, inlist=0):
        self._t = {}
        if inlist != 0 and not isinstance(inlist, dict):
            if isinstance(inlist, list):
                for m, v1, v2 in inlist:
                    d = Dyadic._outer(_vec(v1) * m, _vec(v2))
                    for k, e in d._t.items():
                        self._add_term(k, e)
                return
            raise TypeError("a Dyadic is made from 0 or a list of (scalar, Vector, Vector)")
        if isinstance(inlist, dict):
            for k, m in inlist.items():
                self._add_term(k, tuple(sd(x) for x in m))

    def _add_term(self, key, m):
        old = self._t.get(key)
        if old is not None:
            m = tuple(a + b for a, b in zip(old, m))
        if all(x.is_zero for x in m):
            self._t.pop(key, None)
        else:
            self._t[key] = m

    @staticmethod
    def _outer(a, b):
        out = Dyadic(0)
        for fa, ca in a._t.items():
            for fb, cb in b._t.items():
                out._add_term((fa, fb), tuple(ca[i] * cb[j] for i in range(3) for j in range(3)))
        return out

    def _terms(self):
        return [(fa._rust(), fb._rust(), list(m)) for (fa, fb), m in self._t.items()]

    def __add__(self, other):
        if other == 0 if not isinstance(other, (Vector, Dyadic)) else False:
            return self
        if not isinstance(other, Dyadic):
            raise TypeError(f"a Dyadic plus a {type(other).__name__}")
        out = Dyadic(0)
        out._t = dict(self._t)
        for k, m in other._t.items():
            out._add_term(k, m)
        return out

    __radd__ = __add__

    def __neg__(self):
        out = Dyadic(0)
        out._t = {k: tuple(-x for x in m) for k, m in self._t.items()}
        return out

    def __sub__(self, other):
        return self + (-other)

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, other):
        if isinstance(other, (Vector, Dyadic)):
            raise TypeError("a Dyadic times a Vector or Dyadic: use & or ^")
        s = sd(other)
        out = Dyadic(0)
        for k, m in self._t.items():
            out._add_term(k, tuple(x * s for x in m))
        return out

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self * (sp.S.One / sp.sympify(other))

    def dot(self, other):
        """``D . v`` (a vector) or ``D . E`` (a dyadic)."""
        if isinstance(other, Dyadic):
            out = Dyadic(0)
            for (fa, fb), m in self._t.items():
                for i in range(3):
                    row = Vector(0)
                    for j in range(3):
                        row = row + _basis(fb, j) * m[3 * i + j]
                    out = out + Dyadic._outer(_basis(fa, i), row._left_dot_dyadic(other))
            return out
        v = _operand(other, "a Vector or Dyadic")
        out = Vector(0)
        for (fa, fb), m in self._t.items():
            w = v._components_sd(fb)
            out._add_term(fa, tuple(m[3 * i] * w[0] + m[3 * i + 1] * w[1] + m[3 * i + 2] * w[2] for i in range(3)))
        return out

    __and__ = dot

    def _left_dot(self, v):
        out = Vector(0)
        for (fa, fb), m in self._t.items():
            w = v._components_sd(fa)
            out._add_term(fb, tuple(w[0] * m[j] + w[1] * m[3 + j] + w[2] * m[6 + j] for j in range(3)))
        return out

    def __rand__(self, other):
        return self._left_dot(_operand(other))

    def cross(self, other):
        """``D x v``: each right-hand unit vector crossed with ``v``."""
        v = _operand(other, "a Vector")
        out = Dyadic(0)
        for (fa, fb), m in self._t.items():
            for j in range(3):
                right = _basis(fb, j).cross(v)
                for i in range(3):
                    if not m[3 * i + j].is_zero:
                        out = out + Dyadic._outer(_basis(fa, i) * m[3 * i + j], right)
        return out

    __xor__ = cross

    def __rxor__(self, other):
        return _operand(other).cross(self)

    def to_matrix(self, reference_frame, second_reference_frame=None):
        """The 3x3 sympy Matrix of ``n_i . D . m_j`` (``m`` the second frame, else the first)."""
        f2 = second_reference_frame or reference_frame
        rows = []
        for i in range(3):
            left = _basis(reference_frame, i)
            v = left._left_dot_dyadic(self)
            rows.append([sym(c) for c in v._components_sd(f2)])
        return sp.Matrix(rows)

    def express(self, frame1, frame2=None):
        """The same dyadic with its entries in ``frame1`` (left) and ``frame2`` (right)."""
        f2 = frame2 or frame1
        out = Dyadic(0)
        m = []
        for i in range(3):
            v = _basis(frame1, i)._left_dot_dyadic(self)
            m.extend(v._components_sd(f2))
        out._add_term((frame1, f2), tuple(m))
        return out

    def dt(self, frame):
        """The time derivative in ``frame``."""
        out = Dyadic(0)
        for (fa, fb), m in self._t.items():
            for i in range(3):
                for j in range(3):
                    e = m[3 * i + j]
                    if e.is_zero:
                        continue
                    a, b = _basis(fa, i), _basis(fb, j)
                    out = out + Dyadic._outer(a, b) * sym(e.dt())
                    out = out + Dyadic._outer(a.dt(frame) * e, b) + Dyadic._outer(a * e, b.dt(frame))
        return out

    def applyfunc(self, f):
        """``f`` applied to every entry."""
        out = Dyadic(0)
        for k, m in self._t.items():
            out._add_term(k, tuple(sd(f(sym(x))) for x in m))
        return out

    def subs(self, *args, **kwargs):
        """sympy's ``subs`` on every entry."""
        return self.applyfunc(lambda x: x.subs(*args, **kwargs))

    def simplify(self):
        """sympy's ``simplify`` on every entry."""
        return self.applyfunc(sp.simplify)

    def xreplace(self, rule):
        """sympy's ``xreplace`` on every entry."""
        return self.applyfunc(lambda x: x.xreplace(rule))

    def evalf(self, n=15, subs=None, **kwargs):
        """sympy's ``evalf`` on every entry."""
        return self.applyfunc(lambda x: x.evalf(n, subs=subs, **kwargs))

    @property
    def args(self):
        """``[(scalar, a_i, b_j), ...]`` as sympy keeps them."""
        out = []
        for (fa, fb), m in self._t.items():
            for i in range(3):
                for j in range(3):
                    if not m[3 * i + j].is_zero:
                        out.append((sym(m[3 * i + j]), _basis(fa, i), _basis(fb, j)))
        return out

    def __eq__(self, other):
        if other == 0 if not isinstance(other, (Vector, Dyadic)) else False:
            other = Dyadic(0)
        if not isinstance(other, Dyadic):
            # As sympy's: a dyadic compared with anything but a dyadic or 0 is a mistake.
            raise TypeError(f"A Dyadic must be supplied, not {type(other).__name__}")
        d = self - other
        if not d._t:
            return True
        frame = next(iter(d._t))[0]
        return all(_is_zero(x) for x in d.to_matrix(frame))

    def __ne__(self, other):
        return not self.__eq__(other)

    def __hash__(self):
        return hash(tuple((id(a), id(b), m) for (a, b), m in self._t.items()))

    def to_sympy(self):
        """The same dyadic as a sympy.physics.vector ``Dyadic`` on shadow frames (for printing)."""
        out = SpDyadic(0)
        for (fa, fb), m in self._t.items():
            a, b = fa._shadow(), fb._shadow()
            for i in range(3):
                for j in range(3):
                    if not m[3 * i + j].is_zero:
                        out = out + sym(m[3 * i + j]) * (a.x, a.y, a.z)[i].outer((b.x, b.y, b.z)[j])
        return out

    def __str__(self):
        return str(self.to_sympy())

    # Printing is sympy's own: each printer is handed the same dyadic on sympy frames of these names.
    def _latex(self, printer):
        return self.to_sympy()._latex(printer)

    def _pretty(self, printer):
        return self.to_sympy()._pretty(printer)

    def _sympystr(self, printer, *args, **kwargs):
        return self.to_sympy()._sympystr(printer, *args, **kwargs)

    def _repr_latex_(self):
        return "$" + sp.latex(self.to_sympy()) + "$"

    __repr__ = __str__


_vector_module.Dyadic = Dyadic


def _check_dyadic(other):
    """``other`` if it is a Dyadic, else ``TypeError``."""
    if not isinstance(other, Dyadic):
        raise TypeError(f"a Dyadic was needed, not {type(other).__name__}")
    return other
