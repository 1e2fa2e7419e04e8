"""``JointsMethod``: sympy's deprecated equations of motion from a Newtonian body and joints (new
scripts use ``System``). It gathers the joints' bodies, coordinates, speeds and kinematic
differential equations and the loads applied to ``Body`` objects, and forms the equations with
``KanesMethod`` (or ``LagrangesMethod``) on symdyn."""

import sympy as sp
from sympy.utilities.exceptions import sympy_deprecation_warning

from .body import Body
from .functions import Lagrangian
from .kane import KanesMethod
from .lagrange import LagrangesMethod


class JointsMethod:
    """Equations of motion of the bodies the ``joints`` connect, in the frame of ``newtonion`` (a
    body or a frame): ``form_eoms(method=KanesMethod)``, then ``mass_matrix``, ``forcing`` and their
    full forms, ``rhs``."""

    def __init__(self, newtonion, *joints):
        sympy_deprecation_warning(
            "JointsMethod is deprecated: a System takes the joints, loads and bodies and forms the "
            "equations (System.form_eoms).",
            deprecated_since_version="1.13",
            active_deprecations_target="deprecated-mechanics-jointsmethod",
        )
        self.frame = getattr(newtonion, "frame", newtonion)
        self._joints = list(joints)
        self._bodies = []
        for j in joints:
            for b in (j.child, j.parent):
                if b not in self._bodies:
                    self._bodies.append(b)
        self._loads = []
        for b in self._bodies:
            if isinstance(b, Body):
                self._loads.extend(b.loads)
        self._q = sp.Matrix([q for j in joints for q in j.coordinates])
        self._u = sp.Matrix([u for j in joints for u in j.speeds])
        for what, items in (("coordinates", list(self._q)), ("speeds", list(self._u))):
            if len(set(items)) != len(items):
                raise ValueError(f"the joints' {what} are not all distinct: {items}")
        self._kdes = sp.Matrix([k for j in joints for k in j.kdes])
        self._method = None

    bodies = property(lambda self: self._bodies, doc="The bodies the joints connect.")
    loads = property(lambda self: self._loads, doc="The loads applied to the bodies (a list to add to).")
    q = property(lambda self: self._q, doc="The joints' coordinates.")
    u = property(lambda self: self._u, doc="The joints' speeds.")
    kdes = property(lambda self: self._kdes, doc="The joints' kinematic differential equations.")

    @property
    def method(self):
        """The ``KanesMethod`` or ``LagrangesMethod`` of the last ``form_eoms``."""
        return self._method

    def _need(self):
        if self._method is None:
            raise ValueError("Need to compute the equations of motion first (form_eoms)")
        return self._method

    def form_eoms(self, method=KanesMethod):
        """Forms the equations of motion and returns them (Kane's ``fr + frstar``, or Lagrange's)."""
        bodies = [b for b in self._bodies if not (getattr(b, "frame", None) is self.frame and
                                                  b.masscenter.vel(self.frame) == 0)]
        loads = self._loads or None
        if isinstance(method, type) and issubclass(method, LagrangesMethod):
            self._method = method(Lagrangian(self.frame, *bodies), self._q, loads, bodies, self.frame)
            return self._method.form_lagranges_equations()
        self._method = method(self.frame, q_ind=list(self._q), u_ind=list(self._u), kd_eqs=list(self._kdes),
                              forcelist=loads, bodies=bodies)
        fr, frstar = self._method.kanes_equations()
        return fr + frstar

    def rhs(self, inv_method=None):
        """The state derivative, solved symbolically."""
        return self._need().rhs(inv_method=inv_method)

    mass_matrix = property(lambda self: self._need().mass_matrix, doc="The mass matrix.")
    forcing = property(lambda self: self._need().forcing, doc="The forcing.")
    mass_matrix_full = property(lambda self: self._need().mass_matrix_full, doc="The mass matrix with the kinematics.")
    forcing_full = property(lambda self: self._need().forcing_full, doc="The forcing with the kinematics.")
