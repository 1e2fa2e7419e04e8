"""The functions sympy.physics.mechanics names beside its classes: momenta and energies of bodies,
``Lagrangian``, sympy's own printing (``mprint``, ``mlatex``, ...), ``msubs`` and
``find_dynamicsymbols``."""

import sympy as sp
from sympy.physics.mechanics import find_dynamicsymbols as _sympy_find_dynamicsymbols
from sympy.physics.mechanics import (  # noqa: F401  (scalar printing and substitution: sympy's own)
    mechanics_printing,
    mlatex,
    mpprint,
    mprint,
    msprint,
)
from sympy.physics.mechanics import msubs as _sympy_msubs
from sympy.utilities.exceptions import sympy_deprecation_warning

from .._core import sd, sym
from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from ..vector.dyadic import Dyadic
from ..vector.vector import Vector
from .particle import Particle
from .rigidbody import RigidBody


def _bodies(body):
    for b in body:
        if not isinstance(b, (Particle, RigidBody)):
            raise TypeError("*body must have only Particle or RigidBody")
    return body


def linear_momentum(frame, *body):
    """The total linear momentum of the bodies in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please specify a valid ReferenceFrame")
    out = Vector(0)
    for b in _bodies(body):
        out = out + b.linear_momentum(frame)
    return out


def angular_momentum(point, frame, *body):
    """The total angular momentum of the bodies about ``point`` in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please enter a valid ReferenceFrame")
    if not isinstance(point, Point):
        raise TypeError("Please specify a valid Point")
    out = Vector(0)
    for b in _bodies(body):
        out = out + b.angular_momentum(point, frame)
    return out


def _kinetic_sd(frame, body):
    total = sd(0)
    for b in _bodies(body):
        total = total + b._kinetic_sd(frame)
    return total


def kinetic_energy(frame, *body):
    """The total kinetic energy of the bodies in ``frame`` (a sympy scalar)."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please enter a valid ReferenceFrame")
    return sym(_kinetic_sd(frame, body))


def potential_energy(*body):
    """The total of the potential energies set on the bodies."""
    return sp.Add(*[b.potential_energy for b in _bodies(body)])


def Lagrangian(frame, *body):
    """``T - V`` of the bodies in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please supply a valid ReferenceFrame")
    return sym(_kinetic_sd(frame, body) - sd(potential_energy(*body)))


def find_dynamicsymbols(expression, exclude=None, reference_frame=None):
    """The functions of time in a sympy expression, or in a vector's measure numbers in
    ``reference_frame``."""
    if isinstance(expression, Vector):
        if reference_frame is None:
            raise ValueError("You must provide reference_frame when passing a vector expression, got None.")
        expression = expression.to_matrix(reference_frame)
    return _sympy_find_dynamicsymbols(expression, exclude=exclude)


def center_of_mass(point, *bodies):
    """The position of the bodies' mass centre from ``point``."""
    total = sp.S.Zero
    moment = Vector(0)
    for b in bodies:
        total = total + b.mass
        moment = moment + b.mass * b.masscenter.pos_from(point)
    return moment / total


def _validate_coordinates(coordinates=None, speeds=None, check_duplicates=True, is_dynamicsymbols=True,
                          u_auxiliary=None):
    """Checks coordinates, speeds and auxiliary speeds: each a function of time alone (with
    ``is_dynamicsymbols``; a speed may be 0), and, with ``check_duplicates``, none given twice among
    them. Raises ``ValueError`` naming what is wrong."""
    from sympy.core.function import AppliedUndef
    from sympy.physics.vector import dynamicsymbols as _ds

    groups = [("coordinates", list(coordinates or [])), ("speeds", list(speeds or [])),
              ("auxiliary speeds", list(u_auxiliary or []))]
    if check_duplicates:
        seen = set()
        for what, items in groups:
            for x in items:
                if x in seen:
                    raise ValueError(f"{what}: {x} is given more than once among the coordinates and speeds")
                seen.add(x)
    if is_dynamicsymbols:
        t = _ds._t
        for what, items in groups:
            for x in items:
                if what == "speeds" and x == 0:
                    continue
                if not (isinstance(x, AppliedUndef) and x.args == (t,)):
                    raise ValueError(f"{what}: {x} is not a function of time {t} alone (a dynamicsymbol)")


def _parse_linear_solver(linear_solver):
    """A linear solver ``(A, b) -> x``: a callable as it is, or the name of a sympy matrix method
    (``"LU"`` for ``Matrix.LUsolve``, ...)."""
    if callable(linear_solver):
        return linear_solver
    return lambda A, b: sp.Matrix(A).solve(b, method=linear_solver)


def msubs(expr, *sub_dicts, smart=False, **kwargs):
    """sympy's ``msubs`` (substitution that leaves derivatives alone unless named), reaching into
    symdyn's vectors and dyadics component by component."""
    if isinstance(expr, (Vector, Dyadic)):
        merged = {}
        for d in sub_dicts:
            merged.update(d)
        return expr.applyfunc(lambda x: _sympy_msubs(x, merged, smart=smart, **kwargs))
    return _sympy_msubs(expr, *sub_dicts, smart=smart, **kwargs)


def _moved(name, where):
    sympy_deprecation_warning(
        f"The {name} function has been moved. Import it from \"{where}\".",
        deprecated_since_version="1.13", active_deprecations_target="moved-mechanics-functions", stacklevel=4)


def inertia(frame, ixx, iyy, izz, ixy=0, iyz=0, izx=0):
    """Deprecated here (sympy 1.13): ``symdyn.mechanics.inertia``."""
    from .inertia import inertia as _inertia

    _moved("inertia", "symdyn.mechanics")
    return _inertia(frame, ixx, iyy, izz, ixy, iyz, izx)


def inertia_of_point_mass(mass, pos_vec, frame):
    """Deprecated here (sympy 1.13): ``symdyn.mechanics.inertia_of_point_mass``."""
    from .inertia import inertia_of_point_mass as _inertia_of_point_mass

    _moved("inertia_of_point_mass", "symdyn.mechanics")
    return _inertia_of_point_mass(mass, pos_vec, frame)


def gravity(acceleration, *bodies):
    """Deprecated here (sympy 1.13): ``symdyn.mechanics.loads.gravity``."""
    from .loads import gravity as _gravity

    _moved("gravity", "symdyn.mechanics.loads")
    return _gravity(acceleration, *bodies)
