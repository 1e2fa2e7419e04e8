"""``System`` as sympy.physics.mechanics has it: bodies, joints, loads and actuators gathered in one
place, their coordinates, speeds and kinematic differential equations collected, and the equations of
motion formed by ``KanesMethod`` (or ``LagrangesMethod``) on symdyn."""

import sympy as sp
from sympy.physics.vector import dynamicsymbols

from .bodies import Force, Lagrangian, Particle, RigidBody, Torque
from .frame import ReferenceFrame
from .kane import KanesMethod
from .lagrange import LagrangesMethod
from .point import Point


def _flat(items):
    out = []
    for x in items:
        if isinstance(x, (list, tuple, sp.MatrixBase)) and not isinstance(x, (Force, Torque)):
            out.extend(_flat(x))
        else:
            out.append(x)
    return out


class System:
    """A multibody system: ``System(frame, fixed_point)`` (or ``System.from_newtonian(body)``),
    ``add_bodies``, ``add_joints``, ``add_loads``, ``add_actuators``, ``apply_uniform_gravity``,
    ``add_coordinates``, ``add_speeds``, ``add_kdes``, ``add_holonomic_constraints``,
    ``add_nonholonomic_constraints``, then ``form_eoms()``."""

    def __init__(self, frame=None, fixed_point=None):
        self._frame = frame if frame is not None else ReferenceFrame("inertial_frame")
        if not isinstance(self._frame, ReferenceFrame):
            raise TypeError("frame must be a ReferenceFrame")
        self._fixed_point = fixed_point if fixed_point is not None else Point("inertial_point")
        self._fixed_point.set_vel(self._frame, 0)
        self._bodies, self._joints, self._loads, self._actuators = [], [], [], []
        self._q_ind, self._q_dep, self._u_ind, self._u_dep, self._u_aux = [], [], [], [], []
        self._kdes, self._hol, self._nonhol, self._vel_extra = [], [], [], []
        self._eom_method = None

    @classmethod
    def from_newtonian(cls, newtonian):
        """A system whose Newtonian body is ``newtonian`` (its frame and mass center)."""
        if isinstance(newtonian, Particle):
            raise TypeError("A Particle has no frame")
        s = cls(newtonian.frame, newtonian.masscenter)
        s._bodies.append(newtonian)
        return s

    # --- what it holds -------------------------------------------------------------------------
    frame = property(lambda self: self._frame, doc="The Newtonian frame.")
    fixed_point = property(lambda self: self._fixed_point, doc="A point fixed in it.")
    x = property(lambda self: self._frame.x, doc="The frame's x.")
    y = property(lambda self: self._frame.y, doc="The frame's y.")
    z = property(lambda self: self._frame.z, doc="The frame's z.")
    bodies = property(lambda self: tuple(self._bodies), doc="The bodies.")
    joints = property(lambda self: tuple(self._joints), doc="The joints.")
    actuators = property(lambda self: tuple(self._actuators), doc="The actuators.")
    q_ind = property(lambda self: sp.Matrix(self._q_ind), doc="Independent coordinates.")
    q_dep = property(lambda self: sp.Matrix(self._q_dep), doc="Dependent coordinates.")
    u_ind = property(lambda self: sp.Matrix(self._u_ind), doc="Independent speeds.")
    u_dep = property(lambda self: sp.Matrix(self._u_dep), doc="Dependent speeds.")
    u_aux = property(lambda self: sp.Matrix(self._u_aux), doc="Auxiliary speeds.")
    kdes = property(lambda self: sp.Matrix(self._kdes), doc="Kinematic differential equations.")
    holonomic_constraints = property(lambda self: sp.Matrix(self._hol), doc="Configuration constraints.")
    nonholonomic_constraints = property(lambda self: sp.Matrix(self._nonhol), doc="Velocity constraints.")

    @property
    def q(self):
        """Every coordinate, independent first."""
        return sp.Matrix(self._q_ind + self._q_dep)

    @property
    def u(self):
        """Every speed, independent first."""
        return sp.Matrix(self._u_ind + self._u_dep)

    @property
    def loads(self):
        """The loads given and those of the actuators."""
        out = list(self._loads)
        for a in self._actuators:
            out.extend(a.to_loads())
        return tuple(out)

    @property
    def velocity_constraints(self):
        """The holonomic constraints' time derivatives, then the nonholonomic ones."""
        t = dynamicsymbols._t
        return sp.Matrix([h.diff(t) for h in self._hol] + list(self._nonhol))

    @property
    def eom_method(self):
        """The ``KanesMethod`` (or ``LagrangesMethod``) of the last ``form_eoms``."""
        return self._eom_method

    # --- adding --------------------------------------------------------------------------------
    def _reset(self):
        self._eom_method = None

    def add_coordinates(self, *coordinates, independent=True):
        """Adds coordinates (independent or dependent)."""
        (self._q_ind if independent else self._q_dep).extend(_flat(coordinates))
        self._reset()

    def add_speeds(self, *speeds, independent=True):
        """Adds speeds (independent or dependent)."""
        (self._u_ind if independent else self._u_dep).extend(_flat(speeds))
        self._reset()

    def add_auxiliary_speeds(self, *speeds):
        """Adds auxiliary speeds."""
        self._u_aux.extend(_flat(speeds))
        self._reset()

    def add_kdes(self, *kdes):
        """Adds kinematic differential equations."""
        self._kdes.extend(_flat(kdes))
        self._reset()

    def add_holonomic_constraints(self, *constraints):
        """Adds configuration constraints (their time derivatives become velocity constraints)."""
        self._hol.extend(_flat(constraints))
        self._reset()

    def add_nonholonomic_constraints(self, *constraints):
        """Adds velocity constraints."""
        self._nonhol.extend(_flat(constraints))
        self._reset()

    def add_bodies(self, *bodies):
        """Adds bodies."""
        for b in bodies:
            if not isinstance(b, (Particle, RigidBody)):
                raise TypeError(f"{b!r} is not a Particle or RigidBody")
            if b in self._bodies:
                raise ValueError(f"{b} is already in the system")
        self._bodies.extend(bodies)
        self._reset()

    def add_loads(self, *loads):
        """Adds loads, ``(Point, Vector)`` or ``(ReferenceFrame, Vector)``."""
        for load in loads:
            where, vec = load
            self._loads.append(Force(where, vec) if isinstance(where, Point) else Torque(where, vec))
        self._reset()

    def apply_uniform_gravity(self, acceleration):
        """Adds the force ``m acceleration`` at every body's mass center (the Newtonian body's aside)."""
        for b in self._bodies:
            if isinstance(b, RigidBody) and b.frame is self._frame:
                continue
            self._loads.append(Force(b.masscenter, acceleration * b.mass))
        self._reset()

    def add_actuators(self, *actuators):
        """Adds actuators (their loads join ``loads``)."""
        for a in actuators:
            if not hasattr(a, "to_loads"):
                raise TypeError(f"{a!r} is not an actuator")
        self._actuators.extend(actuators)
        self._reset()

    def add_joints(self, *joints):
        """Adds joints with their bodies, coordinates, speeds and kinematic differential equations."""
        for j in joints:
            for b in (j.parent, j.child):
                if b not in self._bodies:
                    self._bodies.append(b)
            self._q_ind.extend(q for q in j.coordinates if q not in self._q_ind + self._q_dep)
            self._u_ind.extend(u for u in j.speeds if u not in self._u_ind + self._u_dep)
            self._kdes.extend(k for k in j.kdes if k not in self._kdes)
        self._joints.extend(joints)
        self._reset()

    def get_body(self, name):
        """The body named ``name``, or ``None``."""
        return next((b for b in self._bodies if b.name == name), None)

    def get_joint(self, name):
        """The joint named ``name``, or ``None``."""
        return next((j for j in self._joints if j.name == name), None)

    # --- equations -----------------------------------------------------------------------------
    def form_eoms(self, eom_method=KanesMethod, **kwargs):
        """Forms the equations of motion (``KanesMethod`` or ``LagrangesMethod``) and returns them."""
        bodies = [b for b in self._bodies if not (isinstance(b, RigidBody) and b.frame is self._frame)]
        if eom_method is KanesMethod:
            km = KanesMethod(self._frame, q_ind=self._q_ind, u_ind=self._u_ind, kd_eqs=self._kdes,
                             q_dependent=self._q_dep, configuration_constraints=self._hol,
                             u_dependent=self._u_dep, velocity_constraints=list(self.velocity_constraints),
                             u_auxiliary=self._u_aux, bodies=bodies, forcelist=list(self.loads), **kwargs)
            fr, frstar = km.kanes_equations()
            self._eom_method = km
            return fr + frstar
        if eom_method is LagrangesMethod:
            if self._u_dep or self._u_aux or self._nonhol:
                raise NotImplementedError("System.form_eoms(LagrangesMethod) with dependent or auxiliary speeds")
            lm = LagrangesMethod(Lagrangian(self._frame, *bodies), list(self.q), forcelist=list(self.loads),
                                 bodies=bodies, frame=self._frame, hol_coneqs=self._hol or None, **kwargs)
            self._eom_method = lm
            return lm.form_lagranges_equations()
        raise NotImplementedError(f"System.form_eoms(eom_method={eom_method!r})")

    def _need(self):
        if self._eom_method is None:
            raise ValueError("form_eoms() first")
        return self._eom_method

    @property
    def mass_matrix(self):
        """The equations' mass matrix."""
        return self._need().mass_matrix

    @property
    def forcing(self):
        """The equations' forcing."""
        return self._need().forcing

    @property
    def mass_matrix_full(self):
        """The mass matrix with the kinematic differential equations."""
        return self._need().mass_matrix_full

    @property
    def forcing_full(self):
        """The forcing with the kinematic differential equations."""
        return self._need().forcing_full

    def rhs(self, inv_method=None):
        """The state derivative, solved symbolically."""
        return self._need().rhs(inv_method=inv_method)
