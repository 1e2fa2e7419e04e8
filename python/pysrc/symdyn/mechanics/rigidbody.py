"""``RigidBody``: a body with a frame, a mass centre, a mass and an inertia; its momenta and kinetic
energy."""

import sympy as sp

from .._core import sd, sym
from ..vector.dyadic import Dyadic
from ..vector.frame import ReferenceFrame
from .body_base import BodyBase
from .inertia import Inertia, inertia_of_point_mass


class RigidBody(BodyBase):
    """A rigid body (sympy's ``RigidBody``): a frame, a mass center, a mass and an inertia."""

    def __init__(self, name, masscenter=None, frame=None, mass=None, inertia=None):
        super().__init__(name, masscenter, mass)
        self.frame = frame if frame is not None else ReferenceFrame(f"{name}_frame")
        if inertia is None:
            from .inertia import inertia as make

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
