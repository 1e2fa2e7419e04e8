"""``Body``: sympy's deprecated union of a particle and a rigid body, which also collects the loads
applied to it. New scripts use ``Particle`` or ``RigidBody`` and give loads to ``System``; this keeps
the old ones running (it warns as sympy does).

A ``Body`` made without a central inertia but with a mass is a particle (``is_rigidbody`` is false)
until an inertia is set; the equations of motion take it as one.
"""

import sympy as sp
from sympy.utilities.exceptions import sympy_deprecation_warning

from ..vector.dyadic import Dyadic
from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from ..vector.vector import Vector
from .inertia import Inertia
from .rigidbody import RigidBody


class Body(RigidBody):
    """A body (deprecated: use ``RigidBody`` or ``Particle``): ``Body(name, masscenter=None,
    mass=None, frame=None, central_inertia=None)``, with ``apply_force``, ``apply_torque``,
    ``clear_loads``, ``remove_load`` and the ``loads`` so collected."""

    def __init__(self, name, masscenter=None, mass=None, frame=None, central_inertia=None):
        sympy_deprecation_warning(
            "Body is deprecated: a rigid body is a RigidBody and a point mass a Particle, and a System "
            "collects the loads.",
            deprecated_since_version="1.13",
            active_deprecations_target="deprecated-mechanics-body-class",
        )
        self._loads = []
        masscenter = masscenter if masscenter is not None else Point(f"{name}_masscenter")
        frame = frame if frame is not None else ReferenceFrame(f"{name}_frame")
        masscenter.set_vel(frame, 0)
        self._rigid = True
        if central_inertia is None and mass is not None:
            self._rigid = False
        if mass is None:
            mass = sp.Symbol(f"{name}_mass")
        if central_inertia is None and self._rigid:
            s = sp.symbols(f"{name}_ixx {name}_iyy {name}_izz {name}_ixy {name}_iyz {name}_izx")
            from .inertia import inertia as make

            central_inertia = make(frame, *s)
        if self._rigid:
            super().__init__(name, masscenter, frame, mass, (central_inertia, masscenter))
        else:
            # A particle for now: no inertia of its own (sympy's has no ``_inertia`` then either).
            from .body_base import BodyBase

            BodyBase.__init__(self, name, masscenter, mass)
            self._frame = frame
            if hasattr(self, "_inertia"):
                del self._inertia

    # --- particle or rigid body ----------------------------------------------------------------------
    @property
    def is_rigidbody(self):
        """Whether the body has an inertia (a rigid body) or not (a particle)."""
        return self._rigid

    @property
    def inertia(self):
        """The inertia and the point it is about; a particle's is zero about its mass centre."""
        if not self._rigid:
            return Inertia(Dyadic(0), self.masscenter)
        return self._inertia

    @inertia.setter
    def inertia(self, value):
        RigidBody.inertia.fset(self, value)
        self._rigid = True

    @property
    def central_inertia(self):
        """The inertia dyadic about the mass centre (zero for a particle)."""
        return self._central if self._rigid else Dyadic(0)

    central_inertia = central_inertia.setter(RigidBody.central_inertia.fset)

    def _kinetic_sd(self, frame):
        if self._rigid:
            return super()._kinetic_sd(frame)
        v = self.masscenter.vel(frame)
        from .._core import sd

        return v._dot_sd(v) * sd(self.mass) / 2

    # --- loads -----------------------------------------------------------------------------------------
    @property
    def loads(self):
        """The forces and torques applied with ``apply_force`` and ``apply_torque``."""
        return self._loads

    def _add_load(self, where, vector):
        for i, (w, v) in enumerate(self._loads):
            if w is where:
                self._loads[i] = (w, v + vector)
                return
        self._loads.append((where, vector))

    def apply_force(self, force, point=None, reaction_body=None, reaction_point=None):
        """Applies ``force`` at ``point`` (default: the mass centre), and its reaction ``-force`` at
        ``reaction_point`` of ``reaction_body`` (default: that body's mass centre) if one is given."""
        if not isinstance(point, Point):
            if point is not None:
                raise TypeError("Force must be applied to a point on the body.")
            point = self.masscenter
        if not isinstance(force, Vector):
            raise TypeError("Force must be a vector.")
        if reaction_body is not None:
            reaction_body.apply_force(-force, point=reaction_point)
        self._add_load(point, force)

    def apply_torque(self, torque, reaction_body=None):
        """Applies ``torque`` to the body's frame, and ``-torque`` to ``reaction_body``'s if given."""
        if not isinstance(torque, Vector):
            raise TypeError("A Vector must be supplied to add torque.")
        if reaction_body is not None:
            reaction_body.apply_torque(-torque)
        self._add_load(self.frame, torque)

    def clear_loads(self):
        """Removes every load."""
        self._loads = []

    def remove_load(self, about=None):
        """Removes the force at the point ``about``, or the torque when ``about`` is ``None``."""
        where = about if about is not None else self.frame
        self._loads = [(w, v) for w, v in self._loads if w is not where]

    # --- the frame's questions --------------------------------------------------------------------------
    def masscenter_vel(self, body):
        """The mass centre's velocity in ``body``'s frame (or in a frame)."""
        return self.masscenter.vel(body.frame if isinstance(body, Body) else body)

    def ang_vel_in(self, body):
        """The frame's angular velocity in ``body``'s frame (or in a frame)."""
        return self.frame.ang_vel_in(body.frame if isinstance(body, Body) else body)

    def dcm(self, body):
        """The direction cosines of this body's frame in ``body``'s (or a frame's)."""
        return self.frame.dcm(body.frame if isinstance(body, Body) else body)

    def __repr__(self):
        return f"Body({self.name!r})"
