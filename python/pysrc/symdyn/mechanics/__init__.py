"""sympy.physics.mechanics's API on symdyn: ``import symdyn.mechanics as me`` in place of
``import sympy.physics.mechanics as me``.

Scalars in and out are sympy expressions; frames, vectors, dyadics and points keep their measure
numbers as symdyn expressions (DAGs in Rust) and do every product, change of frame and derivative in
Rust; ``KanesMethod`` and ``LagrangesMethod`` derive the equations of motion with symdyn and return
sympy matrices. ``symdyn.compile(kane_method, parameters)`` turns a ``KanesMethod`` into a compiled
state derivative. What the layer does not support raises ``NotImplementedError`` naming it.

    import sympy as sm
    import symdyn.mechanics as me
    q, u = me.dynamicsymbols("q u")
    m, c, k = sm.symbols("m c k")
    N = me.ReferenceFrame("N")
    P = me.Point("P")
    P.set_vel(N, u * N.x)
    km = me.KanesMethod(N, [q], [u], kd_eqs=[q.diff() - u])
    km.kanes_equations([me.Particle("pa", P, m)], [(P, (-k * q - c * u) * N.x)])
    km.mass_matrix, km.forcing          # Matrix([[m]]), Matrix([[-c*u(t) - k*q(t)]])
"""

from sympy.physics.vector import dynamicsymbols, init_vprinting, vlatex, vpprint, vprint
from sympy.physics.mechanics import find_dynamicsymbols as _sympy_find_dynamicsymbols
from sympy.physics.mechanics import mechanics_printing, msubs

from .bodies import (
    BodyBase,
    Force,
    Inertia,
    Lagrangian,
    Particle,
    RigidBody,
    Torque,
    angular_momentum,
    gravity,
    kinetic_energy,
    linear_momentum,
    potential_energy,
)
from .actuators import ForceActuator, LinearDamper, LinearPathway, LinearSpring, TorqueActuator
from .frame import ReferenceFrame
from .joints import Joint, PinJoint, PrismaticJoint, WeldJoint
from .kane import KanesMethod
from .lagrange import LagrangesMethod
from .point import Point
from .system import System
from .vector import (
    Dyadic,
    Vector,
    cross,
    dot,
    express,
    inertia,
    inertia_of_point_mass,
    outer,
    time_derivative,
)


def _unsupported(name, base=object):
    """A name of sympy's that the layer has not built: importable, and ``NotImplementedError`` naming
    it when used."""

    def __init__(self, *args, **kwargs):
        raise NotImplementedError(f"{name} is not supported by symdyn.mechanics")

    return type(name, (base,), {"__init__": __init__, "__doc__": f"sympy's {name}: not supported here."})


# sympy names the layer has not built (each raises NotImplementedError naming itself when made).
ActuatorBase = _unsupported("ActuatorBase")
Body = _unsupported("Body")
CoulombKineticFriction = _unsupported("CoulombKineticFriction")
CoordinateSym = _unsupported("CoordinateSym")
CylindricalJoint = _unsupported("CylindricalJoint")
DuffingSpring = _unsupported("DuffingSpring")
JointsMethod = _unsupported("JointsMethod")
Linearizer = _unsupported("Linearizer")
ObstacleSetPathway = _unsupported("ObstacleSetPathway")
PathwayBase = _unsupported("PathwayBase")
PlanarJoint = _unsupported("PlanarJoint")
SphericalJoint = _unsupported("SphericalJoint")
SymbolicSystem = _unsupported("SymbolicSystem")
WrappingPathway = _unsupported("WrappingPathway")
WrappingCylinder = _unsupported("WrappingCylinder")
WrappingSphere = _unsupported("WrappingSphere")
WrappingGeometryBase = _unsupported("WrappingGeometryBase")


def find_dynamicsymbols(expression, exclude=None, reference_frame=None):
    """The functions of time in a sympy expression, or in a vector's measure numbers in
    ``reference_frame``."""
    if isinstance(expression, Vector):
        if reference_frame is None:
            raise ValueError("You must provide reference_frame when passing a vector expression, got None.")
        expression = expression.to_matrix(reference_frame)
    return _sympy_find_dynamicsymbols(expression, exclude=exclude)


__all__ = [
    "BodyBase", "Dyadic", "Force", "ForceActuator", "Joint", "LinearDamper", "LinearPathway", "LinearSpring",
    "PinJoint", "PrismaticJoint", "System", "TorqueActuator", "WeldJoint", "Inertia", "KanesMethod", "LagrangesMethod", "Lagrangian", "Particle", "Point",
    "ReferenceFrame", "RigidBody", "Torque", "Vector", "angular_momentum", "cross", "dot",
    "dynamicsymbols", "express", "find_dynamicsymbols", "gravity", "inertia", "inertia_of_point_mass",
    "init_vprinting", "kinetic_energy", "linear_momentum", "mechanics_printing", "msubs", "outer",
    "potential_energy", "time_derivative", "vlatex", "vpprint", "vprint",
]
