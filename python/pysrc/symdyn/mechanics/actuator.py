"""Actuators as sympy.physics.mechanics has them: ``ForceActuator``, ``LinearSpring`` and
``LinearDamper`` along a pathway and ``TorqueActuator`` between two frames; ``to_loads()`` gives the
``Force`` and ``Torque`` loads."""

import sympy as sp

from .._unbuilt import unbuilt_class
from ..vector.frame import ReferenceFrame
from ..vector.vector import Vector
from .loads import Torque


class ActuatorBase:
    """What an actuator is: something whose ``to_loads()`` gives the loads it applies."""

    def to_loads(self):
        """The loads the actuator applies."""
        raise NotImplementedError(f"{type(self).__name__}.to_loads")


class ForceActuator(ActuatorBase):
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


class TorqueActuator(ActuatorBase):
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


_M = "symdyn.mechanics.actuator"
DuffingSpring = unbuilt_class("DuffingSpring", _M, ForceActuator)
CoulombKineticFriction = unbuilt_class("CoulombKineticFriction", _M, ForceActuator)
