"""Pathways as sympy.physics.mechanics has them: the line along which a force actuator acts.
``LinearPathway`` is a straight line between two points, ``ObstacleSetPathway`` a chain of straight
segments through fixed or moving via-points. ``to_loads(force)`` gives the forces at the attachments
of a force along the pathway (positive: expansile, pushing the ends apart).

The base class is also one of sympy's pathways, so that sympy's own actuators built on a pathway (its
musculotendon models) take symdyn's."""

from abc import abstractmethod

import sympy as sp
from sympy.physics.mechanics.pathway import PathwayBase as _SympyPathwayBase
from sympy.physics.vector import dynamicsymbols

from ..vector.point import Point
from .loads import Force


class PathwayBase(_SympyPathwayBase):
    """What a pathway is: its attachment points, a length, an extension velocity, and the loads of a
    force along it (``to_loads``)."""

    def __init__(self, *attachments):
        self._attachments = self._checked(attachments)

    @staticmethod
    def _checked(attachments):
        for p in attachments:
            if not isinstance(p, Point):
                raise TypeError(f"a pathway's attachment is a Point, not {type(p).__name__}")
        return tuple(attachments)

    @property
    def attachments(self):
        """The attachment points, in order (a tuple)."""
        return self._attachments

    @attachments.setter
    def attachments(self, _):
        raise AttributeError(f"the attachments of a {type(self).__name__} are fixed when it is made")

    @property
    @abstractmethod
    def length(self):
        """The pathway's length."""

    @property
    @abstractmethod
    def extension_velocity(self):
        """The rate of change of the length."""

    @abstractmethod
    def to_loads(self, force):
        """The loads of ``force`` along the pathway (positive: expansile)."""

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(str(p) for p in self.attachments)})"


def _segment_loads(a, b, force):
    """The forces at ``a`` and ``b`` of an expansile ``force`` along the segment from ``a`` to ``b``."""
    r = b.pos_from(a)
    direction = r / r.magnitude()
    return [Force(a, -force * direction), Force(b, force * direction)]


class LinearPathway(PathwayBase):
    """A straight line between two points."""

    def __init__(self, *attachments):
        if len(attachments) != 2:
            raise ValueError(f"a LinearPathway has two attachments, not {len(attachments)}")
        super().__init__(*attachments)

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
        """The equal and opposite forces at the two ends."""
        return _segment_loads(*self.attachments, force)


class ObstacleSetPathway(PathwayBase):
    """Straight segments through three or more points (the ends and the via-points between them)."""

    def __init__(self, *attachments):
        if len(attachments) < 3:
            raise ValueError(f"an ObstacleSetPathway has its two ends and at least one obstacle between them, "
                             f"not {len(attachments)} attachments (two are a LinearPathway)")
        super().__init__(*attachments)

    def _segments(self):
        return zip(self.attachments[:-1], self.attachments[1:])

    @property
    def length(self):
        """The sum of the segments' lengths."""
        return sp.Add(*[b.pos_from(a).magnitude() for a, b in self._segments()])

    @property
    def extension_velocity(self):
        """The rate of change of ``length``."""
        return sp.diff(self.length, dynamicsymbols._t)

    def to_loads(self, force):
        """The forces at the ends of each segment, segment by segment."""
        out = []
        for a, b in self._segments():
            out.extend(_segment_loads(a, b, force))
        return out


class WrappingPathway(PathwayBase):
    """The geodesic between two points over a wrapping surface (a ``WrappingSphere`` or
    ``WrappingCylinder``). A force along it acts at each end along the geodesic's tangent there, and
    the surface takes the reaction at its point."""

    def __init__(self, attachment_1, attachment_2, geometry):
        from .wrapping_geometry import WrappingGeometryBase

        super().__init__(attachment_1, attachment_2)
        if not isinstance(geometry, WrappingGeometryBase):
            raise TypeError(f"a WrappingPathway wraps over a WrappingGeometryBase, not {type(geometry).__name__}")
        self._geometry = geometry

    @property
    def geometry(self):
        """The surface the pathway wraps over."""
        return self._geometry

    @geometry.setter
    def geometry(self, _):
        raise AttributeError("the geometry of a WrappingPathway is fixed when it is made")

    @property
    def length(self):
        """The geodesic's length."""
        return self.geometry.geodesic_length(*self.attachments)

    @property
    def extension_velocity(self):
        """The rate of change of ``length``."""
        return sp.diff(self.length, dynamicsymbols._t)

    def to_loads(self, force):
        """``force`` along the tangent at each end, and the sum's reaction at the surface's point."""
        a, b = self.attachments
        ta, tb = self.geometry.geodesic_end_vectors(a, b)
        fa, fb = force * ta, force * tb
        return [Force(a, fa), Force(b, fb), Force(self.geometry.point, -(fa + fb))]

    def __repr__(self):
        return f"WrappingPathway({self.attachments[0]}, {self.attachments[1]}, geometry={self.geometry!r})"
