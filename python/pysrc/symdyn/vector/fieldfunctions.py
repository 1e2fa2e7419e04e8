"""Field functions of sympy.physics.vector: ``gradient``, ``divergence``, ``curl``, ``is_conservative``,
``is_solenoidal``, ``scalar_potential`` and ``scalar_potential_difference``, in a frame's coordinate
variables (``N[0]``, ``N[1]``, ``N[2]``); fields given in other frames are written in that frame's
variables first (``express(..., variables=True)``)."""

import sympy as sp

from .frame import ReferenceFrame
from .functions import _in_variables_of, express
from .point import Point
from .vector import Vector


def _check_frame(frame):
    if not isinstance(frame, ReferenceFrame):
        raise TypeError(f"a field is taken in a ReferenceFrame, not {type(frame).__name__}")


def _components(field, frame):
    if field == 0:
        return [sp.S.Zero] * 3
    if not isinstance(field, Vector):
        raise TypeError(f"a vector field is a Vector, not {type(field).__name__}")
    return list(express(field, frame, variables=True).to_matrix(frame))


def curl(vect, frame):
    """The curl of the vector field ``vect`` in ``frame``."""
    _check_frame(frame)
    v = _components(vect, frame)
    x = frame.varlist
    out = [sp.diff(v[2], x[1]) - sp.diff(v[1], x[2]), sp.diff(v[0], x[2]) - sp.diff(v[2], x[0]),
           sp.diff(v[1], x[0]) - sp.diff(v[0], x[1])]
    return out[0] * frame.x + out[1] * frame.y + out[2] * frame.z


def divergence(vect, frame):
    """The divergence of the vector field ``vect`` in ``frame``."""
    _check_frame(frame)
    v = _components(vect, frame)
    x = frame.varlist
    return sp.Add(*[sp.diff(v[i], x[i]) for i in range(3)])


def gradient(scalar, frame):
    """The gradient of the scalar field ``scalar`` in ``frame``."""
    _check_frame(frame)
    f = _in_variables_of(scalar, frame)
    x = frame.varlist
    return sp.diff(f, x[0]) * frame.x + sp.diff(f, x[1]) * frame.y + sp.diff(f, x[2]) * frame.z


def _frame_of(field):
    if field == 0:
        return None
    frames = list(field._t)
    return frames[0] if frames else None


def is_conservative(field):
    """Whether the vector field is conservative (its curl is zero)."""
    if field == 0:
        return True
    frame = _frame_of(field)
    return curl(field, frame).simplify() == 0


def is_solenoidal(field):
    """Whether the vector field is solenoidal (its divergence is zero)."""
    if field == 0:
        return True
    frame = _frame_of(field)
    return sp.simplify(divergence(field, frame)) == 0


def scalar_potential(field, frame):
    """The scalar potential ``phi`` of a conservative field (``field = grad phi``) in ``frame``'s
    variables, with ``phi = 0`` at the origin; ``ValueError`` for a field that is not conservative."""
    _check_frame(frame)
    if field == 0:
        return sp.S.Zero
    if not is_conservative(field):
        raise ValueError("Field is not conservative")
    v = _components(field, frame)
    x = frame.varlist
    phi = sp.integrate(v[0], x[0])
    for i in (1, 2):
        rest = sp.simplify(v[i] - sp.diff(phi, x[i]))
        phi = phi + sp.integrate(rest, x[i])
    return phi


def scalar_potential_difference(field, frame, point1, point2, origin):
    """``phi(point2) - phi(point1)`` for the potential of ``field`` (a conservative vector field, or a
    scalar field itself), the points located from ``origin``."""
    _check_frame(frame)
    for p in (point1, point2, origin):
        if not isinstance(p, Point):
            raise TypeError(f"a point is a Point, not {type(p).__name__}")
    if isinstance(field, Vector):
        phi = scalar_potential(field, frame)
    else:
        phi = _in_variables_of(field, frame)

    def at(p):
        r = p.pos_from(origin).express(frame, variables=True).to_matrix(frame)
        return phi.subs({frame.varlist[i]: r[i] for i in range(3)})

    return at(point2) - at(point1)


__all__ = ["curl", "divergence", "gradient", "is_conservative", "is_solenoidal", "scalar_potential",
           "scalar_potential_difference"]
