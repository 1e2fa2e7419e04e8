"""``LagrangesMethod``: sympy's API, with Lagrange's equations formed by symdyn from the Lagrangian the
user gives (a sympy scalar): ``d/dt(dL/dq') - dL/dq = Q``, every derivative taken in Rust on the
Lagrangian's DAG."""

import sympy as sp

from . import _core
from ._core import Realm, is_dynamicsymbol, sd, sym
from .frame import ReferenceFrame
from .point import Point
from .vector import Vector


class LagrangesMethod:
    """Lagrange's method (sympy's ``LagrangesMethod``), on symdyn.

    ``LagrangesMethod(Lagrangian, qs, forcelist=None, bodies=None, frame=None)``;
    ``form_lagranges_equations()`` gives the equations and sets ``mass_matrix``, ``forcing``,
    ``mass_matrix_full``, ``forcing_full``. Constraints (``hol_coneqs``, ``nonhol_coneqs``) raise
    ``NotImplementedError``.
    """

    def __init__(self, Lagrangian, qs, forcelist=None, bodies=None, frame=None, hol_coneqs=None,
                 nonhol_coneqs=None):
        if hol_coneqs or nonhol_coneqs:
            raise NotImplementedError("LagrangesMethod with constraints (hol_coneqs, nonhol_coneqs)")
        self._L = sp.Matrix([sp.sympify(Lagrangian)])
        self._q = list(qs)
        for q in self._q:
            if not is_dynamicsymbol(q):
                raise ValueError("Generalized coordinates must be dynamicsymbols")
        self.forcelist = forcelist
        if forcelist is not None and not isinstance(frame, ReferenceFrame):
            raise ValueError("frame must be supplied if forcelist is supplied")
        self.inertial = frame
        self._bodies = bodies
        self.bodies = bodies
        t = _core.BRIDGE.time
        self._qdots = [q.diff(t) for q in self._q]
        self._qdoubledots = [q.diff(t, 2) for q in self._q]
        self.lam_vec = sp.Matrix()
        self.eom = None

    @property
    def q(self):
        """The coordinates."""
        return sp.Matrix(self._q)

    @property
    def u(self):
        """The coordinate rates."""
        return sp.Matrix(self._qdots)

    def _generalized_forces(self, realm):
        n = len(self._q)
        out = [sd(0)] * n
        if not self.forcelist:
            return out
        qd = [sd(x) for x in self._qdots]
        for load in self.forcelist:
            where, vec = load
            vec = Vector(0) if vec == 0 else vec
            if isinstance(where, Point):
                v = where.vel(self.inertial)
            elif isinstance(where, ReferenceFrame):
                v = where.ang_vel_in(self.inertial)
            else:
                raise TypeError(f"a load acts at a Point or on a ReferenceFrame, not {where!r}")
            for i in range(n):
                partial = v.diff(qd[i], self.inertial, var_in_dcm=False)
                out[i] = out[i] + partial._dot_sd(vec)
        return [realm.ex(e) for e in out]

    def form_lagranges_equations(self):
        """Lagrange's equations ``d/dt(dL/dq') - dL/dq - Q = 0`` as a sympy column."""
        kinds = {q.func.__name__: "coordinate" for q in self._q}
        L = sd(self._L[0])
        for name, kind, _ in L.leaves():
            if kind == "dynamic" and name not in kinds:
                kinds[name] = "input"
        realm = Realm(kinds)
        L = realm.ex(L)
        q = [realm.ex(sd(x)) for x in self._q]
        qd = [x.dt() for x in q]
        qdd = [x.dt() for x in qd]
        Q = self._generalized_forces(realm)
        n = len(q)
        dl_dqd = [L.diff(v) for v in qd]
        M = [[dl_dqd[i].diff(qd[j]) for j in range(n)] for i in range(n)]
        zero_qdd = [(a, sd(0)) for a in qdd]
        f = []
        eom = []
        for i in range(n):
            ddt = dl_dqd[i].dt()
            rest = ddt.subs(zero_qdd) if zero_qdd else ddt
            f.append(Q[i] + L.diff(q[i]) - rest)
            eom.append(ddt - L.diff(q[i]) - Q[i])
        self._M = sp.Matrix(n, n, [sym(e) for row in M for e in row])
        self._f = sp.Matrix([sym(e) for e in f])
        self.eom = sp.Matrix([sym(e) for e in eom])
        return self.eom

    def _need(self):
        if self.eom is None:
            raise ValueError("Need to compute the equations of motion first (form_lagranges_equations)")

    @property
    def mass_matrix(self):
        """``M`` of ``M q'' = f``."""
        self._need()
        return self._M

    @property
    def forcing(self):
        """``f`` of ``M q'' = f``."""
        self._need()
        return self._f

    @property
    def mass_matrix_full(self):
        """``[[I, 0], [0, M]]`` for the state ``[q; q']``."""
        n = len(self._q)
        return sp.eye(n).row_join(sp.zeros(n)).col_join(sp.zeros(n).row_join(self.mass_matrix))

    @property
    def forcing_full(self):
        """``[q'; f]``."""
        return sp.Matrix(self._qdots).col_join(self.forcing)

    def rhs(self, inv_method=None, **kwargs):
        """``[q'; q'']`` solved symbolically."""
        qdd = self.mass_matrix.LUsolve(self.forcing) if inv_method is None else (
            self.mass_matrix.inv(method=inv_method) * self.forcing)
        return sp.Matrix(self._qdots).col_join(qdd)

    def linearize(self, *args, **kwargs):
        """Not supported yet."""
        raise NotImplementedError("LagrangesMethod.linearize (use KanesMethod.linearize or symdyn.compile)")

    def solve_multipliers(self, *args, **kwargs):
        """Not supported (constraints are not)."""
        raise NotImplementedError("LagrangesMethod.solve_multipliers (constraints are not supported)")
