"""``Particle``, ``RigidBody``, their momenta and energies, and the loads sympy names ``Force`` and
``Torque``."""

from collections import namedtuple

import sympy as sp

from ._core import sd, sym
from .frame import ReferenceFrame
from .point import Point
from .vector import Dyadic, Vector, inertia_of_point_mass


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

    @classmethod
    def from_inertia_scalars(cls, point, frame, ixx, iyy, izz, ixy=0, iyz=0, izx=0):
        """An ``Inertia`` from its measure numbers in ``frame`` about ``point``."""
        from .vector import inertia

        return cls(inertia(frame, ixx, iyy, izz, ixy, iyz, izx), point)


class Force(namedtuple("Force", ["point", "force"])):
    """A force applied at a point."""

    def __new__(cls, point, force):
        if isinstance(point, Vector) and isinstance(force, Point):
            point, force = force, point
        return super().__new__(cls, point, force)

    @property
    def location(self):
        """The point the force acts at."""
        return self.point

    @property
    def vector(self):
        """The force."""
        return self.force


class Torque(namedtuple("Torque", ["frame", "torque"])):
    """A torque applied to a frame."""

    @property
    def location(self):
        """The frame the torque acts on."""
        return self.frame

    @property
    def vector(self):
        """The torque."""
        return self.torque


class BodyBase:
    def __init__(self, name, masscenter, mass):
        if not isinstance(name, str):
            raise TypeError("Supply a valid name.")
        self.name = name
        self.masscenter = masscenter if masscenter is not None else Point(f"{name}_masscenter")
        self.mass = mass if mass is not None else sp.Symbol(f"{name}_mass")
        self.potential_energy = sp.S.Zero

    @property
    def mass(self):
        """The mass (a sympy scalar)."""
        return self._mass

    @mass.setter
    def mass(self, value):
        self._mass = sp.sympify(value)

    @property
    def masscenter(self):
        """The mass center."""
        return self._masscenter

    @masscenter.setter
    def masscenter(self, p):
        if not isinstance(p, Point):
            raise TypeError("The body's center of mass must be a Point object.")
        self._masscenter = p

    @property
    def potential_energy(self):
        """The potential energy the user gave (for ``Lagrangian``)."""
        return self._pe

    @potential_energy.setter
    def potential_energy(self, value):
        self._pe = sp.sympify(value)

    def __str__(self):
        return self.name

    def set_potential_energy(self, scalar):
        """Deprecated in sympy: set ``potential_energy``."""
        from sympy.utilities.exceptions import sympy_deprecation_warning

        sympy_deprecation_warning(
            "The sympy.physics.mechanics.Particle.set_potential_energy() method is deprecated. "
            "Instead use P.potential_energy = scalar",
            deprecated_since_version="1.5",
            active_deprecations_target="deprecated-set-potential-energy",
        )
        self.potential_energy = scalar


class Particle(BodyBase):
    """A point mass (sympy's ``Particle``)."""

    def __init__(self, name, point=None, mass=None):
        super().__init__(name, point, mass)

    @property
    def point(self):
        """The particle's point."""
        return self.masscenter

    @point.setter
    def point(self, p):
        self.masscenter = p

    def __repr__(self):
        return f"Particle({self.name!r}, masscenter={self.masscenter}, mass={self.mass})"

    def linear_momentum(self, frame):
        """``m v``."""
        return self.point.vel(frame) * self.mass

    def angular_momentum(self, point, frame):
        """``r x m v`` about ``point``."""
        return self.point.pos_from(point) ^ (self.point.vel(frame) * self.mass)

    def kinetic_energy(self, frame):
        """``m v . v / 2`` (a sympy scalar)."""
        return sym(self._kinetic_sd(frame))

    def _kinetic_sd(self, frame):
        v = self.point.vel(frame)
        return v._dot_sd(v) * sd(self.mass) / 2

    def parallel_axis(self, point, frame):
        """The particle's inertia dyadic about ``point``."""
        return inertia_of_point_mass(self.mass, self.point.pos_from(point), frame)


class RigidBody(BodyBase):
    """A rigid body (sympy's ``RigidBody``): a frame, a mass center, a mass and an inertia."""

    def __init__(self, name, masscenter=None, frame=None, mass=None, inertia=None):
        super().__init__(name, masscenter, mass)
        self.frame = frame if frame is not None else ReferenceFrame(f"{name}_frame")
        if inertia is None:
            from .vector import inertia as make

            s = sp.symbols(f"{name}_ixx {name}_iyy {name}_izz {name}_ixy {name}_iyz {name}_izx")
            inertia = (make(self.frame, *s), self.masscenter)
        self.inertia = inertia

    @property
    def frame(self):
        """The body's frame."""
        return self._frame

    @frame.setter
    def frame(self, f):
        if not isinstance(f, ReferenceFrame):
            raise TypeError("RigidBody frame must be a ReferenceFrame object.")
        self._frame = f

    @property
    def inertia(self):
        """The inertia given, as ``Inertia(dyadic, point)``."""
        return self._inertia

    @inertia.setter
    def inertia(self, value):
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            raise TypeError("The inertia is (Dyadic, Point)")
        value = Inertia(value[0], value[1])
        self._inertia = value
        if value.point is self.masscenter:
            self._central = value.dyadic
        else:
            r = value.point.pos_from(self.masscenter)
            self._central = value.dyadic - inertia_of_point_mass(self.mass, r, self.frame)

    @property
    def central_inertia(self):
        """The inertia dyadic about the mass center."""
        return self._central

    @central_inertia.setter
    def central_inertia(self, d):
        if not isinstance(d, Dyadic):
            raise TypeError("RigidBody inertia must be a Dyadic object.")
        self.inertia = (d, self.masscenter)

    @property
    def x(self):
        """The body frame's x."""
        return self.frame.x

    @property
    def y(self):
        """The body frame's y."""
        return self.frame.y

    @property
    def z(self):
        """The body frame's z."""
        return self.frame.z

    def __repr__(self):
        return (f"RigidBody({self.name!r}, masscenter={self.masscenter}, frame={self.frame}, "
                f"mass={self.mass}, inertia={self.inertia})")

    def linear_momentum(self, frame):
        """``m v`` of the mass center."""
        return self.masscenter.vel(frame) * self.mass

    def angular_momentum(self, point, frame):
        """``I . w + r x m v`` about ``point``."""
        w = self.frame.ang_vel_in(frame)
        r = self.masscenter.pos_from(point)
        return (self.central_inertia & w) + (r ^ (self.masscenter.vel(frame) * self.mass))

    def _kinetic_sd(self, frame):
        v = self.masscenter.vel(frame)
        w = self.frame.ang_vel_in(frame)
        return (v._dot_sd(v) * sd(self.mass) + w._dot_sd(self.central_inertia & w)) / 2

    def kinetic_energy(self, frame):
        """``(m v . v + w . I . w) / 2`` (a sympy scalar)."""
        return sym(self._kinetic_sd(frame))

    def parallel_axis(self, point, frame=None):
        """The inertia dyadic about ``point``."""
        frame = frame or self.frame
        return self.central_inertia + inertia_of_point_mass(self.mass, self.masscenter.pos_from(point), frame)


def _bodies(body):
    for b in body:
        if not isinstance(b, (Particle, RigidBody)):
            raise TypeError("*body must have only Particle or RigidBody")
    return body


def linear_momentum(frame, *body):
    """The total linear momentum of the bodies in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please specify a valid ReferenceFrame")
    out = Vector(0)
    for b in _bodies(body):
        out = out + b.linear_momentum(frame)
    return out


def angular_momentum(point, frame, *body):
    """The total angular momentum of the bodies about ``point`` in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please enter a valid ReferenceFrame")
    if not isinstance(point, Point):
        raise TypeError("Please specify a valid Point")
    out = Vector(0)
    for b in _bodies(body):
        out = out + b.angular_momentum(point, frame)
    return out


def _kinetic_sd(frame, body):
    total = sd(0)
    for b in _bodies(body):
        total = total + b._kinetic_sd(frame)
    return total


def kinetic_energy(frame, *body):
    """The total kinetic energy of the bodies in ``frame`` (a sympy scalar)."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please enter a valid ReferenceFrame")
    return sym(_kinetic_sd(frame, body))


def potential_energy(*body):
    """The total of the potential energies set on the bodies."""
    return sp.Add(*[b.potential_energy for b in _bodies(body)])


def Lagrangian(frame, *body):
    """``T - V`` of the bodies in ``frame``."""
    if not isinstance(frame, ReferenceFrame):
        raise TypeError("Please supply a valid ReferenceFrame")
    return sym(_kinetic_sd(frame, body) - sd(potential_energy(*body)))


def gravity(acceleration, *bodies):
    """The loads of uniform gravity ``acceleration`` on the bodies' mass centers."""
    return [Force(b.masscenter, acceleration * b.mass) for b in bodies]
