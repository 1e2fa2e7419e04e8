"""Actuators as sympy.physics.mechanics has them: ``ForceActuator`` and its springs, dampers and
friction along a pathway, and ``TorqueActuator`` between two frames. Each gives its loads with
``to_loads()``. Forces are positive when they push a pathway's ends apart (expansile), as in sympy.

Actuators of sympy's own that act through a symdyn pathway (sympy's musculotendon models) count as
actuators here too: the abstract bases below take them as virtual subclasses.
"""

from abc import ABC, abstractmethod

import sympy as sp
from sympy.physics.mechanics.actuator import ActuatorBase as _SympyActuatorBase
from sympy.physics.mechanics.actuator import ForceActuator as _SympyForceActuator

from ..vector.frame import ReferenceFrame
from ..vector.vector import Vector
from .loads import Torque
from .pathway import PathwayBase


def _scalar(x):
    """A sympy scalar from a number or expression (``SympifyError`` for anything else, strings
    included, as in sympy)."""
    return sp.sympify(x, strict=True)


class ActuatorBase(ABC):
    """What an actuator is: something whose ``to_loads()`` gives the loads it applies."""

    @abstractmethod
    def to_loads(self):
        """The loads the actuator applies (a list of ``Force`` and ``Torque``)."""


class ForceActuator(ActuatorBase):
    """A force ``force`` along ``pathway`` (positive: expansile)."""

    def __init__(self, force, pathway):
        self._force = _scalar(force)
        self._pathway = _checked_pathway(pathway)

    @property
    def force(self):
        """The force along the pathway."""
        return self._force

    @property
    def pathway(self):
        """The pathway the force acts along."""
        return self._pathway

    def to_loads(self):
        """The equal and opposite forces at the pathway's ends."""
        return self.pathway.to_loads(self.force)

    def __repr__(self):
        return f"{type(self).__name__}({self.force}, {self.pathway})"


class LinearSpring(ForceActuator):
    """A spring of ``stiffness`` along ``pathway``: force ``-k (length - equilibrium_length)``."""

    def __init__(self, stiffness, pathway, equilibrium_length=sp.S.Zero):
        self._stiffness = _scalar(stiffness)
        self._pathway = _checked_pathway(pathway)
        self._equilibrium_length = _scalar(equilibrium_length)

    stiffness = property(lambda self: self._stiffness, doc="The spring's stiffness.")
    equilibrium_length = property(lambda self: self._equilibrium_length, doc="The length at which it is slack.")

    @property
    def force(self):
        """``-k (length - equilibrium_length)``."""
        return -self.stiffness * (self.pathway.length - self.equilibrium_length)

    def __repr__(self):
        tail = f", equilibrium_length={self.equilibrium_length}" if self.equilibrium_length != 0 else ""
        return f"LinearSpring({self.stiffness}, {self.pathway}{tail})"


class LinearDamper(ForceActuator):
    """A damper of coefficient ``damping`` along ``pathway``: force ``-c d(length)/dt``."""

    def __init__(self, damping, pathway):
        self._damping = _scalar(damping)
        self._pathway = _checked_pathway(pathway)

    damping = property(lambda self: self._damping, doc="The damping coefficient.")

    @property
    def force(self):
        """``-c d(length)/dt``."""
        return -self.damping * self.pathway.extension_velocity

    def __repr__(self):
        return f"LinearDamper({self.damping}, {self.pathway})"


class DuffingSpring(ForceActuator):
    """A spring with a cubic term: force ``-beta x - alpha x**3`` with ``x = length -
    equilibrium_length``."""

    def __init__(self, linear_stiffness, nonlinear_stiffness, pathway, equilibrium_length=sp.S.Zero):
        self._linear_stiffness = _scalar(linear_stiffness)
        self._nonlinear_stiffness = _scalar(nonlinear_stiffness)
        self._pathway = _checked_pathway(pathway)
        self._equilibrium_length = _scalar(equilibrium_length)

    linear_stiffness = property(lambda self: self._linear_stiffness, doc="The linear stiffness (beta).")
    nonlinear_stiffness = property(lambda self: self._nonlinear_stiffness, doc="The cubic stiffness (alpha).")
    equilibrium_length = property(lambda self: self._equilibrium_length, doc="The length at which it is slack.")

    @property
    def force(self):
        """``-beta x - alpha x**3``."""
        x = self.pathway.length - self.equilibrium_length
        return -self.linear_stiffness * x - self.nonlinear_stiffness * x**3

    def __repr__(self):
        return (f"DuffingSpring({self.linear_stiffness}, {self.nonlinear_stiffness}, {self.pathway}, "
                f"equilibrium_length={self.equilibrium_length})")


class CoulombKineticFriction(ForceActuator):
    """Kinetic friction along a pathway: ``-(mu_k f_n + (mu_s - mu_k) f_n exp(-(v/v_s)**2)) sign(v) -
    sigma v`` with ``v`` the pathway's extension velocity, ``f_n`` the normal force; the Stribeck term
    needs ``v_s`` and ``mu_s``, the viscous term ``sigma``."""

    def __init__(self, mu_k, f_n, pathway, *, v_s=None, sigma=None, mu_s=None):
        self._mu_k = _scalar(mu_k)
        self._f_n = _scalar(f_n)
        self._pathway = _checked_pathway(pathway)
        self._sigma = _scalar(sigma) if sigma is not None else None
        self._v_s = _scalar(v_s) if v_s is not None else None
        self._mu_s = _scalar(mu_s) if mu_s is not None else self._mu_k

    mu_k = property(lambda self: self._mu_k, doc="The kinetic friction coefficient.")
    mu_s = property(lambda self: self._mu_s, doc="The static friction coefficient.")
    f_n = property(lambda self: self._f_n, doc="The normal force.")
    sigma = property(lambda self: self._sigma, doc="The viscous friction coefficient (or None).")
    v_s = property(lambda self: self._v_s, doc="The Stribeck velocity (or None).")

    @property
    def force(self):
        """The friction force along the pathway."""
        v = self.pathway.extension_velocity
        magnitude = self.mu_k * self.f_n
        if self.v_s is not None:
            magnitude = magnitude + (self.mu_s - self.mu_k) * self.f_n * sp.exp(-(v / self.v_s) ** 2)
        out = -magnitude * sp.sign(v)
        if self.sigma is not None:
            out = out - self.sigma * v
        return out

    def __repr__(self):
        return (f"CoulombKineticFriction({self.mu_k}, {self.f_n}, {self.pathway}, v_s={self.v_s}, "
                f"sigma={self.sigma}, mu_s={self.mu_s})")


class TorqueActuator(ActuatorBase):
    """A torque ``torque * axis`` on ``target_frame`` and, if given, its reaction on
    ``reaction_frame`` (either may be a rigid body, meaning its frame)."""

    def __init__(self, torque, axis, target_frame, reaction_frame=None):
        self._torque = _scalar(torque)
        if not isinstance(axis, Vector):
            raise TypeError(f"the axis of a TorqueActuator is a Vector, not {type(axis).__name__}")
        self._axis = axis
        self._target_frame = _frame_of(target_frame, "target")
        self._reaction_frame = _frame_of(reaction_frame, "reaction") if reaction_frame is not None else None

    torque = property(lambda self: self._torque, doc="The torque's magnitude along the axis.")
    axis = property(lambda self: self._axis, doc="The axis the torque acts about.")
    target_frame = property(lambda self: self._target_frame, doc="The frame the torque acts on.")
    reaction_frame = property(lambda self: self._reaction_frame, doc="The frame the reaction acts on (or None).")

    @classmethod
    def at_pin_joint(cls, torque, pin_joint):
        """The torque about a pin joint's axis on its child, with the reaction on its parent."""
        from .joint import PinJoint

        if not isinstance(pin_joint, PinJoint):
            raise TypeError(f"TorqueActuator.at_pin_joint takes a PinJoint, not {type(pin_joint).__name__}")
        return cls(torque, pin_joint.joint_axis, pin_joint.child_interframe, pin_joint.parent_interframe)

    def to_loads(self):
        """The torque on the target frame, and its reaction."""
        loads = [Torque(self.target_frame, self.torque * self.axis)]
        if self.reaction_frame is not None:
            loads.append(Torque(self.reaction_frame, -self.torque * self.axis))
        return loads

    def __repr__(self):
        tail = f", reaction_frame={self.reaction_frame}" if self.reaction_frame is not None else ""
        return f"TorqueActuator({self.torque}, axis={self.axis}, target_frame={self.target_frame}{tail})"


def _checked_pathway(pathway):
    if not isinstance(pathway, PathwayBase):
        raise TypeError(f"a force actuator acts along a pathway, not {type(pathway).__name__}")
    return pathway


def _frame_of(x, which):
    if isinstance(x, ReferenceFrame):
        return x
    f = getattr(x, "frame", None)
    if isinstance(f, ReferenceFrame):
        return f
    raise TypeError(f"the {which} of a TorqueActuator is a ReferenceFrame or a RigidBody, not {type(x).__name__}")


# sympy's own actuators that act through symdyn pathways (its musculotendon models) are actuators here.
ActuatorBase.register(_SympyActuatorBase)
ForceActuator.register(_SympyForceActuator)
