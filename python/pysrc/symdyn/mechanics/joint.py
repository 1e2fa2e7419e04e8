"""Joints as sympy.physics.mechanics has them (``PinJoint``, ``PrismaticJoint``, ``WeldJoint``): each one
orients the child body's frame from the parent's, places the child's joint point at the parent's, sets
the velocities sympy sets, and gives its coordinates, speeds and kinematic differential equations.
They are written on the layer's frames and points, so everything they imply runs in Rust."""

import sympy as sp
from sympy.physics.vector import dynamicsymbols

from .particle import Particle
from .rigidbody import RigidBody
from .._unbuilt import unbuilt_class
from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from ..vector.vector import Vector


class Joint:
    """What every joint shares: the bodies, the joint points and frames, coordinates and speeds."""

    def __init__(self, name, parent, child, coordinates, speeds, parent_point, child_point,
                 parent_interframe, child_interframe, n):
        if not isinstance(name, str):
            raise TypeError("Supply a valid name.")
        for b in (parent, child):
            if not isinstance(b, (RigidBody, Particle)):
                raise TypeError(f"{b!r} is not a RigidBody or Particle")
        self._name = name
        self._parent, self._child = parent, child
        self._coordinates = self._symbols(coordinates, "q", n)
        self._speeds = self._symbols(speeds, "u", n)
        self._parent_point = self._point(parent_point, parent)
        self._child_point = self._point(child_point, child)
        self._parent_interframe = self._frame(parent_interframe, parent, "parent")
        if child_interframe is not None and child_interframe is not getattr(child, "frame", None):
            raise NotImplementedError(f"{type(self).__name__}(child_interframe=...) other than the child's frame")
        self._child_interframe = getattr(child, "frame", None)
        t = dynamicsymbols._t
        kdes = [u - q.diff(t) for q, u in zip(self._coordinates, self._speeds)]
        self._kdes = sp.Matrix(kdes) if kdes else sp.zeros(0, 1)

    def _symbols(self, given, letter, n):
        if n == 0:
            return sp.Matrix()
        if given is None:
            if n == 1:
                return sp.Matrix([dynamicsymbols(f"{letter}_{self._name}")])
            return sp.Matrix(dynamicsymbols(f"{letter}{i}_{self._name}" for i in range(n)))
        given = list(given) if isinstance(given, (list, tuple, sp.MatrixBase)) else [given]
        if len(given) != n:
            raise ValueError(f"{type(self).__name__} needs {n} {'coordinates' if letter == 'q' else 'speeds'}")
        return sp.Matrix(given)

    def _point(self, p, body):
        if p is None:
            return body.masscenter
        if isinstance(p, Point):
            return p
        if isinstance(p, Vector):
            return body.masscenter.locatenew(f"{self._name}_{body.name}_joint", p)
        raise TypeError("A joint point is a Point or a Vector from the body's mass center")

    def _frame(self, f, body, which):
        if f is None:
            if not isinstance(body, RigidBody):
                raise TypeError(f"a {which} Particle needs an interframe")
            return body.frame
        if isinstance(f, ReferenceFrame):
            return f
        raise NotImplementedError(f"{type(self).__name__}({which}_interframe=<{type(f).__name__}>): give a ReferenceFrame")

    def __str__(self):
        return f"{type(self).__name__}: {self._name}  parent: {self._parent}  child: {self._child}"

    __repr__ = __str__

    @property
    def name(self):
        """The joint's name."""
        return self._name

    @property
    def parent(self):
        """The parent body."""
        return self._parent

    @property
    def child(self):
        """The child body."""
        return self._child

    @property
    def coordinates(self):
        """The joint's generalized coordinates."""
        return self._coordinates

    @property
    def speeds(self):
        """The joint's generalized speeds."""
        return self._speeds

    @property
    def kdes(self):
        """``u - q' = 0``, one per coordinate (sympy's sign)."""
        return self._kdes

    @property
    def parent_point(self):
        """The joint's point on the parent."""
        return self._parent_point

    @property
    def child_point(self):
        """The joint's point on the child."""
        return self._child_point

    @property
    def parent_interframe(self):
        """The parent's joint frame."""
        return self._parent_interframe

    @property
    def child_interframe(self):
        """The child's joint frame (its body frame)."""
        return self._child_interframe


def _axis(axis, frame):
    if axis is None:
        return frame.x
    if not isinstance(axis, Vector):
        raise TypeError("the joint axis must be a Vector")
    return axis


class PinJoint(Joint):
    """A revolute joint: the child turns by ``q`` about ``joint_axis`` (default: the parent's
    interframe's ``x``), its joint point at the parent's, with angular velocity ``u joint_axis``."""

    def __init__(self, name, parent, child, coordinates=None, speeds=None, parent_point=None,
                 child_point=None, parent_interframe=None, child_interframe=None, parent_axis=None,
                 child_axis=None, joint_axis=None, parent_joint_pos=None, child_joint_pos=None):
        if parent_axis is not None or child_axis is not None or parent_joint_pos is not None or child_joint_pos is not None:
            raise NotImplementedError("PinJoint's deprecated parent_axis, child_axis, *_joint_pos")
        super().__init__(name, parent, child, coordinates, speeds, parent_point, child_point,
                         parent_interframe, child_interframe, 1)
        if self._child_interframe is None:
            raise TypeError("a PinJoint's child must be a RigidBody")
        self._joint_axis = _axis(joint_axis, self._parent_interframe)
        q, u = self._coordinates[0], self._speeds[0]
        cf, pf = self._child_interframe, self._parent_interframe
        cf.orient_axis(pf, self._joint_axis, q)
        cf.set_ang_vel(pf, self._joint_axis.normalize() * u)
        self._child_point.set_pos(self._parent_point, 0)
        self._parent_point.set_vel(pf, 0)
        self._child_point.set_vel(cf, 0)
        self._child.masscenter.v2pt_theory(self._parent_point, pf, cf)

    @property
    def joint_axis(self):
        """The axis of rotation."""
        return self._joint_axis


class PrismaticJoint(Joint):
    """A sliding joint: the child's joint point at ``q joint_axis`` from the parent's, the child's frame
    aligned with the parent's interframe, velocity ``u joint_axis``."""

    def __init__(self, name, parent, child, coordinates=None, speeds=None, parent_point=None,
                 child_point=None, parent_interframe=None, child_interframe=None, parent_axis=None,
                 child_axis=None, joint_axis=None, parent_joint_pos=None, child_joint_pos=None):
        if parent_axis is not None or child_axis is not None or parent_joint_pos is not None or child_joint_pos is not None:
            raise NotImplementedError("PrismaticJoint's deprecated parent_axis, child_axis, *_joint_pos")
        super().__init__(name, parent, child, coordinates, speeds, parent_point, child_point,
                         parent_interframe, child_interframe, 1)
        self._joint_axis = _axis(joint_axis, self._parent_interframe)
        q, u = self._coordinates[0], self._speeds[0]
        pf, cf = self._parent_interframe, self._child_interframe
        if cf is not None:
            cf.orient_axis(pf, self._joint_axis, 0)
        self._child_point.set_pos(self._parent_point, self._joint_axis * q)
        self._parent_point.set_vel(pf, 0)
        if cf is not None:
            self._child_point.set_vel(cf, 0)
        self._child_point.set_vel(pf, self._joint_axis * u)
        if self._child.masscenter is not self._child_point:
            if cf is None:
                raise TypeError("a Particle child's joint point must be its point")
            self._child.masscenter.v2pt_theory(self._child_point, pf, cf)
        else:
            self._child.masscenter.set_vel(pf, self._joint_axis * u)

    @property
    def joint_axis(self):
        """The axis of translation."""
        return self._joint_axis


class WeldJoint(Joint):
    """A rigid connection: no coordinates; the child's frame aligned with the parent's interframe and
    its joint point at the parent's."""

    def __init__(self, name, parent, child, parent_point=None, child_point=None, parent_interframe=None,
                 child_interframe=None):
        super().__init__(name, parent, child, [], [], parent_point, child_point, parent_interframe,
                         child_interframe, 0)
        pf, cf = self._parent_interframe, self._child_interframe
        if cf is None:
            raise TypeError("a WeldJoint's child must be a RigidBody")
        cf.orient_axis(pf, pf.x, 0)
        self._child_point.set_pos(self._parent_point, 0)
        self._parent_point.set_vel(pf, 0)
        self._child_point.set_vel(cf, 0)
        self._child.masscenter.v2pt_theory(self._parent_point, pf, cf)


_M = "symdyn.mechanics.joint"
CylindricalJoint = unbuilt_class("CylindricalJoint", _M, Joint)
PlanarJoint = unbuilt_class("PlanarJoint", _M, Joint)
SphericalJoint = unbuilt_class("SphericalJoint", _M, Joint)
