"""Pathways as sympy.physics.mechanics has them: ``LinearPathway``, a straight line between two points
whose ``to_loads(force)`` gives the equal and opposite forces a tension or compression along it applies."""

import sympy as sp
from sympy.physics.vector import dynamicsymbols

from .._unbuilt import unbuilt_class
from ..vector.point import Point
from .loads import Force


class PathwayBase:
    """What a pathway is: attachment points, a length, an extension velocity and the loads a force along
    it applies (``to_loads``)."""

    def __init__(self, *attachments):
        if len(attachments) < 2:
            raise ValueError(f"A pathway needs at least two attachments, not {len(attachments)}")
        for p in attachments:
            if not isinstance(p, Point):
                raise TypeError(f"a pathway's attachment is a Point, not {p!r}")
        self.attachments = tuple(attachments)

    @property
    def length(self):
        """The pathway's length."""
        raise NotImplementedError(f"{type(self).__name__}.length")

    @property
    def extension_velocity(self):
        """The rate of change of the length."""
        raise NotImplementedError(f"{type(self).__name__}.extension_velocity")

    def to_loads(self, force):
        """The loads of ``force`` along the pathway (positive: expansile)."""
        raise NotImplementedError(f"{type(self).__name__}.to_loads")


class LinearPathway(PathwayBase):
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


_M = "symdyn.mechanics.pathway"
ObstacleSetPathway = unbuilt_class("ObstacleSetPathway", _M, PathwayBase)
WrappingPathway = unbuilt_class("WrappingPathway", _M, PathwayBase)
