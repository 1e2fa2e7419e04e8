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
from ..bridge import PI


def _flat(m):
    if m is None:
        return []
    if isinstance(m, sp.MatrixBase):
        return list(m)
    return list(m)


def _sample_values(exprs):
    """Each expression's value at one generic point (every leaf set to a value no mechanism singles
    out), or ``None`` where one does not evaluate to a finite number."""
    import math

    leaves = {}
    for e in exprs:
        for leaf in e.leaves():
            if leaf not in leaves:
                name, kind, order = leaf
                x = _core.BRIDGE.table.build([("sym", name, kind)])
                for _ in range(order):
                    x = x.dt()
                # Deterministic, irrational-looking and away from 0, 1 and multiples of pi/2; pi is pi.
                h = sum((i + 1) * ord(ch) for i, ch in enumerate(f"{name}/{kind}/{order}"))
                value = math.pi if (name == PI and order == 0) else 0.37 + (h * 0.6180339887) % 1.0
                leaves[leaf] = (x, sd(value))
    pairs = list(leaves.values())
    out = []
    for e in exprs:
        v = e.subs(pairs) if pairs else e
        nodes = v.to_nodes()
        val = nodes[0][1] if len(nodes) == 1 and nodes[0][0] == "float" else None
        if val is None and len(nodes) == 1 and nodes[0][0] in ("int", "rat"):
            val = float(sym_many([v])[0])
        out.append(val if val is not None and math.isfinite(val) else None)
    return out


def _solve(m, rhs_cols, n):
    """``m^-1 rhs`` by Gaussian elimination on symdyn expressions (``m`` n x n, rows of lists;
    ``rhs_cols`` a list of n-rows).

    The pivots are chosen on the matrix's values at a generic point, carried through the elimination
    beside the expressions: the largest in its column, so that an entry that is zero without looking
    it (``sin(a)**2 + cos(a)**2 - 1``) is never divided by, and an entry whose value vanishes there
    is taken as the zero it is."""
    a = [list(row) + [c[i] for c in rhs_cols] for i, row in enumerate(m)]
    k = len(rhs_cols)
    vals = _sample_values([x for row in m for x in row])
    if any(v is None for v in vals):
        vals = None  # not every entry evaluates: the first entry that is not structurally zero
    else:
        vals = [vals[i * n:(i + 1) * n] for i in range(n)]
    for col in range(n):
        if vals is not None:
            scale = max((abs(x) for row in vals for x in row), default=0.0) or 1.0
            piv = max(range(col, n), key=lambda r: abs(vals[r][col]))
            if abs(vals[piv][col]) <= 1e-11 * scale:
                raise ValueError("the linearized mass matrix is singular at the operating point")
        else:
            piv = next((r for r in range(col, n) if not a[r][col].is_zero), None)
            if piv is None:
                piv = next((r for r in range(col, n) if not _core.tidy(a[r][col], 4096).is_zero), None)
            if piv is None:
                raise ValueError("the linearized mass matrix is singular at the operating point")
        a[col], a[piv] = a[piv], a[col]
        if vals is not None:
            vals[col], vals[piv] = vals[piv], vals[col]
        p = a[col][col]
        for r in range(n):
            if r == col or a[r][col].is_zero:
                continue
            if vals is not None:
                if abs(vals[r][col]) <= 1e-11 * scale:
                    # Zero in value: an identity the expression does not show.
                    a[r][col] = sd(0)
                    continue
                fv = vals[r][col] / vals[col][col]
                vals[r] = [x - fv * y for x, y in zip(vals[r], vals[col])]
            factor = a[r][col] / p
            a[r] = [x if y.is_zero else x - factor * y for x, y in zip(a[r], a[col])]
    return [[a[i][n + j] / a[i][i] for j in range(k)] for i in range(n)]


class Linearizer:
    """Linearizes sympy's general form of the equations of motion about an operating point:
    ``linearize(op_point=..., A_and_B=..., simplify=...)``.

    The form is sympy's: kinematics ``f_0 + f_1 = 0``; configuration constraints ``f_c(q) = 0``,
    velocity constraints ``f_v(q, u) = 0`` and their rates ``f_a(q, q', u, u') = 0``; dynamics
    ``f_2 + f_3 + f_4 = 0`` with multipliers ``lams`` in ``f_4``. ``q = [q_i; q_d]`` and ``u = [u_i; u_d]``
    split into independent and dependent parts, and ``r`` are the inputs. The result is over the
    independent states only: the dependent ones follow from the constraints' Jacobians
    (``dq_d = -(df_c/dq_d)^-1 df_c/dq_i dq_i``, and the same for the speeds).

    ``linear_solver`` is accepted for sympy's signature; the elimination is always symdyn's own.
    """

    _PARTS = ("f_0", "f_1", "f_2", "f_3", "f_4", "f_c", "f_v", "f_a")

    def __init__(self, f_0, f_1, f_2, f_3, f_4, f_c, f_v, f_a, q, u, q_i=None, q_d=None, u_i=None, u_d=None,
                 r=None, lams=None, linear_solver="LU"):
        parts = {name: (sp.Matrix(x) if x is not None else sp.Matrix())
                 for name, x in zip(self._PARTS, (f_0, f_1, f_2, f_3, f_4, f_c, f_v, f_a))}
        self._parts = lambda: parts  # noqa: E731
        self._set_variables(q, u, q_i, q_d, u_i, u_d, r, lams)
        self.linear_solver = linear_solver
        self._sd = None

    def _set_variables(self, q, u, q_i, q_d, u_i, u_d, r, lams):
        self.q, self.u = sp.Matrix(list(q)), sp.Matrix(list(u))
        self.q_i = sp.Matrix(list(q_i)) if q_i is not None and len(q_i) else (
            self.q if q_d is None or not len(q_d) else sp.Matrix())
        self.q_d = sp.Matrix(list(q_d)) if q_d is not None and len(q_d) else sp.Matrix()
        self.u_i = sp.Matrix(list(u_i)) if u_i is not None and len(u_i) else (
            self.u if u_d is None or not len(u_d) else sp.Matrix())
        self.u_d = sp.Matrix(list(u_d)) if u_d is not None and len(u_d) else sp.Matrix()
        self.r = sp.Matrix(list(r)) if r is not None and len(r) else sp.Matrix()
        self.lams = sp.Matrix(list(lams)) if lams is not None and len(lams) else sp.Matrix()
        t = _core.BRIDGE.time
        self._qd, self._ud = [x.diff(t) for x in self.q], [x.diff(t) for x in self.u]
        if set(self.q_i) | set(self.q_d) != set(self.q) or len(self.q_i) + len(self.q_d) != len(self.q):
            raise ValueError("q_i and q_d must partition q, with no extra or missing symbols")
        if set(self.u_i) | set(self.u_d) != set(self.u) or len(self.u_i) + len(self.u_d) != len(self.u):
            raise ValueError("u_i and u_d must partition u, with no extra or missing symbols")

    def __getattr__(self, name):
        # The sympy matrices of the general form, built when first read (the equations themselves are
        # held as symdyn expressions).
        if name in Linearizer._PARTS:
            parts = self.__dict__["_parts"]()
            self.__dict__.update(parts)
            return parts[name]
        raise AttributeError(name)

    @classmethod
    def _from_symdyn(cls, form, sympy_vars, parts, to_sd):
        """A linearizer over equations already held as symdyn expressions (``KanesMethod``'s and
        ``LagrangesMethod``'s). ``form`` is a ``_Form``; ``sympy_vars`` the tuple ``(q, u, q_i, q_d,
        u_i, u_d, r, lams)`` of sympy variables; ``parts`` a callable giving the sympy matrices
        ``f_0 ... f_a`` on demand; ``to_sd`` how an operating point's keys and values enter symdyn."""
        self = cls.__new__(cls)
        self._parts = parts
        self._set_variables(*sympy_vars)
        self.linear_solver = "LU"
        self._sd = (form, to_sd)
        return self

    def _symdyn_form(self):
        if self._sd is None:
            p = self._parts()
            nq = len(self.q)

            def col(name, n=None):
                m = p[name]
                out = [sd(x) for x in m] if len(m) else []
                return out if n is None or out else [sd(0)] * n

            f_0, f_1 = col("f_0", nq), col("f_1", nq)
            dyn = [sum(parts, sd(0)) for parts in zip(*[c for c in (col("f_2"), col("f_3"), col("f_4")) if c])]
            u_set = set(self.u)
            form = _Form(
                k0=f_0, k1=f_1, fa=col("f_a"), dyn=dyn, fc=col("f_c"), fv=col("f_v"),
                q=[sd(x) for x in self.q], u=[sd(x) for x in self.u],
                qd=[sd(x) for x in self._qd], qd_dup=[None if x in u_set else sd(x) for x in self._qd],
                ud=[sd(x) for x in self._ud],
                lams=[sd(x) for x in self.lams], r=[sd(x) for x in self.r],
                ind_q=[list(self.q).index(x) for x in self.q_i], dep_q=[list(self.q).index(x) for x in self.q_d],
                ind_u=[list(self.u).index(x) for x in self.u_i], dep_u=[list(self.u).index(x) for x in self.u_d])
            self._sd = (form, sd)
        return self._sd

    def linearize(self, op_point=None, A_and_B=False, simplify=False):
        """``(M, A, B)`` of ``M [dq'; du'; dlam] = A [dq_i; du_i] + B dr`` about ``op_point`` (a dict
        ``{symbol: value}`` or a list of them), or ``(A, B)`` of ``d[q_i; u_i]' = A d[q_i; u_i] + B dr``
        with ``A_and_B=True``; ``simplify`` runs sympy's ``simplify`` on each entry. With no inputs
        ``B`` is the empty matrix, as sympy's."""
        form, to_sd = self._symdyn_form()
        ops = {}
        for d in op_point if isinstance(op_point, (list, tuple)) else ([op_point] if op_point else []):
            ops.update(d)
        pairs = [(to_sd(k), to_sd(v)) for k, v in ops.items()]
        m_rows, a_rows, b_rows = form.blocks(pairs)
        nr = len(form.r)
        if not A_and_B:
            out_b = self._out(b_rows, simplify, cols=nr) if nr else sp.Matrix()
            return self._out(m_rows, simplify), self._out(a_rows, simplify, cols=len(a_rows[0]) if a_rows else 0), out_b
        a, b = form.solve(m_rows, a_rows, b_rows)
        return self._out(a, simplify, cols=len(a[0]) if a else 0), (self._out(b, simplify, cols=nr) if nr
                                                                   else sp.Matrix())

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


class _Form:
    """sympy's general form held as symdyn expressions, and its linearization.

    ``k0 + k1`` are the kinematic rows (``n``), ``fa`` the acceleration constraints (``m``), ``dyn``
    the dynamic rows (``o - m + k``), ``fc`` and ``fv`` the configuration and velocity constraints.
    ``qd_dup[i]`` is ``None`` where the coordinate's rate is itself a speed (Lagrange's form, sympy's
    ``_qd_dup``): outside the kinematic rows, the dependence on it is then counted once, through ``u``.
    """

    def __init__(self, k0, k1, fa, dyn, fc, fv, q, u, qd, ud, lams, r, ind_q, dep_q, ind_u, dep_u, qd_dup=None):
        self.qd_dup = qd if qd_dup is None else qd_dup
        self.k0, self.k1, self.fa, self.dyn, self.fc, self.fv = k0, k1, fa, dyn, fc, fv
        self.q, self.u, self.qd, self.ud, self.lams, self.r = q, u, qd, ud, lams, r
        self.ind_q, self.dep_q, self.ind_u, self.dep_u = ind_q, dep_q, ind_u, dep_u
        n, o, k = len(q), len(u), len(lams)
        if len(fc) != len(dep_q) or len(fv) != len(dep_u) or len(fa) != len(fv):
            raise ValueError(f"{len(fc)} configuration constraints need as many dependent coordinates "
                             f"(given {len(dep_q)}), and {len(fv)} velocity constraints as many dependent "
                             f"speeds (given {len(dep_u)}) and acceleration constraints (given {len(fa)})")
        if len(dyn) != o - len(fv) + k:
            raise ValueError(f"{len(dyn)} dynamic equations for {o} speeds, {len(fv)} velocity constraints "
                             f"and {k} multipliers")
        if (k0 or k1) and len(k0) != n:
            raise ValueError(f"{len(k0)} kinematic equations for {n} coordinates")

    def blocks(self, pairs):
        """``M``, ``A`` (over the independent states) and ``B`` as rows of symdyn expressions, at the
        operating point ``pairs``."""
        zero = sd(0)

        # With constraints, symdyn's simplification at the operating point keeps the elimination
        # through them small (on the rolling disc it shrinks the entries tenfold); without, it costs
        # more than it saves.
        limit = 4096 if (self.fc or self.fv) else 0

        def at_op(e):
            e = e.subs(pairs) if pairs and not e.is_zero else e
            return _core.tidy(e, limit) if limit else e

        def jac(eqs, vars_):
            return [[zero if v is None else at_op(e.diff(v)) for v in vars_] for e in eqs]

        n, o, k = len(self.q), len(self.u), len(self.lams)
        kin = [a + b for a, b in zip(self.k0, self.k1)]
        # M: the rows' Jacobian in [q', u', lams]; block lower triangular.
        m_rows = [r + [zero] * (o + k) for r in jac(self.k0, self.qd)]
        m_rows += [a + b + [zero] * k for a, b in zip(jac(self.fa, self.qd_dup), jac(self.fa, self.ud))]
        m_rows += [a + b + c for a, b, c in zip(jac(self.dyn, self.qd_dup), jac(self.dyn, self.ud),
                                                 jac(self.dyn, self.lams))]
        # A before the constraints: minus the Jacobian in [q, u].
        a_full = [[-x for x in a + b] for a, b in zip(jac(kin, self.q), jac(self.k1, self.u))]
        a_full += [[-x for x in a + b] for a, b in zip(jac(self.fa + self.dyn, self.q),
                                                       jac(self.fa + self.dyn, self.u))]
        b_rows = [[-x for x in row] for row in jac(kin + self.fa + self.dyn, self.r)]
        c = self._constraint_map(jac)
        if c is None:
            return m_rows, a_full, b_rows
        a_rows = [[_dot(row, [c[i][j] for i in range(n + o)]) for j in range(len(c[0]))] for row in a_full]
        return m_rows, a_rows, b_rows

    def _constraint_map(self, jac):
        """``d[q; u] = C d[q_i; u_i]`` from the constraints' Jacobians (``None`` with none): sympy's
        ``[[C_0, 0], [C_1 C_0, C_2]]``."""
        n, o = len(self.q), len(self.u)
        if not self.fc and not self.fv:
            return None
        zero, one = sd(0), sd(1)
        ni, oi = len(self.ind_q), len(self.ind_u)

        def reduce(rows_dep, rows_ind, dep, ind, size):
            # The rows of [I on ind; -(J_dep)^-1 J_ind] (size x len(ind)).
            out = [[zero] * len(ind) for _ in range(size)]
            for j, i in enumerate(ind):
                out[i][j] = one
            if dep:
                sol = _solve(rows_dep, [[-r[j] for r in rows_ind] for j in range(len(rows_ind[0]))], len(dep))
                for a, i in enumerate(dep):
                    out[i] = sol[a]
            return out

        if self.fc:
            jq = jac(self.fc, self.q)
            c0 = reduce([[r[i] for i in self.dep_q] for r in jq], [[r[i] for i in self.ind_q] for r in jq],
                        self.dep_q, self.ind_q, n)
        else:
            c0 = [[one if self.ind_q[j] == i else zero for j in range(ni)] for i in range(n)]
        if self.fv:
            ju, jq = jac(self.fv, self.u), jac(self.fv, self.q)
            dep_rows = [[r[i] for i in self.dep_u] for r in ju]
            c2 = reduce(dep_rows, [[r[i] for i in self.ind_u] for r in ju], self.dep_u, self.ind_u, o)
            # C_1 = -P_ud (J_ud)^-1 J_q, then times C_0.
            c1 = [[zero] * n for _ in range(o)]
            if n:
                sol = _solve(dep_rows, [[-r[j] for r in jq] for j in range(n)], len(self.dep_u))
                for a, i in enumerate(self.dep_u):
                    c1[i] = sol[a]
            c1c0 = [[_dot(c1[i], [c0[k][j] for k in range(n)]) for j in range(ni)] for i in range(o)]
        else:
            c2 = [[one if self.ind_u[j] == i else zero for j in range(oi)] for i in range(o)]
            c1c0 = [[zero] * ni for _ in range(o)]
        return [c0[i] + [zero] * oi for i in range(n)] + [c1c0[i] + c2[i] for i in range(o)]

    def solve(self, m_rows, a_rows, b_rows):
        """``(A, B)`` of the independent states' rates: ``M^-1 [A B]`` by blocks (the kinematic rows
        first, then the rest), keeping the rows of ``q_i`` and ``u_i``."""
        n = len(self.q)
        size = len(m_rows)
        ncols = len(a_rows[0]) if a_rows else 0
        rhs = [a + b for a, b in zip(a_rows, b_rows)] if b_rows and b_rows[0] else [list(a) for a in a_rows]
        width = len(rhs[0]) if rhs else 0
        top = _solve([r[:n] for r in m_rows[:n]], [[rhs[i][j] for i in range(n)] for j in range(width)], n) if n else []
        rest = []
        for i in range(n, size):
            row = []
            for j in range(width):
                acc = rhs[i][j]
                for kk in range(n):
                    if not m_rows[i][kk].is_zero and not top[kk][j].is_zero:
                        acc = acc - m_rows[i][kk] * top[kk][j]
                row.append(acc)
            rest.append(row)
        bottom = _solve([r[n:] for r in m_rows[n:]], [[rest[i][j] for i in range(size - n)] for j in range(width)],
                        size - n) if size > n else []
        full = top + bottom
        keep = list(self.ind_q) + [n + i for i in self.ind_u]
        limit = 4096 if (self.fc or self.fv) else 0
        a = [[_core.tidy(x, limit) if limit else x for x in full[i][:ncols]] for i in keep]
        b = [[_core.tidy(x, limit) if limit else x for x in full[i][ncols:]] for i in keep]
        return a, b


def _dot(xs, ys):
    acc = None
    for x, y in zip(xs, ys):
        if x.is_zero or y.is_zero:
            continue
        acc = x * y if acc is None else acc + x * y
    return acc if acc is not None else sd(0)


def _inputs_in(exprs):
    """The inputs (functions of time of kind ``input``) in symdyn expressions, as sympy functions of
    time in sympy's canonical order."""
    names = {name for e in exprs for name, kind, _ in e.leaves() if kind == "input"}
    return sorted((_core.BRIDGE.function_named(name) for name in names), key=default_sort_key)
