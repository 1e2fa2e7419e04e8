"""``Particle``: a point mass, its momenta and kinetic energy."""

from .._core import sd, sym
from .body_base import BodyBase
from .inertia import inertia_of_point_mass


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
