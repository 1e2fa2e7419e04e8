"""Surfaces a pathway wraps over (sympy's ``WrappingSphere`` and ``WrappingCylinder``): whether a point
lies on the surface, the geodesic between two points on it, and the geodesic's tangent directions at
its ends, on symdyn's points and vectors.

A cylinder's geodesic winds about its axis by the right-hand rule, from the first point to the second
(so swapping the points, or reversing the axis, takes the other way round); its length is
``sqrt(axial**2 + (radius * angle)**2)`` with the angle in ``[0, 2 pi)``.
"""

from abc import ABC, abstractmethod

import sympy as sp

from ..vector.point import Point
from ..vector.vector import Vector


def _zero(e):
    """``e`` (a sympy scalar) is zero, as sympy's simplification can tell."""
    e = sp.sympify(e)
    if e == 0:
        return True
    if e.is_number:
        return abs(complex(e.evalf())) < 1e-12
    return sp.simplify(e) == 0


def _angle(s, c):
    """The angle with sine ``s`` and cosine ``c`` (scalars of a unit circle), in ``[0, 2 pi)``: exact
    where sympy can tell; ``sin(phi), cos(phi)`` give ``phi`` itself."""
    s, c = sp.simplify(s), sp.simplify(c)
    if isinstance(s, sp.sin) and isinstance(c, sp.cos) and s.args == c.args:
        return s.args[0]
    a = sp.atan2(s, c)
    if a.is_number:
        a = sp.nsimplify(a) if a.is_Float else a
        if a.is_negative:
            a = a + 2 * sp.pi
        return a
    return sp.Mod(a, 2 * sp.pi)


class WrappingGeometryBase(ABC):
    """A surface a pathway can wrap over."""

    @property
    @abstractmethod
    def point(self):
        """The point the surface is defined about."""

    @abstractmethod
    def point_on_surface(self, point):
        """Whether ``point`` lies on the surface."""

    @abstractmethod
    def geodesic_length(self, point_1, point_2):
        """The length of the geodesic on the surface from ``point_1`` to ``point_2``."""

    @abstractmethod
    def geodesic_end_vectors(self, point_1, point_2):
        """The unit tangents of the geodesic at its ends, each pointing along it toward the other end."""

    def _check_on(self, *points):
        for p in points:
            if not self.point_on_surface(p):
                raise ValueError(f"point {p} does not lie on the surface of {self} "
                                 f"({p.pos_from(self.point).magnitude()} from its point {self.point})")


class WrappingSphere(WrappingGeometryBase):
    """A sphere of ``radius`` about ``point``."""

    def __init__(self, radius, point):
        if not isinstance(point, Point):
            raise TypeError(f"a sphere's centre is a Point, not {type(point).__name__}")
        self._radius = sp.sympify(radius)
        self._point = point

    radius = property(lambda self: self._radius, doc="The sphere's radius.")
    point = property(lambda self: self._point, doc="The sphere's centre.")

    def point_on_surface(self, point):
        """``|point - centre| = radius``."""
        r = point.pos_from(self.point)
        return _zero(r.dot(r) - self.radius**2)

    def geodesic_length(self, point_1, point_2):
        """``radius * acos(a . b / radius**2)`` for the two points' positions ``a``, ``b``."""
        self._check_on(point_1, point_2)
        a, b = point_1.pos_from(self.point), point_2.pos_from(self.point)
        c = a.dot(b) / self.radius**2
        if _zero(c - 1):
            return sp.S.Zero
        return self.radius * sp.acos(sp.simplify(c))

    def geodesic_end_vectors(self, point_1, point_2):
        """The great circle's unit tangents at the ends (none for coincident or opposite points)."""
        a, b = point_1.pos_from(self.point), point_2.pos_from(self.point)
        c = a.dot(b) / self.radius**2
        if _zero(c - 1):
            raise ValueError(f"no geodesic between the coincident points {point_1} and {point_2}")
        if _zero(c + 1):
            raise ValueError(f"no unique geodesic between the diametrically opposite points {point_1} and {point_2}")
        return (b - c * a).normalize(), (a - c * b).normalize()

    def __repr__(self):
        return f"{type(self).__name__}(radius={self.radius}, point={self.point})"


class WrappingCylinder(WrappingGeometryBase):
    """A circular cylinder of ``radius`` about the line through ``point`` along ``axis``."""

    def __init__(self, radius, point, axis):
        if not isinstance(point, Point):
            raise TypeError(f"a cylinder's point is a Point, not {type(point).__name__}")
        if not isinstance(axis, Vector):
            raise TypeError(f"a cylinder's axis is a Vector, not {type(axis).__name__}")
        self._radius = sp.sympify(radius)
        self._point = point
        self._axis = axis

    radius = property(lambda self: self._radius, doc="The cylinder's radius.")
    point = property(lambda self: self._point, doc="A point on its axis.")
    axis = property(lambda self: self._axis, doc="Its axis (the direction geodesics wind about).")

    def _split(self, point):
        """The position of ``point`` split along the axis (a scalar) and across it (a vector)."""
        n = self.axis.normalize()
        r = point.pos_from(self.point)
        along = r.dot(n)
        return along, r - along * n, n

    def point_on_surface(self, point):
        """The distance from the axis is the radius."""
        _, across, _ = self._split(point)
        return _zero(across.dot(across) - self.radius**2)

    def _central_angle(self, point_1, point_2):
        _, a, n = self._split(point_1)
        _, b, _ = self._split(point_2)
        r2 = self.radius**2
        return _angle(a.cross(b).dot(n) / r2, a.dot(b) / r2)

    def geodesic_length(self, point_1, point_2):
        """``sqrt(axial**2 + (radius * angle)**2)``, the angle about the axis from the first point to the
        second in ``[0, 2 pi)``."""
        self._check_on(point_1, point_2)
        z1, _, _ = self._split(point_1)
        z2, _, _ = self._split(point_2)
        arc = self.radius * self._central_angle(point_1, point_2)
        return sp.sqrt((z2 - z1) ** 2 + arc**2)

    def geodesic_end_vectors(self, point_1, point_2):
        """The helix's unit tangents at its ends, each pointing along it toward the other end."""
        z1, a, n = self._split(point_1)
        z2, b, _ = self._split(point_2)
        if (a - b).magnitude() == 0 and _zero(z2 - z1):
            raise ValueError(f"no geodesic between the coincident points {point_1} and {point_2}")
        angle = self._central_angle(point_1, point_2)
        arc = self.radius * angle
        dz = z2 - z1
        if _zero(arc):
            return (dz * n).normalize(), (-dz * n).normalize()
        # Along the helix: around (n x a direction at the start, n x b at the end) and along the axis.
        t1 = n.cross(a).normalize() * arc + dz * n
        t2 = -(n.cross(b).normalize() * arc + dz * n)
        return t1.normalize(), t2.normalize()

    def __repr__(self):
        return f"{type(self).__name__}(radius={self.radius}, point={self.point}, axis={self.axis})"
