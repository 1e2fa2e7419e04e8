"""sympy.physics.mechanics's API on symdyn: ``import symdyn.mechanics as me`` in place of
``import sympy.physics.mechanics as me``, module for module (``kane``, ``lagrange``, ``system``,
``joint``, ``actuator``, ``pathway``, ``loads``, ``particle``, ``rigidbody``, ``body_base``, ``inertia``,
``functions``, ``linearize``, ``wrapping_geometry``, ``models``, ...), with sympy.physics.vector's names
from ``symdyn.vector``.

Scalars in and out are sympy expressions; frames, vectors, dyadics and points keep their measure
numbers as symdyn expressions (DAGs in Rust) and do every product, change of frame and derivative in
Rust; ``KanesMethod`` and ``LagrangesMethod`` derive the equations of motion with symdyn and return
sympy matrices. ``symdyn.compile(kane_method, parameters)`` turns a ``KanesMethod`` into a compiled
state derivative. What the layer has not built yet is importable and raises ``NotImplementedError``
naming it when used.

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

from .. import vector
from ..vector import (
    CoordinateSym,
    Dyadic,
    Point,
    ReferenceFrame,
    Vector,
    cross,
    curl,
    divergence,
    dot,
    dynamicsymbols,
    express,
    get_motion_params,
    gradient,
    init_vprinting,
    is_conservative,
    is_solenoidal,
    kinematic_equations,
    outer,
    partial_velocity,
    scalar_potential,
    scalar_potential_difference,
    time_derivative,
    vlatex,
    vpprint,
    vprint,
    vsprint,
    vsstrrepr,
)
from .actuator import (
    ActuatorBase,
    CoulombKineticFriction,
    DuffingSpring,
    ForceActuator,
    LinearDamper,
    LinearSpring,
    TorqueActuator,
)
from .body import Body
from .body_base import BodyBase
from .functions import (
    Lagrangian,
    angular_momentum,
    find_dynamicsymbols,
    kinetic_energy,
    linear_momentum,
    mechanics_printing,
    mlatex,
    mpprint,
    mprint,
    msprint,
    msubs,
    potential_energy,
)
from .inertia import Inertia, inertia, inertia_of_point_mass
from .joint import CylindricalJoint, Joint, PinJoint, PlanarJoint, PrismaticJoint, SphericalJoint, WeldJoint
from .jointsmethod import JointsMethod
from .kane import KanesMethod
from .lagrange import LagrangesMethod
from .linearize import Linearizer
from .loads import Force, Torque, gravity
from .particle import Particle
from .pathway import LinearPathway, ObstacleSetPathway, PathwayBase, WrappingPathway
from .rigidbody import RigidBody
from .system import SymbolicSystem, System
from .wrapping_geometry import WrappingCylinder, WrappingGeometryBase, WrappingSphere

__all__ = [
    "vector",
    "CoordinateSym", "ReferenceFrame", "Dyadic", "Vector", "Point", "cross", "dot", "express",
    "time_derivative", "outer", "kinematic_equations", "get_motion_params", "partial_velocity",
    "dynamicsymbols", "vprint", "vsstrrepr", "vsprint", "vpprint", "vlatex", "init_vprinting", "curl",
    "divergence", "gradient", "is_conservative", "is_solenoidal", "scalar_potential",
    "scalar_potential_difference",
    "KanesMethod", "RigidBody", "linear_momentum", "angular_momentum", "kinetic_energy",
    "potential_energy", "Lagrangian", "mechanics_printing", "mprint", "msprint", "mpprint", "mlatex",
    "msubs", "find_dynamicsymbols", "inertia", "inertia_of_point_mass", "Inertia", "Force", "Torque",
    "Particle", "LagrangesMethod", "Linearizer", "Body", "SymbolicSystem", "System", "PinJoint",
    "PrismaticJoint", "CylindricalJoint", "PlanarJoint", "SphericalJoint", "WeldJoint", "JointsMethod",
    "WrappingCylinder", "WrappingGeometryBase", "WrappingSphere", "PathwayBase", "LinearPathway",
    "ObstacleSetPathway", "WrappingPathway", "ActuatorBase", "ForceActuator", "LinearDamper",
    "LinearSpring", "TorqueActuator", "DuffingSpring", "CoulombKineticFriction",
]
