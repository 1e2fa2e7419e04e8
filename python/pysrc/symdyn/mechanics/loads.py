"""Loads as sympy.physics.mechanics names them: ``Force`` (a vector at a point), ``Torque`` (a vector on
a frame) and ``gravity``."""

from abc import ABC
from collections import namedtuple

from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from ..vector.vector import Vector


class LoadBase(ABC, namedtuple("LoadBase", ["location", "vector"])):
    """A load: where it acts and its vector (a pair, so that it compares equal to ``(where, vector)``)."""

    def __add__(self, other):
        raise TypeError(f"cannot add {type(self).__name__}s: add their vectors")

    __radd__ = __add__

    def __mul__(self, other):
        raise TypeError(f"cannot multiply a {type(self).__name__}: scale its vector")

    __rmul__ = __mul__


class Force(LoadBase):
    """A force applied at a point (or at a body's mass centre)."""

    def __new__(cls, point, force):
        if isinstance(point, Vector) and isinstance(force, Point):
            point, force = force, point
        masscenter = getattr(point, "masscenter", None)
        if masscenter is not None and not isinstance(point, Point):
            point = masscenter
        if not isinstance(point, Point):
            raise TypeError(f"a Force acts at a Point (or a body's mass centre), not at {type(point).__name__}")
        if not isinstance(force, Vector):
            raise TypeError(f"a Force's vector is a Vector, not {type(force).__name__}")
        return super().__new__(cls, point, force)

    def __repr__(self):
        return f"{type(self).__name__}(point={self.point}, force={self.force})"

    @property
    def point(self):
        """The point the force acts at."""
        return self.location

    @property
    def force(self):
        """The force."""
        return self.vector


class Torque(LoadBase):
    """A torque applied to a frame (or to a rigid body's frame)."""

    def __new__(cls, frame, torque):
        body_frame = getattr(frame, "frame", None)
        if body_frame is not None and not isinstance(frame, ReferenceFrame):
            frame = body_frame
        if not isinstance(frame, ReferenceFrame):
            raise TypeError(f"a Torque acts on a ReferenceFrame (or a rigid body's frame), not {type(frame).__name__}")
        if not isinstance(torque, Vector):
            raise TypeError(f"a Torque's vector is a Vector, not {type(torque).__name__}")
        return super().__new__(cls, frame, torque)

    def __repr__(self):
        return f"{type(self).__name__}(frame={self.frame}, torque={self.torque})"

    @property
    def frame(self):
        """The frame the torque acts on."""
        return self.location

    @property
    def torque(self):
        """The torque."""
        return self.vector


def gravity(acceleration, *bodies):
    """The loads of uniform gravity ``acceleration`` on the bodies' mass centers."""
    out = []
    for b in bodies:
        if not hasattr(b, "masscenter") or not hasattr(b, "mass"):
            raise TypeError(f"gravity acts on bodies, not on {type(b).__name__}")
        out.append(Force(b.masscenter, b.mass * acceleration))
    return out


def _parse_load(load):
    """A load given as a ``Force``, a ``Torque`` or a pair ``(Point, Vector)`` / ``(ReferenceFrame,
    Vector)``, as a ``Force`` or ``Torque``."""
    if isinstance(load, LoadBase):
        return load
    if isinstance(load, tuple):
        if len(load) != 2:
            raise ValueError(f"a load is a pair (where, vector), not {len(load)} items: {load}")
        if isinstance(load[0], Point):
            return Force(load[0], load[1])
        if isinstance(load[0], ReferenceFrame):
            return Torque(load[0], load[1])
        raise ValueError(f"a load acts at a Point or on a ReferenceFrame, not at {load[0]!r}")
    raise TypeError(f"a load is a Force, a Torque or a pair (where, vector), not {type(load).__name__}")
