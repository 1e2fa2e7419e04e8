"""``Vector``: sympy.physics.vector's vector (``+ - * / & ^ |``, ``dot``, ``cross``, ``outer``,
``express``, ``dt``, ``diff``, ``to_matrix``, ``magnitude``, ``normalize``), with its measure numbers held
as symdyn expressions and every operation that needs orientations done in Rust.

A vector is a dict from the layer's frames to three measure numbers. Results that are scalars or
matrices come back as sympy objects.
"""

import sympy as sp
from sympy.physics.mechanics import find_dynamicsymbols
from sympy.physics.vector import Vector as SpVector

from .. import _core, _symdyn
from .._core import ZERO, frame_of, sd, sym


def _rs(fn, *args):
    """A Rust kinematics call; frames that are not connected raise ``ValueError`` as in sympy."""
    try:
        return fn(*args)
    except _symdyn.SymdynError as e:
        raise ValueError(str(e)) from None


def _from_terms(terms):
    v = Vector(0)
    for rf, a, b, c in terms:
        v._add_term(frame_of(rf), (a, b, c))
    return v


def _operand(x, what="a Vector"):
    """The other side of a product (dot, cross, outer): a Vector, not even the scalar 0 (a TypeError,
    as in sympy: ``v & 0`` is a mistake, not a zero)."""
    if isinstance(x, Vector):
        return x
    raise TypeError(f"{what} must be supplied, not {type(x).__name__}")


def _vec(x, what="a vector"):
    if isinstance(x, Vector):
        return x
    if x == 0:
        return Vector(0)
    raise TypeError(f"{what} was expected, got {type(x).__name__}")


class Vector:
    """A vector: ``sum over frames F of (x F.x + y F.y + z F.z)``."""

    __slots__ = ("_t", "__weakref__")
    _symdyn_tensor = True
    simp = False

    def __init__(self, inlist=0):
        self._t = {}
        if isinstance(inlist, dict):
            for f, m in inlist.items():
                self._add_term(f, tuple(sd(m[i]) for i in range(3)))
        elif isinstance(inlist, (list, tuple)):
            for m, f in inlist:
                self._add_term(f, tuple(sd(m[i]) for i in range(3)))
        elif inlist != 0:
            raise TypeError("a Vector is made from 0, a dict {frame: measure numbers} or a list of (Matrix, frame)")

    def _add_term(self, f, c):
        old = self._t.get(f)
        if old is not None:
            c = (old[0] + c[0], old[1] + c[1], old[2] + c[2])
        if all(x.is_zero for x in c):
            self._t.pop(f, None)
        else:
            self._t[f] = c

    def _terms(self):
        return [(f._rust(), c[0], c[1], c[2]) for f, c in self._t.items()]

    # --- algebra -------------------------------------------------------------------------------
    def __add__(self, other):
        if isinstance(other, Dyadic):
            return NotImplemented
        other = _vec(other, "a Vector to add")
        out = Vector(0)
        out._t = dict(self._t)
        for f, c in other._t.items():
            out._add_term(f, c)
        return out

    __radd__ = __add__

    def __neg__(self):
        out = Vector(0)
        out._t = {f: (-c[0], -c[1], -c[2]) for f, c in self._t.items()}
        return out

    def __sub__(self, other):
        return self + (-_vec(other, "a Vector to subtract"))

    def __rsub__(self, other):
        return _vec(other, "a Vector") + (-self)

    def __mul__(self, other):
        if isinstance(other, (Vector, Dyadic)):
            raise TypeError("a Vector times a Vector: use & (dot), ^ (cross) or | (outer)")
        s = sd(other)
        out = Vector(0)
        for f, c in self._t.items():
            out._add_term(f, (c[0] * s, c[1] * s, c[2] * s))
        return out

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self * (sp.S.One / sp.sympify(other))

    def __and__(self, other):
        return self.dot(other)

    def __rand__(self, other):
        return self.dot(other)

    def __xor__(self, other):
        return self.cross(other)

    def __or__(self, other):
        return self.outer(other)

    def __pos__(self):
        return self

    # --- products ------------------------------------------------------------------------------
    def dot(self, other):
        """The dot product: a sympy scalar with a vector, a vector with a dyadic (``v . D``)."""
        if isinstance(other, Dyadic):
            return other._left_dot(self)
        other = _operand(other, "a Vector or Dyadic")
        if not self._t or not other._t:
            return sp.S.Zero
        return sym(_rs(_symdyn.vec_dot, self._terms(), other._terms()))

    def _dot_sd(self, other):
        if not self._t or not other._t:
            return ZERO
        return _rs(_symdyn.vec_dot, self._terms(), other._terms())

    def cross(self, other):
        """The cross product with a vector (a vector) or a dyadic (a dyadic, ``v x D``)."""
        if isinstance(other, Dyadic):
            out = Dyadic(0)
            for (fa, fb), m in other._t.items():
                for i in range(3):
                    row = Vector(0)
                    row._t = {fa: _unit(i)}
                    left = self.cross(row)
                    for j in range(3):
                        if not m[3 * i + j].is_zero:
                            out = out + Dyadic._outer(left * m[3 * i + j], _basis(fb, j))
            return out
        other = _operand(other, "a Vector or Dyadic")
        if not self._t or not other._t:
            return Vector(0)
        return _from_terms(_rs(_symdyn.vec_cross, self._terms(), other._terms()))

    def outer(self, other):
        """The outer (dyadic) product."""
        return Dyadic._outer(self, _operand(other, "a Vector"))

    # --- frames --------------------------------------------------------------------------------
    def _components_sd(self, frame):
        if not self._t:
            return (ZERO, ZERO, ZERO)
        return _rs(_symdyn.vec_components, self._terms(), frame._rust())

    def express(self, otherframe, variables=False):
        """The same vector with its measure numbers in ``otherframe``; with ``variables``, the
        coordinate variables of other frames in them are written in ``otherframe``'s too."""
        out = Vector(0)
        out._add_term(otherframe, tuple(self._components_sd(otherframe)))
        if variables:
            from .functions import _in_variables_of

            m = [_in_variables_of(sym(c), otherframe) for c in out._t.get(otherframe, (ZERO, ZERO, ZERO))]
            out = Vector(0)
            out._add_term(otherframe, tuple(sd(x) for x in m))
        return out

    def to_matrix(self, reference_frame):
        """The measure numbers in ``reference_frame`` as a 3x1 sympy Matrix."""
        return sp.Matrix([sym(c) for c in self._components_sd(reference_frame)])

    def dt(self, otherframe):
        """The time derivative in ``otherframe``."""
        if not self._t:
            return Vector(0)
        loose = [f for f in self._t if f is not otherframe and (otherframe in f._w_loose or f in otherframe._w_loose)]
        if not loose:
            return _from_terms(_rs(_symdyn.vec_dt, self._terms(), otherframe._rust()))
        # A frame whose angular velocity in otherframe was set but which is not oriented in it: the
        # measure numbers' derivatives plus w x v.
        out = Vector(0)
        for f, c in self._t.items():
            part = Vector(0)
            part._t = {f: c}
            if f in loose:
                out = out + _from_terms(_rs(_symdyn.vec_dt, part._terms(), f._rust()))
                out = out + (f.ang_vel_in(otherframe) ^ part)
            else:
                out = out + _from_terms(_rs(_symdyn.vec_dt, part._terms(), otherframe._rust()))
        return out

    def diff(self, var, frame, var_in_dcm=True):
        """The partial derivative with respect to ``var`` (a symbol, a function of time or its
        derivative), taken in ``frame``; with respect to time it is the time derivative in ``frame``,
        as in sympy."""
        from .frame import _check_frame

        _check_frame(frame)  # before ``var`` is read: diff(N, u) with the two swapped says so
        if var == _core.BRIDGE.time:
            return self.dt(frame)
        if not var_in_dcm:
            # Differentiate the measure numbers as they are, frames held fixed.
            v = sd(var)
            out = Vector(0)
            for f, c in self._t.items():
                out._add_term(f, tuple(x.diff(v) for x in c))
            return out
        if not self._t:
            return Vector(0)
        return _from_terms(_rs(_symdyn.vec_diff, self._terms(), sd(var), frame._rust()))

    def angle_between(self, vec):
        """The angle between this vector and ``vec``: ``acos(a . b / (|a| |b|))``."""
        return sp.acos(self.dot(vec) / (self.magnitude() * vec.magnitude()))

    def magnitude(self):
        """``sqrt(v . v)``, a sympy scalar."""
        return sp.sqrt(self.dot(self))

    def normalize(self):
        """The unit vector along this one."""
        return self / self.magnitude()

    # --- sympy-style helpers -------------------------------------------------------------------
    @property
    def args(self):
        """``[(Matrix, frame), ...]`` as sympy keeps them."""
        return [(sp.Matrix([sym(x) for x in c]), f) for f, c in self._t.items()]

    def separate(self):
        """``{frame: the part of the vector in that frame}``."""
        out = {}
        for f, c in self._t.items():
            v = Vector(0)
            v._t = {f: c}
            out[f] = v
        return out

    def applyfunc(self, f):
        """``f`` applied to every measure number (a sympy function)."""
        out = Vector(0)
        for fr, c in self._t.items():
            out._add_term(fr, tuple(sd(f(sym(x))) for x in c))
        return out

    def subs(self, *args, **kwargs):
        """sympy's ``subs`` on every measure number."""
        return self.applyfunc(lambda x: x.subs(*args, **kwargs))

    def xreplace(self, rule):
        """sympy's ``xreplace`` on every measure number."""
        return self.applyfunc(lambda x: x.xreplace(rule))

    def simplify(self):
        """sympy's ``simplify`` on every measure number."""
        return self.applyfunc(sp.simplify)

    def evalf(self, n=15, subs=None, **kwargs):
        """sympy's ``evalf`` on every measure number."""
        return self.applyfunc(lambda x: x.evalf(n, subs=subs, **kwargs))

    def free_symbols(self, reference_frame):
        """The free symbols of the measure numbers in ``reference_frame``."""
        return self.to_matrix(reference_frame).free_symbols

    def free_dynamicsymbols(self, reference_frame):
        """The functions of time in the measure numbers in ``reference_frame``."""
        return find_dynamicsymbols(self.to_matrix(reference_frame))

    # --- comparison and printing ---------------------------------------------------------------
    def __eq__(self, other):
        if other == 0 if not isinstance(other, (Vector, Dyadic)) else False:
            other = Vector(0)
        if not isinstance(other, Vector):
            return NotImplemented if not isinstance(other, Dyadic) else False
        if not self._t and not other._t:
            return True
        d = self - other
        if not d._t:
            return True
        frame = next(iter(self._t)) if self._t else next(iter(other._t))
        return all(_is_zero_sd(c) for c in d._components_sd(frame))

    def __ne__(self, other):
        r = self.__eq__(other)
        return r if r is NotImplemented else not r

    def __hash__(self):
        return hash(tuple((id(f), c) for f, c in self._t.items()))

    def to_sympy(self):
        """The same vector as a sympy.physics.vector ``Vector`` on shadow frames named like these (for
        printing with sympy's printers)."""
        out = 0
        for f, c in self._t.items():
            s = f._shadow()
            out = out + sym(c[0]) * s.x + sym(c[1]) * s.y + sym(c[2]) * s.z
        return out if out != 0 else SpVector(0)

    def __str__(self):
        return str(self.to_sympy())

    __repr__ = __str__

    # Printing is sympy's own: each printer is handed the same vector on sympy frames of these names.
    def _latex(self, printer):
        return self.to_sympy()._latex(printer)

    def _pretty(self, printer):
        return self.to_sympy()._pretty(printer)

    def _sympystr(self, printer, *args, **kwargs):
        return self.to_sympy()._sympystr(printer, *args, **kwargs)

    def _repr_latex_(self):
        return "$" + sp.latex(self.to_sympy()) + "$"


def _is_zero(e):
    """Zero as sympy's vector equality decides it (``expand``), or after ``trigsimp`` where symdyn's
    products left a ``sin^2 + cos^2`` that sympy's would not have made."""
    e = sp.expand(e)
    if e == 0 or e.is_zero:  # sympy's Float 0.0 is not == 0 (since 1.13), but is zero
        return True
    e = sp.expand(sp.trigsimp(e))
    return e == 0 or bool(e.is_zero)


def _zero_by_symdyn(c):
    """A symdyn measure number is zero canonically or after symdyn's simplification (``False`` where
    that cannot tell)."""
    if c.is_zero:
        return True
    try:
        return c.simplify().is_zero
    except _symdyn.SymdynError:
        return False


def _is_zero_sd(c):
    """A symdyn measure number is zero: as symdyn decides, or else as sympy does (``_is_zero``)."""
    return _zero_by_symdyn(c) or _is_zero(sym(c))


def _unit(i):
    c = [ZERO, ZERO, ZERO]
    c[i] = sd(1)
    return tuple(c)


def _basis(frame, i):
    v = Vector(0)
    v._t = {frame: _unit(i)}
    return v


def _left_dot_dyadic(self, d):
    return d._left_dot(self)


Vector._left_dot_dyadic = _left_dot_dyadic


class VectorTypeError(TypeError):
    """An operand that is not a vector where one was needed (sympy's name)."""

    def __init__(self, other, want):
        super().__init__(f"{other!r} (a {type(other).__name__}) where a {type(want).__name__} was needed")


def _check_vector(other):
    """``other`` if it is a Vector, else ``TypeError``."""
    if not isinstance(other, Vector):
        raise TypeError(f"a Vector was needed, not {type(other).__name__}")
    return other


# Dyadic and Vector need each other, as in sympy: ``Dyadic`` is set here by the dyadic module, which is
# loaded once Vector exists (whichever of the two is imported first).
Dyadic = None
from . import dyadic as _dyadic  # noqa: E402,F401
