"""sympy.physics.vector's API on symdyn: ``import symdyn.vector`` in place of ``import
sympy.physics.vector``, module for module (``frame``, ``vector``, ``dyadic``, ``point``, ``functions``,
``printing``, ``fieldfunctions``).

Scalars in and out are sympy expressions. Frames, vectors, dyadics and points keep their measure numbers
as symdyn expressions (DAGs in Rust) and do every product, change of frame and derivative in Rust.
Printing is sympy's own. What is not built yet raises ``NotImplementedError`` naming it.

    import sympy as sm
    import symdyn.vector as vec
    q = vec.dynamicsymbols("q")
    N = vec.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (q, N.z))
    B.x.express(N)                      # cos(q)*N.x + sin(q)*N.y
    B.ang_vel_in(N)                     # q'*N.z
"""

from .dyadic import Dyadic
from .fieldfunctions import (
    curl,
    divergence,
    gradient,
    is_conservative,
    is_solenoidal,
    scalar_potential,
    scalar_potential_difference,
)
from .frame import CoordinateSym, ReferenceFrame
from .functions import (
    cross,
    dot,
    dynamicsymbols,
    express,
    get_motion_params,
    kinematic_equations,
    outer,
    partial_velocity,
    time_derivative,
)
from .point import Point
from .printing import init_vprinting, vlatex, vpprint, vprint, vsprint, vsstrrepr
from .vector import Vector

__all__ = [
    "CoordinateSym", "ReferenceFrame", "Dyadic", "Vector", "Point", "cross", "dot", "express",
    "time_derivative", "outer", "kinematic_equations", "get_motion_params", "partial_velocity",
    "dynamicsymbols", "vprint", "vsstrrepr", "vsprint", "vpprint", "vlatex", "init_vprinting", "curl",
    "divergence", "gradient", "is_conservative", "is_solenoidal", "scalar_potential",
    "scalar_potential_difference",
]
