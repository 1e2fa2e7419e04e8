"""The vector functions sympy.physics.vector names: ``dot``, ``cross``, ``outer``, ``express``,
``time_derivative``, ``kinematic_equations``, ``get_motion_params``, ``partial_velocity`` and
``dynamicsymbols``."""

import sympy as sp
from sympy.utilities.iterables import iterable
from sympy.physics.vector import dynamicsymbols  # noqa: F401  (sympy's: a scalar function of time)

from .. import _core
from .._unbuilt import unbuilt_function
from .dyadic import Dyadic
from .vector import Vector


def dot(vec1, vec2):
    """``vec1 & vec2``."""
    return vec1 & vec2


def cross(vec1, vec2):
    """``vec1 ^ vec2``."""
    return vec1 ^ vec2


def outer(vec1, vec2):
    """``vec1 | vec2``."""
    return vec1 | vec2


def _in_variables_of(expr, frame):
    """A scalar with every other frame's coordinate variables written in ``frame``'s (the frames'
    origins taken as one)."""
    from .frame import CoordinateSym

    expr = sp.sympify(expr)
    frames = {s.frame for s in expr.atoms(CoordinateSym) if s.frame is not frame}
    for f in frames:
        expr = expr.subs(f.variable_map(frame))
    return expr


def express(expr, frame, frame2=None, variables=False):
    """A vector or dyadic expressed in ``frame`` (a dyadic's right side in ``frame2``); a scalar is
    returned as it is, or with ``variables`` with other frames' coordinate variables written in
    ``frame``'s."""
    if isinstance(expr, Vector):
        return expr.express(frame, variables=variables)
    if isinstance(expr, Dyadic):
        if variables:
            raise NotImplementedError("express(dyadic, ..., variables=True)")
        return expr.express(frame, frame2)
    if expr == 0:
        return sp.sympify(expr)
    return _in_variables_of(expr, frame) if variables else sp.sympify(expr)


def time_derivative(expr, frame, order=1):
    """The ``order``-th time derivative of a vector, dyadic or scalar in ``frame`` (``order`` a whole
    number, not negative: anything else is a ``ValueError``)."""
    if order % 1 != 0 or order < 0:
        raise ValueError(f"the order of a time derivative is a whole number, not negative: {order}")
    for _ in range(int(order)):
        if isinstance(expr, (Vector, Dyadic)):
            expr = expr.dt(frame)
        else:
            expr = sp.diff(expr, _core.BRIDGE.time)
    return expr


def partial_velocity(vel_vecs, gen_speeds, frame):
    """The partial velocities of each vector in ``vel_vecs`` with respect to each speed in
    ``gen_speeds`` in ``frame``: a list (one per vector) of lists (one per speed)."""
    from .frame import ReferenceFrame

    if not iterable(vel_vecs):
        raise TypeError("Velocity vectors must be contained in an iterable.")
    if not iterable(gen_speeds):
        raise TypeError("Generalized speeds must be contained in an iterable")
    if not isinstance(frame, ReferenceFrame):
        raise TypeError(f"{frame!r} is not a ReferenceFrame")
    out = []
    for v in vel_vecs:
        if not isinstance(v, Vector):
            raise TypeError("Velocity vectors must be Vectors")
        out.append([v.diff(u, frame, var_in_dcm=False) for u in gen_speeds])
    return out


# Kinematic differential equations relate scalars only (speeds, coordinates, sympy symbols in and
# equations out), which is sympy's own ground: they are sympy's function.
from sympy.physics.vector.functions import kinematic_equations  # noqa: E402,F401

get_motion_params = unbuilt_function("get_motion_params", "symdyn.vector.functions")
