"""``BodyBase``: what a particle and a rigid body share (a name, a mass centre, a mass, a potential
energy)."""

import sympy as sp

from ..vector.point import Point


class BodyBase:
    """What a particle and a rigid body share: a name, a mass centre, a mass, a potential energy."""

    def __init__(self, name, masscenter, mass):
        if not isinstance(name, str):
            raise TypeError("Supply a valid name.")
        self.name = name
        self.masscenter = masscenter if masscenter is not None else Point(f"{name}_masscenter")
        self.mass = mass if mass is not None else sp.Symbol(f"{name}_mass")
        self.potential_energy = sp.S.Zero

    @property
    def _name(self):
        return self.name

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
