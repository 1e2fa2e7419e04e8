"""Pathways and actuators as sympy.physics.mechanics has them: ``LinearPathway`` (a straight line
between two points), ``ForceActuator``, ``LinearSpring``, ``LinearDamper`` along a pathway and
``TorqueActuator`` between two frames; ``to_loads()`` gives the ``Force`` and ``Torque`` loads."""

import sympy as sp
from sympy.physics.vector import dynamicsymbols

from .bodies import Force, Torque
from .frame import ReferenceFrame
from .point import Point
from .vector import Vector


class LinearPathway:
    """A straight line between two points; a positive force along it pushes them apart (sympy's
    expansile convention)."""

    def __init__(self, *attachments):
        if len(attachments) != 2:
            raise ValueError("A LinearPathway has exactly two attachments")
        for p in attachments:
            if not isinstance(p, Point):
                raise TypeError(f"a pathway's attachment is a Point, not {p!r}")
        self.attachments = tuple(attachments)

    @property
    def length(self):
        """The distance between the two points."""
        a, b = self.attachments
        return b.pos_from(a).magnitude()

    @property
    def extension_velocity(self):
        """The rate of change of ``length``."""
        return sp.diff(self.length, dynamicsymbols._t)

    def to_loads(self, force):
        """The loads of an expansile ``force`` along the pathway."""
        a, b = self.attachments
        r = b.pos_from(a)
        direction = r / r.magnitude()
        return [Force(a, -direction * force), Force(b, direction * force)]

    def __repr__(self):
        return f"LinearPathway({', '.join(str(p) for p in self.attachments)})"


class ForceActuator:
    """A force along a pathway (positive: expansile)."""

    def __init__(self, force, pathway):
        self.force = sp.sympify(force)
        self.pathway = pathway

    def to_loads(self):
        """The loads it applies."""
        return self.pathway.to_loads(self.force)


class LinearSpring(ForceActuator):
    """A spring of ``stiffness`` along a pathway: force ``-k (length - equilibrium_length)``."""

    def __init__(self, stiffness, pathway, equilibrium_length=sp.S.Zero):
        self.stiffness = sp.sympify(stiffness)
        self.equilibrium_length = sp.sympify(equilibrium_length)
        self.pathway = pathway

    @property
    def force(self):
        """``-k (length - equilibrium_length)``."""
        return -self.stiffness * (self.pathway.length - self.equilibrium_length)

    @force.setter
    def force(self, _):
        raise AttributeError("a LinearSpring's force follows from its stiffness")


class LinearDamper(ForceActuator):
    """A damper of coefficient ``damping`` along a pathway: force ``-c d(length)/dt``."""

    def __init__(self, damping, pathway):
        self.damping = sp.sympify(damping)
        self.pathway = pathway

    @property
    def force(self):
        """``-c d(length)/dt``."""
        return -self.damping * self.pathway.extension_velocity

    @force.setter
    def force(self, _):
        raise AttributeError("a LinearDamper's force follows from its damping")


class TorqueActuator:
    """A torque ``torque axis`` on ``target_frame`` and its reaction on ``reaction_frame``."""

    def __init__(self, torque, axis, target_frame, reaction_frame=None):
        if not isinstance(axis, Vector):
            raise TypeError("the axis must be a Vector")
        self.torque = sp.sympify(torque)
        self.axis = axis
        self.target_frame = _frame_of(target_frame)
        self.reaction_frame = _frame_of(reaction_frame) if reaction_frame is not None else None

    def to_loads(self):
        """The loads it applies."""
        loads = [Torque(self.target_frame, self.axis * self.torque)]
        if self.reaction_frame is not None:
            loads.append(Torque(self.reaction_frame, -(self.axis * self.torque)))
        return loads


def _frame_of(x):
    if isinstance(x, ReferenceFrame):
        return x
    f = getattr(x, "frame", None)
    if isinstance(f, ReferenceFrame):
        return f
    raise TypeError(f"{x!r} is not a ReferenceFrame or a RigidBody")
