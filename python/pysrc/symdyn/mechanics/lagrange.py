"""``LagrangesMethod``: sympy's API, with Lagrange's equations formed by symdyn from the Lagrangian the
user gives (a sympy scalar): ``d/dt(dL/dq') - dL/dq = Q``, every derivative taken in Rust on the
Lagrangian's DAG."""

import sympy as sp

from .. import _core
from .method import _Methods
from .._core import Realm, is_dynamicsymbol, sd
from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from .kane import _loads
from sympy.physics.mechanics import msubs
from sympy.physics.vector import dynamicsymbols as _core_dynamicsymbols


class LagrangesMethod(_Methods):
    """Lagrange's method (sympy's ``LagrangesMethod``), on symdyn.

    ``LagrangesMethod(Lagrangian, qs, forcelist=None, bodies=None, frame=None)``;
    ``form_lagranges_equations()`` gives the equations and sets ``mass_matrix``, ``forcing``,
    ``mass_matrix_full``, ``forcing_full``. Constraints (``hol_coneqs`` in the coordinates,
    ``nonhol_coneqs`` linear in their rates) bring multipliers ``lam1, lam2, ...`` (``lam_vec``) as in
    sympy: ``mass_matrix`` is ``[M, lam_coeffs^T]``, ``solve_multipliers`` solves for them.
    """

    def __init__(self, Lagrangian, qs, forcelist=None, bodies=None, frame=None, hol_coneqs=None,
                 nonhol_coneqs=None):
        self._hol = list(hol_coneqs or [])
        self._nonhol = list(nonhol_coneqs or [])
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
        self.lam_coeffs = sp.Matrix()
        self.eom = None
        self._forcelist = forcelist
        m = len(self._hol) + len(self._nonhol)
        if m:
            self.lam_vec = sp.Matrix(_core_dynamicsymbols(f"lam1:{m + 1}"))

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
        for where, vec in _loads(self.forcelist):
            v = where.vel(self.inertial) if isinstance(where, Point) else where.ang_vel_in(self.inertial)
            for i in range(n):
                partial = v.diff(qd[i], self.inertial, var_in_dcm=False)
                out[i] = out[i] + partial._dot_sd(vec)
        return [realm.ex(e) for e in out]

    def _form_eoms(self):
        return self.form_lagranges_equations()

    def form_lagranges_equations(self):
        """Lagrange's equations ``d/dt(dL/dq') - dL/dq - Q = 0`` as a sympy column."""
        kinds = {_core.BRIDGE.name_of(q): "coordinate" for q in self._q}
        L = sd(self._L[0])
        t = _core.BRIDGE.time
        cons = [sd(sp.sympify(h).diff(t)) for h in self._hol] + [sd(c) for c in self._nonhol]
        for name, kind, _ in [x for e in [L] + cons for x in e.leaves()]:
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
        m = len(cons)
        flat = [e for row in M for e in row] + f + eom
        if m:
            cons = realm.many(cons)
            lam = [[-c.diff(v) for v in qd] for c in cons]  # lam_coeffs, m x n
            dcons = [c.dt() for c in cons]
            cons = (cons, dcons, lam)
            m_cd = [[c.diff(v) for v in qdd] for c in dcons]
            f_cd = [-(c.subs(zero_qdd)) for c in dcons]
            flat += [e for row in lam for e in row] + [e for row in m_cd for e in row] + f_cd
        self._raw = (realm, q, qd, qdd, M, f, m, cons)
        out = _core.sym_many(flat)
        k = n * n
        self._M = sp.Matrix(n, n, out[:k])
        self._f = sp.Matrix(out[k:k + n])
        eom = sp.Matrix(out[k + n:k + 2 * n])
        k += 2 * n
        if m:
            self.lam_coeffs = sp.Matrix(m, n, out[k:k + m * n])
            k += m * n
            self._m_cd = sp.Matrix(m, n, out[k:k + m * n])
            self._f_cd = sp.Matrix(out[k + m * n:])
            eom = eom - self.lam_coeffs.T * self.lam_vec
        self.eom = eom
        return self.eom

    @property
    def coneqs(self):
        """The constraints as velocity constraints (the holonomic ones' time derivatives first)."""
        t = _core.BRIDGE.time
        return sp.Matrix([sp.sympify(h).diff(t) for h in self._hol] + list(self._nonhol))

    @property
    def forcelist(self):
        """The loads given."""
        return self._forcelist

    @forcelist.setter
    def forcelist(self, value):
        self._forcelist = value

    loads = forcelist

    def _need(self):
        if self.eom is None:
            raise ValueError("Need to compute the equations of motion first (form_lagranges_equations)")

    @property
    def mass_matrix(self):
        """``M`` of ``M q'' = f``, with the multipliers' coefficients ``lam_coeffs^T`` to its right
        when there are constraints."""
        self._need()
        return self._M.row_join(self.lam_coeffs.T) if len(self.lam_vec) else self._M

    @property
    def forcing(self):
        """``f`` of ``M q'' = f``."""
        self._need()
        return self._f

    @property
    def mass_matrix_full(self):
        """``[[I, 0], [0, M]]`` for the state ``[q; q']``."""
        n, m = len(self._q), len(self.lam_vec)
        out = sp.eye(n).row_join(sp.zeros(n, n + m)).col_join(sp.zeros(n, n).row_join(self.mass_matrix))
        if m:
            out = out.col_join(sp.zeros(m, n).row_join(self._m_cd).row_join(sp.zeros(m, m)))
        return out

    @property
    def forcing_full(self):
        """``[q'; f]``."""
        out = sp.Matrix(self._qdots).col_join(self.forcing)
        return out.col_join(self._f_cd) if len(self.lam_vec) else out

    def rhs(self, inv_method=None, **kwargs):
        """``[q'; q'']`` solved symbolically."""
        if len(self.lam_vec):
            mm, ff = self.mass_matrix_full, self.forcing_full
            return mm.LUsolve(ff) if inv_method is None else mm.inv(method=inv_method) * ff
        qdd = self.mass_matrix.LUsolve(self.forcing) if inv_method is None else (
            self.mass_matrix.inv(method=inv_method) * self.forcing)
        return sp.Matrix(self._qdots).col_join(qdd)

    def to_linearizer(self, q_ind=None, qd_ind=None, q_dep=None, qd_dep=None, linear_solver="LU"):
        """A ``Linearizer`` over these equations (held as symdyn expressions), the state ``[q; q']``.
        With constraints, name the independent and dependent coordinates and rates (``q_ind``,
        ``qd_ind``, ``q_dep``, ``qd_dep``) as in sympy; the multipliers' values at the operating point
        come from ``solve_multipliers``."""
        from .linearize import _Form, Linearizer, _inputs_in

        self._need()
        realm, q, qd, qdd, M, f, m, cons = self._raw
        n = len(q)
        q_ind = list(q_ind) if q_ind is not None else (list(self._q) if not q_dep else [])
        qd_ind = list(qd_ind) if qd_ind is not None else (list(self._qdots) if not qd_dep else [])
        q_dep, qd_dep = list(q_dep or []), list(qd_dep or [])
        nh = len(self._hol)
        if len(q_dep) != nh or len(qd_dep) != m:
            raise ValueError(f"Must supply {nh} dependent coordinates, and {m} dependent speeds")
        if set(q_ind + q_dep) != set(self._q) or len(q_ind) + len(q_dep) != n:
            raise ValueError("Must partition q into q_ind and q_dep, with no extra or missing symbols.")
        if set(qd_ind + qd_dep) != set(self._qdots) or len(qd_ind) + len(qd_dep) != n:
            raise ValueError("Must partition qd into qd_ind and qd_dep, with no extra or missing symbols.")
        to_sd = lambda x: realm.ex(sd(x))  # noqa: E731
        lams = [to_sd(x) for x in self.lam_vec]
        dyn = []
        for i in range(n):
            acc = -f[i]
            for j in range(n):
                if not M[i][j].is_zero:
                    acc = acc + M[i][j] * qdd[j]
            if m:
                # eom = M q'' - f - lam_coeffs^T lam, with lam_coeffs = -d(constraints)/dq'.
                for k in range(m):
                    if not cons[2][k][i].is_zero:
                        acc = acc - cons[2][k][i] * lams[k]
            dyn.append(acc)
        fc, fv, fa = ([to_sd(h) for h in self._hol], list(cons[0]), list(cons[1])) if m else ([], [], [])
        r = _inputs_in(f)
        qs, qds = list(self._q), list(self._qdots)
        form = _Form(k0=qd, k1=[-x for x in qd], fa=fa, dyn=dyn, fc=fc, fv=fv, q=q, u=qd, qd=qd, qd_dup=[None] * n,
                     ud=qdd, lams=lams, r=[to_sd(x) for x in r], ind_q=[qs.index(x) for x in q_ind],
                     dep_q=[qs.index(x) for x in q_dep], ind_u=[qds.index(x) for x in qd_ind],
                     dep_u=[qds.index(x) for x in qd_dep])
        sympy_vars = (self._q, self._qdots, q_ind, q_dep, qd_ind, qd_dep, r, list(self.lam_vec))
        return Linearizer._from_symdyn(form, sympy_vars, self._linearizer_parts, to_sd)

    def _linearizer_parts(self):
        """sympy's ``f_0 ... f_a`` of this system as sympy matrices."""
        t = _core.BRIDGE.time
        u = sp.Matrix(self._qdots)
        m = len(self.lam_vec)
        f_v = self.coneqs if m else sp.Matrix()
        term = self._M * sp.Matrix(self._qdoubledots)
        return {"f_0": u, "f_1": -u, "f_2": term, "f_3": -self._f,
                "f_4": (-self.lam_coeffs.T * self.lam_vec) if m else sp.zeros(len(self._q), 1),
                "f_c": sp.Matrix(self._hol) if self._hol else sp.Matrix(), "f_v": f_v,
                "f_a": f_v.diff(t) if m else sp.Matrix()}

    def linearize(self, q_ind=None, qd_ind=None, q_dep=None, qd_dep=None, linear_solver="LU", **kwargs):
        """The equations linearized about ``op_point``: ``(M, A, B, r)`` of ``M dx' = A dx + B dr``, or
        with ``A_and_B=True`` ``(A, B, r)`` of ``dx' = A dx + B dr`` (``x = [q; q']``). Done on symdyn's
        expressions; see ``Linearizer``."""
        lin = self.to_linearizer(q_ind, qd_ind, q_dep, qd_dep, linear_solver)
        return lin.linearize(**kwargs) + (lin.r,)

    def solve_multipliers(self, op_point=None, sol_type="dict"):
        """The multipliers solved from ``[M, lam^T; m_cd, 0] [q''; lam] = -[f; f_cd]``, sympy's sign (at
        ``op_point``, a dict or a list of dicts), as a dict or a Matrix."""
        self._need()
        k = len(self.lam_vec)
        if k == 0:
            raise ValueError("System has no lagrange multipliers to solve for.")
        ops = {}
        for d in ([op_point] if isinstance(op_point, dict) else (op_point or [])):
            ops.update(d)
        mm = self.mass_matrix.col_join(self._m_cd.row_join(sp.zeros(k, k)))
        ff = self.forcing.col_join(self._f_cd)
        if ops:
            mm, ff = msubs(mm, ops), msubs(ff, ops)
        # sympy's sign: the multipliers solve the system with the forcing negated.
        sol = mm.LUsolve(-ff)[-k:, 0]
        if sol_type == "dict":
            return dict(zip(self.lam_vec, sol))
        if sol_type == "Matrix":
            return sp.Matrix(sol)
        raise ValueError(f"Unknown sol_type {sol_type}.")
