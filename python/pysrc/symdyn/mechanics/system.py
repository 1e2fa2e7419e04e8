"""``System`` as sympy.physics.mechanics has it: bodies, joints, loads and actuators gathered in one
place, their coordinates, speeds, kinematic differential equations and constraints collected and
checked, and the equations of motion formed by ``KanesMethod`` or ``LagrangesMethod`` on symdyn."""

import functools

import sympy as sp
from sympy.physics.vector import dynamicsymbols

from .._core import is_dynamicsymbol
from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from .actuator import ActuatorBase
from .body_base import BodyBase
from .functions import Lagrangian
from .joint import Joint
from .kane import KanesMethod
from .lagrange import LagrangesMethod
from .loads import _parse_load
from .particle import Particle


def _resets_eom_method(method):
    """A change to the system forgets the equations formed from it (``eom_method`` is ``None`` again),
    as in sympy."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        self._eom_method = None
        return method(self, *args, **kwargs)

    return wrapper


def _as_list(objects):
    """One object or an iterable of them (a matrix read row by row) as a list."""
    if isinstance(objects, sp.MatrixBase):
        return list(objects)
    if isinstance(objects, (list, tuple, set)):
        out = []
        for x in objects:
            out.extend(_as_list(x) if isinstance(x, (list, tuple, sp.MatrixBase)) else [x])
        return out
    return [objects]


def _im(items):
    return sp.ImmutableMatrix(list(items)) if items else sp.ImmutableMatrix(sp.zeros(0, 1))


class System:
    """A multibody system in a Newtonian ``frame`` with a ``fixed_point`` in it.

    Add bodies, joints (which bring their bodies, coordinates, speeds and kinematic differential
    equations), loads, actuators, coordinates, speeds, kinematic differential equations and
    constraints; ``validate_system()`` checks that they fit together, and ``form_eoms()`` forms the
    equations of motion (``KanesMethod`` by default) with symdyn.

        import sympy as sm
        import symdyn.mechanics as me
        q, u = me.dynamicsymbols("q u")
        m, g, l = sm.symbols("m g l")
        ground = me.RigidBody("ground")
        bob = me.Particle("bob", mass=m)
        arm = me.RigidBody("arm", mass=0)
        system = me.System.from_newtonian(ground)
        system.add_joints(me.PinJoint("hinge", ground, arm, q, u, child_point=l * arm.x))
        ...
    """

    def __init__(self, frame=None, fixed_point=None):
        if frame is None:
            frame = ReferenceFrame("inertial_frame")
        elif not isinstance(frame, ReferenceFrame):
            raise TypeError(f"the frame of a System is a ReferenceFrame, not {type(frame).__name__}")
        if fixed_point is None:
            fixed_point = Point("inertial_point")
        elif not isinstance(fixed_point, Point):
            raise TypeError(f"the fixed point of a System is a Point, not {type(fixed_point).__name__}")
        self._frame = frame
        self._fixed_point = fixed_point
        self._fixed_point.set_vel(self._frame, 0)
        self._bodies, self._joints, self._loads, self._actuators = [], [], [], []
        self._q_ind, self._q_dep, self._u_ind, self._u_dep, self._u_aux = [], [], [], [], []
        self._kdes, self._hol, self._nonhol = [], [], []
        self._vel_override = None
        self._eom_method = None

    @classmethod
    def from_newtonian(cls, newtonian):
        """A system whose Newtonian frame and fixed point are those of the rigid body ``newtonian``."""
        if isinstance(newtonian, Particle):
            raise TypeError("a Particle has no frame: the Newtonian body of a System is a RigidBody")
        system = cls(newtonian.frame, newtonian.masscenter)
        system._bodies.append(newtonian)
        return system

    # --- the frame ------------------------------------------------------------------------------
    fixed_point = property(lambda self: self._fixed_point, doc="The point fixed in the Newtonian frame.")
    frame = property(lambda self: self._frame, doc="The Newtonian frame.")
    x = property(lambda self: self._frame.x, doc="The Newtonian frame's x.")
    y = property(lambda self: self._frame.y, doc="The Newtonian frame's y.")
    z = property(lambda self: self._frame.z, doc="The Newtonian frame's z.")

    # --- what it holds ----------------------------------------------------------------------------
    @property
    def bodies(self):
        """The bodies (a tuple)."""
        return tuple(self._bodies)

    @bodies.setter
    @_resets_eom_method
    def bodies(self, bodies):
        self._bodies = self._checked_objects(_as_list(bodies), [], BodyBase, "bodies")

    @property
    def joints(self):
        """The joints (a tuple)."""
        return tuple(self._joints)

    @joints.setter
    @_resets_eom_method
    def joints(self, joints):
        joints = self._checked_objects(_as_list(joints), [], Joint, "joints")
        self._joints = []
        self._add_joints(joints)

    @property
    def loads(self):
        """The loads added (a tuple; the actuators' loads are not among them)."""
        return tuple(self._loads)

    @loads.setter
    @_resets_eom_method
    def loads(self, loads):
        # One level only: a load is itself a pair, so the list is not flattened.
        items = list(loads) if isinstance(loads, (list, tuple, sp.MatrixBase)) else [loads]
        self._loads = [_parse_load(x) for x in items]

    @property
    def actuators(self):
        """The actuators (a tuple)."""
        return tuple(self._actuators)

    @actuators.setter
    @_resets_eom_method
    def actuators(self, actuators):
        self._actuators = self._checked_objects(_as_list(actuators), [], ActuatorBase, "actuators")

    q_ind = property(lambda self: _im(self._q_ind), doc="The independent coordinates.")
    q_dep = property(lambda self: _im(self._q_dep), doc="The dependent coordinates.")
    u_ind = property(lambda self: _im(self._u_ind), doc="The independent speeds.")
    u_dep = property(lambda self: _im(self._u_dep), doc="The dependent speeds.")
    u_aux = property(lambda self: _im(self._u_aux), doc="The auxiliary speeds.")

    @q_ind.setter
    @_resets_eom_method
    def q_ind(self, value):
        self._q_ind = self._new_symbols(_as_list(value), "coordinates", replacing="_q_ind")

    @q_dep.setter
    @_resets_eom_method
    def q_dep(self, value):
        self._q_dep = self._new_symbols(_as_list(value), "coordinates", replacing="_q_dep")

    @u_ind.setter
    @_resets_eom_method
    def u_ind(self, value):
        self._u_ind = self._new_symbols(_as_list(value), "speeds", replacing="_u_ind")

    @u_dep.setter
    @_resets_eom_method
    def u_dep(self, value):
        self._u_dep = self._new_symbols(_as_list(value), "speeds", replacing="_u_dep")

    @u_aux.setter
    @_resets_eom_method
    def u_aux(self, value):
        self._u_aux = self._new_symbols(_as_list(value), "auxiliary speeds", replacing="_u_aux")

    @property
    def q(self):
        """Every coordinate, the independent ones first."""
        return _im(self._q_ind + self._q_dep)

    @property
    def u(self):
        """Every speed, the independent ones first."""
        return _im(self._u_ind + self._u_dep)

    @property
    def kdes(self):
        """The kinematic differential equations."""
        return _im(self._kdes)

    @kdes.setter
    @_resets_eom_method
    def kdes(self, value):
        self._kdes = self._new_expressions(_as_list(value), [], "kinematic differential equations")

    @property
    def holonomic_constraints(self):
        """The configuration constraints."""
        return _im(self._hol)

    @holonomic_constraints.setter
    @_resets_eom_method
    def holonomic_constraints(self, value):
        self._hol = self._new_expressions(_as_list(value), [], "holonomic constraints")

    @property
    def nonholonomic_constraints(self):
        """The velocity constraints that are not derivatives of configuration constraints."""
        return _im(self._nonhol)

    @nonholonomic_constraints.setter
    @_resets_eom_method
    def nonholonomic_constraints(self, value):
        self._nonhol = self._new_expressions(_as_list(value), [], "nonholonomic constraints")

    @property
    def velocity_constraints(self):
        """The velocity constraints: the holonomic constraints' time derivatives, then the nonholonomic
        ones; or what was set in their place (``None`` sets them back to that)."""
        if self._vel_override is not None:
            return _im(self._vel_override)
        t = dynamicsymbols._t
        return _im([h.diff(t) for h in self._hol] + list(self._nonhol))

    @velocity_constraints.setter
    @_resets_eom_method
    def velocity_constraints(self, value):
        if value is None:
            self._vel_override = None
            return
        self._vel_override = self._new_expressions(_as_list(value), [], "velocity constraints")

    @property
    def eom_method(self):
        """The ``KanesMethod`` or ``LagrangesMethod`` of the last ``form_eoms`` (``None`` before)."""
        return self._eom_method

    # --- checks ----------------------------------------------------------------------------------
    @staticmethod
    def _checked_objects(new, old, kind, name):
        seen = list(old)
        for x in new:
            if not isinstance(x, kind):
                raise TypeError(f"Objects of type {type(x)} cannot be added to {name}: expected {kind.__name__}.")
            if x in seen:
                raise ValueError(f"Object {x} is already in {name}.")
            seen.append(x)
        return seen

    def _new_symbols(self, new, what, replacing=None):
        """``new`` appended to the list ``replacing`` names (or replacing it, from a setter), checked to
        be functions of time that appear nowhere else among the coordinates and speeds."""
        others = []
        for attr in ("_q_ind", "_q_dep", "_u_ind", "_u_dep", "_u_aux"):
            if attr != replacing:
                others.extend(getattr(self, attr))
        out = []
        for x in new:
            if not (is_dynamicsymbol(x) or (isinstance(x, sp.Derivative) and is_dynamicsymbol(x.expr))):
                raise ValueError(f"{what}: {x} is not a function of time (a dynamicsymbol).")
            if x in others or x in out:
                raise ValueError(f"{what}: {x} is already among the system's coordinates or speeds.")
            out.append(x)
        return out

    def _add_symbols(self, new, independent, ind_attr, dep_attr, what):
        if isinstance(independent, bool):
            flags = [independent] * len(new)
        else:
            flags = list(independent)
            if len(flags) == 1:
                flags = flags * len(new)
            if len(flags) != len(new):
                raise ValueError(f"{what}: {len(new)} given with {len(flags)} independence flags.")
        ind = [x for x, f in zip(new, flags) if f]
        dep = [x for x, f in zip(new, flags) if not f]
        self._new_symbols(ind + dep, what)  # checks them (raises on a bad one)
        setattr(self, ind_attr, getattr(self, ind_attr) + ind)
        setattr(self, dep_attr, getattr(self, dep_attr) + dep)

    @staticmethod
    def _new_expressions(new, old, what):
        """``new`` appended to ``old``, each a sympy expression that is not zero and is not already
        there (nor its negative)."""
        out = list(old)
        for e in new:
            if not isinstance(e, sp.Expr):
                raise TypeError(f"{what}: {e!r} is not a sympy expression.")
            if e == 0:
                raise ValueError(f"{what}: an equation is zero.")
            if e in out or -e in out:
                raise ValueError(f"{what}: {e} is already there (or its negative).")
            out.append(e)
        return out

    # --- adding ----------------------------------------------------------------------------------
    @_resets_eom_method
    def add_coordinates(self, *coordinates, independent=True):
        """Adds coordinates, independent (``independent=True``), dependent, or as a list of flags."""
        self._add_symbols(_as_list(coordinates), independent, "_q_ind", "_q_dep", "coordinates")

    @_resets_eom_method
    def add_speeds(self, *speeds, independent=True):
        """Adds speeds, independent (``independent=True``), dependent, or as a list of flags."""
        self._add_symbols(_as_list(speeds), independent, "_u_ind", "_u_dep", "speeds")

    @_resets_eom_method
    def add_auxiliary_speeds(self, *speeds):
        """Adds auxiliary speeds."""
        self._u_aux = self._u_aux + self._new_symbols(_as_list(speeds), "auxiliary speeds")

    @_resets_eom_method
    def add_kdes(self, *kdes):
        """Adds kinematic differential equations."""
        self._kdes = self._new_expressions(_as_list(kdes), self._kdes, "kinematic differential equations")

    @_resets_eom_method
    def add_holonomic_constraints(self, *constraints):
        """Adds configuration constraints (their time derivatives join the velocity constraints)."""
        self._hol = self._new_expressions(_as_list(constraints), self._hol, "holonomic constraints")

    @_resets_eom_method
    def add_nonholonomic_constraints(self, *constraints):
        """Adds velocity constraints."""
        self._nonhol = self._new_expressions(_as_list(constraints), self._nonhol, "nonholonomic constraints")

    @_resets_eom_method
    def add_bodies(self, *bodies):
        """Adds bodies (particles or rigid bodies)."""
        self._bodies = self._checked_objects(_as_list(bodies), self._bodies, BodyBase, "bodies")

    @_resets_eom_method
    def add_loads(self, *loads):
        """Adds loads: ``Force``, ``Torque``, ``(Point, Vector)`` or ``(ReferenceFrame, Vector)``."""
        self._loads = self._loads + [_parse_load(x) for x in loads]

    @_resets_eom_method
    def apply_uniform_gravity(self, acceleration):
        """Adds the force ``mass * acceleration`` at the mass centre of every body but the Newtonian one."""
        for b in self._bodies:
            if getattr(b, "frame", None) is self._frame and b.masscenter is self._fixed_point:
                continue
            self._loads.append(_parse_load((b.masscenter, acceleration * b.mass)))

    @_resets_eom_method
    def add_actuators(self, *actuators):
        """Adds actuators (their loads are applied when the equations are formed)."""
        self._actuators = self._checked_objects(_as_list(actuators), self._actuators, ActuatorBase, "actuators")

    @_resets_eom_method
    def add_joints(self, *joints):
        """Adds joints, with the bodies, coordinates, speeds and kinematic differential equations of
        theirs that the system does not have yet."""
        joints = self._checked_objects(_as_list(joints), self._joints, Joint, "joints")[len(self._joints):]
        self._add_joints(joints)

    def _add_joints(self, joints):
        for j in joints:
            for b in (j.parent, j.child):
                if b not in self._bodies:
                    self._bodies.append(b)
            qs = self._q_ind + self._q_dep
            self._q_ind += [q for q in j.coordinates if q not in qs]
            us = self._u_ind + self._u_dep
            self._u_ind += [u for u in j.speeds if u not in us]
            for k in j.kdes:
                if k != 0 and k not in self._kdes and -k not in self._kdes:
                    self._kdes.append(k)
            self._joints.append(j)

    def get_body(self, name):
        """The body named ``name`` (``None`` if there is none)."""
        return next((b for b in self._bodies if b.name == name), None)

    def get_joint(self, name):
        """The joint named ``name`` (``None`` if there is none)."""
        return next((j for j in self._joints if j.name == name), None)

    # --- equations ---------------------------------------------------------------------------------
    def _all_loads(self):
        loads = list(self._loads)
        for a in self._actuators:
            loads.extend(a.to_loads())
        return loads or None

    def form_eoms(self, eom_method=KanesMethod, **kwargs):
        """Forms the equations of motion with ``eom_method`` (``KanesMethod``, ``LagrangesMethod`` or a
        subclass of either) and returns them; keyword arguments go to the method, except those the
        system itself gives."""
        loads = self._all_loads()
        if isinstance(eom_method, type) and issubclass(eom_method, KanesMethod):
            given = {"frame", "q_ind", "u_ind", "kd_eqs", "q_dependent", "u_dependent", "u_auxiliary",
                     "configuration_constraints", "velocity_constraints", "forcelist", "bodies"}
            wrong = given.intersection(kwargs)
            if wrong:
                raise ValueError(f"the System gives {eom_method.__name__} these itself: {wrong}")
            kwargs = {"frame": self._frame, "q_ind": self.q_ind, "u_ind": self.u_ind, "kd_eqs": self.kdes,
                      "q_dependent": self.q_dep, "u_dependent": self.u_dep,
                      "configuration_constraints": self.holonomic_constraints,
                      "velocity_constraints": self.velocity_constraints, "u_auxiliary": self.u_aux,
                      "forcelist": loads, "bodies": self._eom_bodies(),
                      # As sympy's System: the kinematic rows of the full forms as the equations read.
                      "explicit_kinematics": False, **kwargs}
            self._eom_method = eom_method(**kwargs)
        elif isinstance(eom_method, type) and issubclass(eom_method, LagrangesMethod):
            given = {"frame", "qs", "forcelist", "bodies", "hol_coneqs", "nonhol_coneqs", "Lagrangian"}
            wrong = given.intersection(kwargs)
            if wrong:
                raise ValueError(f"the System gives {eom_method.__name__} these itself: {wrong}")
            bodies = self._eom_bodies()
            kwargs = {"frame": self._frame, "qs": self.q, "forcelist": loads, "bodies": bodies,
                      "hol_coneqs": self.holonomic_constraints, "nonhol_coneqs": self.nonholonomic_constraints,
                      "Lagrangian": Lagrangian(self._frame, *bodies), **kwargs}
            self._eom_method = eom_method(**kwargs)
        else:
            raise NotImplementedError(f"System.form_eoms with {eom_method}: KanesMethod or LagrangesMethod")
        return self._eom_method._form_eoms()

    def _eom_bodies(self):
        """The bodies the equations see: all but a Newtonian body that cannot move."""
        return [b for b in self._bodies
                if not (getattr(b, "frame", None) is self._frame and b.masscenter is self._fixed_point)]

    def _need(self):
        if self._eom_method is None:
            raise ValueError("The equations of motion have not been formed yet: call form_eoms().")
        return self._eom_method

    def rhs(self, inv_method=None):
        """The state derivative, solved symbolically."""
        return self._need().rhs(inv_method=inv_method)

    @property
    def mass_matrix(self):
        """The mass matrix of the dynamic equations."""
        return self._need().mass_matrix

    @property
    def mass_matrix_full(self):
        """The mass matrix of the kinematic and dynamic equations."""
        return self._need().mass_matrix_full

    @property
    def forcing(self):
        """The forcing of the dynamic equations."""
        return self._need().forcing

    @property
    def forcing_full(self):
        """The forcing of the kinematic and dynamic equations."""
        return self._need().forcing_full

    def validate_system(self, eom_method=KanesMethod, check_duplicates=False):
        """Checks that the system can be given to ``eom_method``: as many dependent coordinates as
        configuration constraints, every joint's coordinates (and, for Kane's method, speeds and
        kinematic differential equations) present, as many dependent speeds as velocity constraints and
        as many kinematic differential equations as speeds; for Lagrange's method, speeds that are the
        coordinates' rates and no auxiliary speeds. Raises ``ValueError`` listing every problem."""
        problems = []
        q_set, u_set = set(self.q), set(self.u)
        if len(self._q_dep) != len(self._hol):
            problems.append(f"{len(self._q_dep)} dependent coordinates but {len(self._hol)} holonomic constraints: "
                            "they must be as many")
        missing_q = {q for j in self._joints for q in j.coordinates if q not in q_set}
        if missing_q:
            problems.append(f"coordinates of joints that the system lacks: {missing_q}")
        if isinstance(eom_method, type) and issubclass(eom_method, KanesMethod):
            missing_u = {u for j in self._joints for u in j.speeds if u not in u_set}
            if missing_u:
                problems.append(f"speeds of joints that the system lacks: {missing_u}")
            missing_kdes = {k for j in self._joints for k in j.kdes
                            if k != 0 and k not in self._kdes and -k not in self._kdes}
            if missing_kdes:
                problems.append(f"kinematic differential equations of joints that the system lacks: "
                                f"{missing_kdes}")
            n_vc = len(self.velocity_constraints)
            if len(self._u_dep) != n_vc:
                problems.append(f"{len(self._u_dep)} dependent speeds but {n_vc} velocity constraints: they must "
                                "be as many")
            if len(q_set) > len(u_set):
                problems.append(f"{len(q_set)} coordinates but only {len(u_set)} speeds: Kane's method needs at "
                                "least as many speeds")
            if len(u_set) != len(self._kdes):
                problems.append(f"{len(u_set)} speeds but {len(self._kdes)} kinematic differential equations: they "
                                "must be as many")
        elif isinstance(eom_method, type) and issubclass(eom_method, LagrangesMethod):
            t = dynamicsymbols._t
            rates = set(self.q.diff(t))
            not_rates = {u for u in self.u if u not in rates}
            not_rates.update(u for j in self._joints for u in j.speeds if u not in rates)
            if not_rates:
                problems.append(f"speeds that are not the coordinates' rates: {not_rates} (Lagrange's method "
                                "takes the rates only)")
            if self._u_aux:
                problems.append("auxiliary speeds: Lagrange's method has none (use KanesMethod)")
        else:
            raise NotImplementedError(f"System.form_eoms with {eom_method}: KanesMethod or LagrangesMethod")
        if check_duplicates:
            for name, items in (("generalized coordinates", list(self.q)), ("generalized speeds", list(self.u)),
                                ("auxiliary speeds", self._u_aux), ("bodies", self._bodies),
                                ("joints", self._joints)):
                seen, dup = [], []
                for x in items:
                    (dup if x in seen else seen).append(x)
                if dup:
                    problems.append(f"{name} given more than once: {dup}")
        if problems:
            raise ValueError("\n".join(problems))


# A container of equations already formed (sympy matrices: coordinates, speeds, the right-hand side
# or the mass matrix and forcing) is sympy's own ground: sympy's class, as it is.
from sympy.physics.mechanics.system import SymbolicSystem  # noqa: E402,F401
