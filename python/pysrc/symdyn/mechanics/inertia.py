"""Inertia as sympy.physics.mechanics names it: ``inertia`` (a dyadic from measure numbers),
``inertia_of_point_mass`` and ``Inertia`` (a dyadic and the point it is about)."""

from collections import namedtuple

from ..vector.dyadic import Dyadic
from ..vector.frame import ReferenceFrame
from ..vector.point import Point


def inertia(frame, ixx, iyy, izz, ixy=0, iyz=0, izx=0):
    """The inertia dyadic with these measure numbers in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("need a ReferenceFrame to define inertia")
    m = (ixx, ixy, izx, ixy, iyy, iyz, izx, iyz, izz)
    return Dyadic({(frame, frame): m})


def inertia_of_point_mass(mass, pos_vec, frame):
    """The inertia dyadic of a point mass at ``pos_vec``: ``m ((r . r) U - r | r)``."""
    r2 = pos_vec.dot(pos_vec)
    unit = inertia(frame, 1, 1, 1)
    return (unit * r2 - pos_vec.outer(pos_vec)) * mass


class Inertia(namedtuple("Inertia", ["dyadic", "point"])):
    """An inertia dyadic and the point it is about."""

    def __new__(cls, dyadic, point):
        if isinstance(dyadic, Point) and isinstance(point, Dyadic):
            dyadic, point = point, dyadic
        if not isinstance(point, Point):
            raise TypeError("Reference point should be of type Point")
        if not isinstance(dyadic, Dyadic):
            raise TypeError("Inertia value should be expressed as a Dyadic")
        return super().__new__(cls, dyadic, point)

    def __add__(self, other):
        # A pair of a dyadic and a point does not add or scale as the tuple it is.
        raise TypeError(f"unsupported operand type(s) for +: '{type(self).__name__}' and '{type(other).__name__}'")

    def __mul__(self, other):
        raise TypeError(f"unsupported operand type(s) for *: '{type(self).__name__}' and '{type(other).__name__}'")

    __radd__ = __add__
    __rmul__ = __mul__

    @classmethod
    def from_inertia_scalars(cls, point, frame, ixx, iyy, izz, ixy=0, iyz=0, izx=0):
        """An ``Inertia`` from its measure numbers in ``frame`` about ``point``."""
        return cls(inertia(frame, ixx, iyy, izz, ixy, iyz, izx), point)
