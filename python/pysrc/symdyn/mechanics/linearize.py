"""``Linearizer``: the equations of motion linearized about an operating point, symbolically, with
every derivative, substitution and elimination done on symdyn's expressions in Rust.

The equations are sympy's general form: kinematics ``f_0(q, q', t) + f_1(q, u, t) = 0`` and dynamics
``f_2(q, u, u', t) + f_3(q, q', u, r, t) + f_4(q, lambda, t) = 0``. Linearized about the operating
point they read ``M [dq'; du'] = A [dq; du] + B dr`` with ``M`` the Jacobian of the equations in the
rates and ``A``, ``B`` minus their Jacobians in the states and inputs; ``A_and_B=True`` solves for
``dx' = A dx + B dr``. Anything the operating point leaves unset (often the rates ``u'``) stays
symbolic in the result, as in sympy.
"""

import sympy as sp
from sympy.core.sorting import default_sort_key

from .. import _core
from .._core import sd, sym_many


def _flat(m):
    if m is None:
        return []
    if isinstance(m, sp.MatrixBase):
        return list(m)
    return list(m)


def _solve(m, rhs_cols, n):
    """``m^-1 rhs`` by Gaussian elimination on symdyn expressions (``m`` n x n, rows of lists;
    ``rhs_cols`` a list of n-rows), pivoting on the first entry that is not zero."""
    a = [list(row) + [c[i] for c in rhs_cols] for i, row in enumerate(m)]
    k = len(rhs_cols)
    for col in range(n):
        piv = next((r for r in range(col, n) if not a[r][col].is_zero), None)
        if piv is None:
            piv = next((r for r in range(col, n) if not _core.tidy(a[r][col], 4096).is_zero), None)
        if piv is None:
            raise ValueError("the linearized mass matrix is singular at the operating point")
        a[col], a[piv] = a[piv], a[col]
        p = a[col][col]
        for r in range(n):
            if r == col or a[r][col].is_zero:
                continue
            factor = a[r][col] / p
            a[r] = [x - factor * y for x, y in zip(a[r], a[col])]
    return [[a[i][n + j] / a[i][i] for j in range(k)] for i in range(n)]


class Linearizer:
    """Linearizes ``f_0 + f_1 = 0`` (kinematics) and ``f_2 + f_3 + f_4 = 0`` (dynamics) about an
    operating point: ``linearize(op_point=..., A_and_B=..., simplify=...)``.

    Configuration, velocity and acceleration constraints (``f_c``, ``f_v``, ``f_a``) and Lagrange
    multipliers are not supported yet and raise ``NotImplementedError``.
    """

    def __init__(self, f_0, f_1, f_2, f_3, f_4, f_c, f_v, f_a, q, u, q_i=None, q_d=None, u_i=None, u_d=None,
                 r=None, lams=None, linear_solver="LU"):
        self.f_0, self.f_1, self.f_2, self.f_3, self.f_4 = (sp.Matrix(x) if x is not None else sp.Matrix()
                                                            for x in (f_0, f_1, f_2, f_3, f_4))
        self.f_c, self.f_v, self.f_a = (sp.Matrix(x) if x is not None else sp.Matrix() for x in (f_c, f_v, f_a))
        self.q, self.u = sp.Matrix(q), sp.Matrix(u)
        self.q_i = sp.Matrix(q_i) if q_i is not None else self.q
        self.q_d = sp.Matrix(q_d) if q_d is not None else sp.Matrix()
        self.u_i = sp.Matrix(u_i) if u_i is not None else self.u
        self.u_d = sp.Matrix(u_d) if u_d is not None else sp.Matrix()
        self.r = sp.Matrix(r) if r is not None else sp.Matrix()
        self.lams = sp.Matrix(lams) if lams is not None else sp.Matrix()
        self.linear_solver = linear_solver
        t = _core.BRIDGE.time
        self._qd, self._ud = [x.diff(t) for x in self.q], [x.diff(t) for x in self.u]
        kin = [a + b for a, b in zip(_flat(self.f_0) or [0] * len(self.f_1), _flat(self.f_1) or [0] * len(self.f_0))]
        dyn_parts = [_flat(x) for x in (self.f_2, self.f_3, self.f_4)]
        m = max(len(p) for p in dyn_parts)
        dyn = [sum((p[i] for p in dyn_parts if p), sp.S.Zero) for i in range(m)]
        self._sd = None
        self._rates_are_speeds = False
        self._sympy_eqs = (kin, dyn)

    @classmethod
    def _from_symdyn(cls, kin, dyn, q, u, qd, ud, r, sympy_q, sympy_u, sympy_r, to_sd, rates_are_speeds=False):
        """A linearizer over equations already held as symdyn expressions (``KanesMethod``'s and
        ``LagrangesMethod``'s): ``q``, ``u``, ``qd``, ``ud``, ``r`` their variables in the same realm,
        ``to_sd`` how an operating point's sympy keys and values enter it."""
        self = cls.__new__(cls)
        self.q, self.u, self.r = sp.Matrix(sympy_q), sp.Matrix(sympy_u), sp.Matrix(sympy_r)
        self.q_i, self.u_i, self.q_d, self.u_d, self.lams = self.q, self.u, sp.Matrix(), sp.Matrix(), sp.Matrix()
        self.f_c = self.f_v = self.f_a = sp.Matrix()
        self.linear_solver = "LU"
        t = _core.BRIDGE.time
        self._qd, self._ud = [x.diff(t) for x in self.q], [x.diff(t) for x in self.u]
        self._sd = (kin, dyn, q, u, qd, ud, r, to_sd)
        # Lagrange's method: the speeds are the coordinates' rates themselves (no kinematic equations).
        self._rates_are_speeds = rates_are_speeds
        return self

    def _symdyn_form(self):
        if self._sd is None:
            if len(self.f_c) or len(self.f_v) or len(self.f_a) or len(self.lams):
                raise NotImplementedError("Linearizer with constraints or Lagrange multipliers")
            kin, dyn = self._sympy_eqs
            self._sd = ([sd(e) for e in kin], [sd(e) for e in dyn], [sd(x) for x in self.q],
                        [sd(x) for x in self.u], [sd(x) for x in self._qd], [sd(x) for x in self._ud],
                        [sd(x) for x in self.r], sd)
        return self._sd

    def linearize(self, op_point=None, A_and_B=False, simplify=False):
        """``(M, A, B)`` of ``M dx' = A dx + B dr`` about ``op_point`` (a dict ``{symbol: value}`` or a
        list of them), or ``(A, B)`` of ``dx' = A dx + B dr`` with ``A_and_B=True``; ``simplify`` runs
        sympy's ``simplify`` on each entry."""
        kin, dyn, q, u, qd, ud, r, to_sd = self._symdyn_form()
        nq, nu, nr = len(q), len(u), len(r)
        ops = {}
        for d in op_point if isinstance(op_point, (list, tuple)) else ([op_point] if op_point else []):
            ops.update(d)
        pairs = [(to_sd(k), to_sd(v)) for k, v in ops.items()]

        def at_op(e):
            return e.subs(pairs) if pairs else e

        def jac(eqs, vars_):
            return [[at_op(e.diff(v)) for v in vars_] for e in eqs]

        zero, one = sd(0), sd(1)
        if self._rates_are_speeds:
            # q' = u: the kinematic rows are the identity, and u' is q''.
            k_qd = [[one if i == j else zero for j in range(nq)] for i in range(nq)]
            k_q = [[zero] * nq for _ in range(nq)]
            k_u = [[-one if i == j else zero for j in range(nu)] for i in range(nq)]
            k_r = [[zero] * nr for _ in range(nq)]
            d_qd = [[zero] * nq for _ in range(nu)]
        else:
            k_qd, k_q, k_u, k_r = jac(kin, qd), jac(kin, q), jac(kin, u), jac(kin, r)
            d_qd = jac(dyn, qd)
        d_ud, d_q, d_u, d_r = jac(dyn, ud), jac(dyn, q), jac(dyn, u), jac(dyn, r)
        if not A_and_B:
            rows_m = [k_qd[i] + [zero] * nu for i in range(nq)] + [d_qd[i] + d_ud[i] for i in range(nu)]
            rows_a = [[-x for x in k_q[i] + k_u[i]] for i in range(nq)] + [[-x for x in d_q[i] + d_u[i]]
                                                                           for i in range(nu)]
            rows_b = [[-x for x in k_r[i]] for i in range(nq)] + [[-x for x in d_r[i]] for i in range(nu)]
            return tuple(self._out(rows, simplify) for rows in (rows_m, rows_a, rows_b))
        # The rates from the kinematics, then from the dynamics: K dq' = -(K_q dq + K_u du + K_r dr).
        n = nq + nu
        x_cols = [[-(k_q[i][j] if j < nq else k_u[i][j - nq]) for i in range(nq)] for j in range(n)]
        r_cols = [[-k_r[i][j] for i in range(nq)] for j in range(nr)]
        top = _solve(k_qd, x_cols + r_cols, nq) if nq else []
        a_top = [row[:n] for row in top]
        b_top = [row[n:] for row in top]
        # D_ud du' = -(D_q dq + D_u du + D_r dr + D_qd dq').
        x_cols = []
        for j in range(n):
            col = []
            for i in range(nu):
                acc = d_q[i][j] if j < nq else d_u[i][j - nq]
                for k in range(nq):
                    if not d_qd[i][k].is_zero and not a_top[k][j].is_zero:
                        acc = acc + d_qd[i][k] * a_top[k][j]
                col.append(-acc)
            x_cols.append(col)
        r_cols = []
        for j in range(nr):
            col = []
            for i in range(nu):
                acc = d_r[i][j]
                for k in range(nq):
                    if not d_qd[i][k].is_zero and not b_top[k][j].is_zero:
                        acc = acc + d_qd[i][k] * b_top[k][j]
                col.append(-acc)
            r_cols.append(col)
        bottom = _solve(d_ud, x_cols + r_cols, nu) if nu else []
        rows_a = a_top + [row[:n] for row in bottom]
        rows_b = b_top + [row[n:] for row in bottom]
        return self._out(rows_a, simplify), self._out(rows_b, simplify, cols=nr)

    @staticmethod
    def _out(rows, simplify, cols=None):
        if not rows:
            return sp.zeros(0, cols or 0)
        ncols = len(rows[0]) if cols is None else cols
        flat = sym_many([e for row in rows for e in row])
        # A float zero (an operating point's 0.0 times anything) reads as sympy's exact 0, as sympy's does.
        flat = [sp.S.Zero if (x.is_Number and x.is_zero) else x for x in flat]
        m = sp.Matrix(len(rows), ncols, flat) if ncols else sp.zeros(len(rows), 0)
        if simplify:
            m = m.applyfunc(sp.simplify)
        return m


def _inputs_in(exprs):
    """The inputs (functions of time of kind ``input``) in symdyn expressions, as sympy functions of
    time in sympy's canonical order."""
    names = {name for e in exprs for name, kind, _ in e.leaves() if kind == "input"}
    return sorted((_core.BRIDGE.function_named(name) for name in names), key=default_sort_key)
