"""``KanesMethod``: sympy's API, derived by symdyn. The user's frames, points, bodies and loads are
rebuilt in Rust with the kinds this class learns (``q_ind`` coordinates, ``u_ind`` speeds, every other
function of time a specified input), symdyn's Kane's method runs, and the mass matrix and forcing come
back as sympy matrices with their sharing kept."""

import math

import sympy as sp

from .. import _symdyn
from ..bridge import PI
from .. import _core
from .linearize import Linearizer, _Form, _inputs_in, _solve
from .method import _Methods
from .._core import Realm, is_dynamicsymbol, sd
from sympy.physics.mechanics import msubs
from .particle import Particle
from .rigidbody import RigidBody
from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from ..vector.vector import Vector, _vec, _zero_by_symdyn


def _dot_sd(xs, ys):
    """``sum x y`` of symdyn expressions, skipping structural zeros."""
    acc = sd(0)
    for x, y in zip(xs, ys):
        if not x.is_zero and not y.is_zero:
            acc = acc + x * y
    return acc


def _symbols_list(xs, what):
    xs = list(xs or [])
    for x in xs:
        if not is_dynamicsymbol(x):
            raise ValueError(f"{what} must be dynamicsymbols (functions of time); {x} is not")
    return xs


def _loads(loads):
    out = []
    for load in loads or []:
        if not isinstance(load, (tuple, list)) or len(load) != 2:
            raise TypeError(f"a load is (Point, Vector) or (ReferenceFrame, Vector), not {load!r}")
        where, vec = load
        if isinstance(where, Vector) and isinstance(vec, (Point, ReferenceFrame)):
            where, vec = vec, where
        vec = vec if isinstance(vec, Vector) else _vec(vec, "a Vector")
        if not isinstance(vec, Vector):
            raise TypeError(f"the load on {where} is not a Vector")
        if not isinstance(where, (Point, ReferenceFrame)):
            raise TypeError(f"a load acts at a Point or on a ReferenceFrame, not {where!r}")
        out.append((where, vec))
    return out


def _function_names(exprs):
    names = set()
    for e in exprs:
        for name, kind, _ in e.leaves():
            if kind == "dynamic":
                names.add(name)
    return names


def _frame_exprs(frame, seen, out):
    """The expressions in a frame's record and its ancestors' (for the kinds of their functions)."""
    f = frame
    while f is not None and f not in seen:
        seen.add(f)
        if f._orientation is not None:
            kind, args = f._orientation
            if kind == "axis":
                axis, angle = args
                out.append(angle)
                for c in axis._t.values():
                    out.extend(c)
                for g in axis._t:
                    _frame_exprs(g, seen, out)
            elif kind in ("body", "space"):
                out.extend(args[0])
            else:
                out.extend(args)
        if f._w_link is not None:
            for c in f._w_link._t.values():
                out.extend(c)
        f = f._parent


def _is_zero_vector(v, frame):
    """True when ``v`` is zero: its measure numbers, in one of its own frames or in ``frame``, zero
    after symdyn's simplification (in the frame a chain of rotations ends in, no sums of angles
    appear that the simplification would have to expand)."""
    if not v._t:
        return True
    for f in list(v._t)[::-1] + [frame]:
        try:
            if all(_zero_by_symdyn(c) for c in v._components_sd(f)):
                return True
        except ValueError:
            continue
    return False


class _PointChains:
    """The points a model needs, each made in symdyn as sympy's record implies: at rest in N, located
    from a point whose velocity is known (where its given velocity is exactly that point's plus the
    time derivative of the position between them, as ``v2pt_theory`` and sympy's automatic velocities
    make it), or with its velocity given. Located chains let symdyn's Kane's method take its tree form
    (a twenty-link chain's equations 30 times smaller than from the velocities)."""

    def __init__(self, frame):
        self.frame = frame
        self.specs = []
        self._state = {}

    def add(self, p):
        self._resolve(p)

    def _resolve(self, p):
        state = self._state.get(p)
        if state is not None:
            return state == "done"
        self._state[p] = "busy"
        n = self.frame
        v = p.vel(n)
        spec = None
        if not v._t:
            spec = ("fixed", p, None, None)
        else:
            for q, r in p._pos_dict.items():
                if self._state.get(q) == "busy":
                    continue
                try:
                    expected = q.vel(n) + r.dt(n)
                except ValueError:
                    continue
                if _is_zero_vector(v - expected, n) and self._resolve(q):
                    spec = ("located", p, q, r)
                    break
        if spec is None:
            spec = ("velocity", p, None, v)
        self.specs.append(spec)
        self._state[p] = "done"
        return True


class KanesMethod(_Methods):
    """Kane's method (sympy's ``KanesMethod``), on symdyn.

    ``KanesMethod(N, q_ind, u_ind, kd_eqs, q_dependent, configuration_constraints, u_dependent,
    velocity_constraints, u_auxiliary=..., bodies=..., forcelist=...)``; ``kanes_equations(bodies,
    loads)`` gives ``(fr, frstar)`` and sets ``mass_matrix``, ``forcing``, ``mass_matrix_full``,
    ``forcing_full``.
    """

    def __init__(self, frame, q_ind, u_ind, kd_eqs=None, q_dependent=None, configuration_constraints=None,
                 u_dependent=None, velocity_constraints=None, acceleration_constraints=None, u_auxiliary=None,
                 bodies=None, forcelist=None, explicit_kinematics=True, kd_eqs_solver="LU",
                 constraint_solver="LU"):
        if not isinstance(frame, ReferenceFrame):
            raise TypeError("An inertial ReferenceFrame must be supplied")
        self._inertial = frame
        self._q_ind = _symbols_list(q_ind, "Generalized coordinates")
        self._q_dep = _symbols_list(q_dependent, "Dependent coordinates")
        self._u_ind = _symbols_list(u_ind, "Generalized speeds")
        self._u_dep = _symbols_list(u_dependent, "Dependent speeds")
        self._u_aux = _symbols_list(u_auxiliary, "Auxiliary speeds")
        self._q = self._q_ind + self._q_dep
        self._u = self._u_ind + self._u_dep
        for group in (self._q, self._u + self._u_aux):
            if len(set(group)) != len(group):
                raise ValueError("Generalized coordinates and speeds must be unique")
        self._f_h = list(configuration_constraints or [])
        self._f_nh = list(velocity_constraints or [])
        # Given acceleration constraints replace the velocity constraints' derivatives in the mass
        # matrix, the forcing and the linearization, as in sympy.
        self._f_a_given = list(acceleration_constraints) if acceleration_constraints is not None else None
        if self._f_a_given is not None and len(self._f_a_given) != len(self._f_nh):
            raise ValueError("There must be an equal number of acceleration and velocity constraints.")
        if len(self._f_h) != len(self._q_dep):
            raise ValueError("There must be an equal number of dependent coordinates and configuration constraints.")
        # As in sympy, the velocity constraints include the configuration constraints' time
        # derivatives; the configuration constraints themselves are kept (for the user), not imposed.
        if len(self._f_nh) != len(self._u_dep):
            raise ValueError("There must be an equal number of dependent speeds and velocity constraints.")
        self.explicit_kinematics = explicit_kinematics
        self._bodies = list(bodies) if bodies is not None else None
        self._forcelist = list(forcelist) if forcelist is not None else None
        self._kd_setup(kd_eqs)
        self._check_linear_constraints()
        self._derived = None

    # --- kinematic differential equations ------------------------------------------------------
    def _kd_setup(self, kd_eqs):
        """Splits ``kd_eqs`` into ``K q' + K_u u + f_k = 0`` (checking it linear in both) and solves
        for ``q'``, in symdyn's expressions (sympy's Jacobians of the same took a third of a second on
        a ten-link chain)."""
        t = _core.BRIDGE.time
        kd = list(kd_eqs or [])
        self._kd_given = kd
        if len(kd) != len(self._q):
            raise ValueError("There must be an equal number of kinematic differential equations and coordinates.")
        self._qdot = [q.diff(t) for q in self._q]
        n, nu = len(self._q), len(self._u)
        kd = [sd(e) for e in kd]
        aux_names = {_core.BRIDGE.name_of(u) for u in self._u_aux}
        if any(name in aux_names for e in kd for name, _, _ in e.leaves()):
            # sympy's partial velocities then see them through q' (its q' map keeps them) while the
            # motion has them zero: symdyn's model takes auxiliary speeds in velocities only.
            raise NotImplementedError("auxiliary speeds in the kinematic differential equations")
        qd = [sd(x) for x in self._qdot]
        us = [sd(x) for x in self._u]
        qd_names = {_core.BRIDGE.name_of(x) for x in self._q}
        u_names = {_core.BRIDGE.name_of(x) for x in self._u}

        def has(e, names, order):
            return any(name in names and k == order for name, _, k in e.leaves())

        zero = sd(0)
        K = [[e.diff(v) for v in qd] for e in kd]
        if any(has(x, qd_names, 1) for row in K for x in row):
            raise ValueError("Cannot have nonlinear kinematic differential equations (in the coordinate rates).")
        rest = [e.subs([(v, zero) for v in qd]) for e in kd]
        Ku = [[e.diff(v) for v in us] for e in rest]
        if any(has(x, u_names, 0) for row in Ku for x in row):
            raise ValueError("Cannot have nonlinear kinematic differential equations (in the speeds).")
        fk = [e.subs([(v, zero) for v in us]) for e in rest]
        rhs = []
        for i in range(n):
            acc = fk[i]
            for j in range(nu):
                if not Ku[i][j].is_zero:
                    acc = acc + Ku[i][j] * us[j]
            rhs.append(-acc)
        diagonal = all(K[i][j].is_zero != (i == j) for i in range(n) for j in range(n))
        if diagonal:
            self._qdot_sd = [rhs[i] / K[i][i] for i in range(n)]
        else:
            Ks = sp.Matrix(n, n, _core.sym_many([x for row in K for x in row]))
            if Ks.det() == 0:
                raise ValueError("The kinematic differential equations cannot be solved for the coordinate rates.")
            sol = Ks.LUsolve(sp.Matrix(_core.sym_many(rhs)))
            self._qdot_sd = [sd(x) for x in sol]

    def _check_linear_constraints(self):
        """The velocity constraints must be linear in the speeds (the coordinates' rates taken from the
        kinematic differential equations): ``NonlinearError`` (a ``ValueError``) otherwise, as sympy."""
        if not self._f_nh:
            return
        from sympy.solvers.solveset import NonlinearError

        t = _core.BRIDGE.time
        to_u = [(sd(q.diff(t)), e) for q, e in zip(self._q, self._qdot_sd)]
        speeds = [sd(u) for u in self._u + self._u_aux]
        names = {_core.BRIDGE.name_of(u) for u in self._u + self._u_aux}
        for c in self._f_nh:
            e = sd(c).subs(to_u)
            for u in speeds:
                d = e.diff(u)
                if any(name in names and order == 0 for name, _, order in d.leaves()):
                    raise NonlinearError(f"the velocity constraint {c} is not linear in the speeds")

    def _kd_sympy(self):
        """The split of the kinematic differential equations as sympy matrices, formed by sympy from
        the user's own equations (so that ``mass_matrix_kin * q' - forcing_kin`` gives them back as
        written), and the solution for ``q'`` converted from symdyn's."""
        if not hasattr(self, "_kd_sym"):
            n, nu = len(self._q), len(self._u)
            if not n:
                self._kd_sym = (sp.zeros(0, 0), sp.zeros(0, nu), sp.zeros(0, 1), sp.zeros(0, 1))
                return self._kd_sym
            kd = sp.Matrix(self._kd_given)
            K = kd.jacobian(self._qdot)
            rest = kd.subs({qd: 0 for qd in self._qdot})
            Ku = rest.jacobian(self._u)
            fk = rest.subs({u: 0 for u in self._u})
            self._kd_sym = (K, Ku, fk, sp.Matrix(_core.sym_many([_core.tidy(e) for e in self._qdot_sd])))
        return self._kd_sym

    @property
    def _qdot_sol(self):
        return self._kd_sympy()[3]

    @property
    def _k_kqdot(self):
        return self._kd_sympy()[0]

    @property
    def _k_ku(self):
        return self._kd_sympy()[1]

    @property
    def _f_k(self):
        return self._kd_sympy()[2]

    def kindiffdict(self):
        """``{q': its expression in the speeds}``."""
        return dict(zip(self._qdot, self._qdot_sol))

    @property
    def q(self):
        """The coordinates (independent, then dependent)."""
        return sp.Matrix(self._q)

    @property
    def u(self):
        """The speeds (independent, then dependent)."""
        return sp.Matrix(self._u)

    @property
    def bodies(self):
        """The bodies given."""
        return self._bodies

    @property
    def loads(self):
        """The loads given."""
        return self._forcelist

    forcelist = loads

    # --- the derivation ------------------------------------------------------------------------
    def _realm_and_model(self, bodies, loads, values=None):
        n = self._inertial
        exprs = []
        points = _PointChains(n)
        body_data = []
        for b in bodies:
            points.add(b.masscenter)
            exprs.append(sd(b.mass))
            if isinstance(b, RigidBody) and getattr(b, "is_rigidbody", True):
                d = b.central_inertia
                for m in d._t.values():
                    exprs.extend(m)
                body_data.append(("rigid", b, None, d))
            else:
                body_data.append(("particle", b, None, None))
        load_data = []
        for where, vec in loads:
            for c in vec._t.values():
                exprs.extend(c)
            if isinstance(where, Point):
                points.add(where)
                load_data.append(("force", where, None, vec))
            else:
                load_data.append(("torque", where, None, vec))
        vectors = [spec[3] for spec in points.specs if spec[3] is not None]
        for vec in vectors:
            for c in vec._t.values():
                exprs.extend(c)
        seen = set()
        frames = [n] + [b.frame for b in bodies if isinstance(b, RigidBody) and getattr(b, "is_rigidbody", True)]
        frames += [w for w, _ in loads if isinstance(w, ReferenceFrame)]
        for vec in vectors + [d[3] for d in load_data]:
            frames.extend(vec._t)
        for d in [d[3] for d in body_data if d[3] is not None]:
            for fa, fb in d._t:
                frames.extend((fa, fb))
        for f in frames:
            _frame_exprs(f, seen, exprs)
        cons = [sd(c) for c in self._f_nh]
        # Auxiliary speeds in the velocity constraints: the motion has them zero (so the model gets
        # the constraints without them), and their coefficients there project the dependent speeds'
        # rows onto the auxiliary equations (``_aux_projection``).
        self._cons_aux = None
        if self._u_aux and cons:
            aux = [sd(u) for u in self._u_aux]
            coeffs = [[c.diff(a) for a in aux] for c in cons]
            if any(not x.is_zero for row in coeffs for x in row):
                self._cons_aux = coeffs
                exprs.extend(x for row in coeffs for x in row)
            cons = [c.subs([(a, sd(0)) for a in aux]) for c in cons]
        exprs.extend(cons)
        kinds = {}
        for name in _function_names(exprs):
            kinds[name] = "input"
        for x in self._q:
            kinds[_core.BRIDGE.name_of(x)] = "coordinate"
        for x in self._u + self._u_aux:
            kinds[_core.BRIDGE.name_of(x)] = "speed"
        inputs = sorted(name for name, k in kinds.items() if k == "input")
        realm = Realm(kinds)
        rpoints = []
        for kind, p, parent, vec in points.specs:
            if kind == "fixed":
                rpoints.append(("fixed", id(p), p.name))
            elif kind == "located":
                rpoints.append(("located", id(p), p.name, id(parent), realm.terms(vec)))
            else:
                rpoints.append(("velocity", id(p), p.name, realm.terms(vec)))
        rbodies = []
        names = set()
        for kind, b, _, d in body_data:
            name = b.name
            while name in names:  # symdyn's bodies are named uniquely; sympy's need not be
                name = name + "'"
            names.add(name)
            key = id(b.masscenter)
            if kind == "particle":
                rbodies.append(("particle", name, key, realm.ex(sd(b.mass))))
            else:
                dt = [(realm.frame(fa), realm.frame(fb), realm.many(m)) for (fa, fb), m in d._t.items()]
                rbodies.append(("rigid", name, key, realm.ex(sd(b.mass)), realm.frame(b.frame), dt))
        rloads = []
        for kind, where, _, vec in load_data:
            if kind == "force":
                rloads.append(("force", id(where), realm.terms(vec)))
            else:
                rloads.append(("torque", realm.frame(where), realm.terms(vec)))
        ex = lambda x: realm.ex(sd(x))  # noqa: E731
        input_exprs = [realm.ex(_core.BRIDGE.table.build([("sym", name, "dynamic")])) for name in inputs]
        vals = [(realm.ex(_core.BRIDGE.table.build([("sym", PI, "constant")])), math.pi)]
        for s, v in (values or {}).items():
            vals.append((ex(s), float(v)))
        model = _symdyn.build_model(
            realm.frame(n),
            [ex(q) for q in self._q],
            [ex(u) for u in self._u],
            [realm.ex(e) for e in self._qdot_sd],
            rpoints,
            rbodies,
            rloads,
            input_exprs,
            [],
            [],
            [realm.ex(c) for c in cons],
            [ex(u) for u in self._u_dep],
            [ex(u) for u in self._u_aux],
            vals,
        )
        return realm, model

    def _form_eoms(self):
        fr, frstar = self.kanes_equations()
        return fr + frstar

    def kanes_equations(self, bodies=None, loads=None):
        """Derives Kane's equations; returns ``(fr, frstar)`` with ``fr + frstar = 0``."""
        if bodies is None:
            bodies = self._bodies
        if loads is None:
            loads = self._forcelist
        if bodies is None:
            raise ValueError("Must supply bodies.")
        bodies = list(bodies)
        for b in bodies:
            if not isinstance(b, (Particle, RigidBody)):
                raise TypeError(f"{b!r} is not a Particle or RigidBody")
        self._bodies = bodies
        self._forcelist = list(loads) if loads is not None else []
        loads = _loads(self._forcelist)
        try:
            realm, model = self._realm_and_model(bodies, loads)
            m_rows, f, aux, cons = _symdyn.derive(model)
        except _symdyn.SymdynError as e:
            raise ValueError(str(e)) from e
        self._model = model
        self._realm = realm
        self._raw = (m_rows, f, aux, cons)
        self._sym = {}
        self._derived = True
        return _Equations(self)

    def _form_fr(self, fl):
        """The generalized active forces of the loads ``fl`` (sympy's private step, kept for scripts
        that call it): the equations are formed with the bodies already given, and ``fr`` returned.
        Loads that are not (where, vector) pairs are a ``ValueError``, as in sympy."""
        if isinstance(fl, (str, bytes)) or not hasattr(fl, "__iter__"):
            if not isinstance(fl, (str, bytes)):
                raise TypeError("Force pairs must be supplied in an iterable.")
        try:
            _loads(list(fl))
        except TypeError as e:
            raise ValueError(str(e)) from None
        self.kanes_equations(self._bodies or [], list(fl))
        return self.fr

    def _converted(self):
        """M, f, the auxiliary equations and the constraints' matrices as sympy objects (converted
        together on first use, so shared parts are built once)."""
        if "M" in self._sym:
            return self._sym
        m_rows, f, aux, cons = self._raw
        n = len(self._u)
        flat = [e for row in m_rows for e in row] + list(f) + list(aux)
        if cons is not None:
            a_rows, _, a, _ = cons
            flat += [e for row in a_rows for e in row] + list(a)
            given = self._acceleration_rows(self._realm, [self._realm.ex(sd(x.diff(_core.BRIDGE.time)))
                                                          for x in self._u])
            if given is not None:
                ud = [self._realm.ex(sd(x.diff(_core.BRIDGE.time))) for x in self._u]
                zero = [(x, sd(0)) for x in ud]
                flat += [e.diff(x) for e in given for x in ud] + [e.subs(zero) for e in given]
        out = _core.sym_many([_core.tidy(e) for e in flat])
        k = n * n
        self._sym["M"] = sp.Matrix(n, n, out[:k]) if n else sp.zeros(0, 0)
        self._sym["f"] = sp.Matrix(out[k:k + n]) if n else sp.zeros(0, 1)
        k += n
        self._sym["aux"] = sp.Matrix(out[k:k + len(aux)]) if aux else sp.zeros(0, 1)
        k += len(aux)
        self._sym["cons"] = None
        if cons is not None:
            a_rows, _, a, dep = cons
            r = len(a_rows)
            A = sp.Matrix(r, n, out[k:k + r * n])
            abias = sp.Matrix(out[k + r * n:k + r * n + r])
            ind = [i for i in range(n) if i not in dep]
            C = -A.extract(list(range(r)), dep).LUsolve(A.extract(list(range(r)), ind))
            N = sp.zeros(n, len(ind))
            for j, i in enumerate(ind):
                N[i, j] = 1
            for j, d in enumerate(dep):
                N[d, :] = C[j, :]
            if len(out) > k + r * n + r:  # the acceleration constraints as given
                k += r * n + r
                A_acc, abias = sp.Matrix(r, n, out[k:k + r * n]), sp.Matrix(out[k + r * n:k + r * n + r])
            else:
                A_acc = A
            self._sym["cons"] = (A_acc, abias, N)
            self._sym["cons_dep"] = list(dep)
            self._sym["cons_A_dep"] = A.extract(list(range(r)), list(dep))
        return self._sym

    def _aux_projection(self):
        """``C_a``: the dependent speeds per auxiliary speed through the velocity constraints,
        ``-(A_dep)^-1 A_aux`` (``None`` when the constraints do not name the auxiliary speeds)."""
        if getattr(self, "_cons_aux", None) is None:
            return None
        s = self._converted()
        if "C_aux" not in s:
            rows = self._cons_aux
            t = _core.BRIDGE.time
            # The coordinates' rates in the coefficients are the kinematic equations' (in the speeds).
            qd = [(self._realm.ex(sd(x.diff(t))), self._realm.ex(e)) for x, e in zip(self._q, self._qdot_sd)]
            flat = _core.sym_many([_core.tidy(self._realm.ex(x).subs(qd)) for row in rows for x in row])
            a_aux = sp.Matrix(len(rows), len(self._u_aux), flat)
            s["C_aux"] = -s["cons_A_dep"].LUsolve(a_aux)
        return s["C_aux"]

    @property
    def _Ars(self):
        """sympy's ``A_rs``: the dependent speeds per independent speed, ``u_dep = A_rs u_ind`` (from
        the velocity constraints ``A u + b = 0`` with ``b = 0``); the empty matrix without them."""
        self._need()
        s = self._converted()
        if s["cons"] is None:
            return sp.Matrix()
        N = s["cons"][2]
        n_ind = len(self._u) - len(self._u_dep)
        return N[n_ind:, :]

    def _need(self):
        if self._derived is None:
            raise AttributeError("Need to compute the equations of motion first (kanes_equations)")

    def _fr_frstar(self):
        s = self._converted()
        if "fr" not in s:
            n = len(self._u)
            fr, eff = _symdyn.generalized_forces(self._model)
            k = len(fr)
            both = list(fr) + list(eff)
            if self._u_aux:  # the auxiliary speeds and their rates are zero in the motion
                t = _core.BRIDGE.time
                zero = [(self._realm.ex(sd(x)), sd(0)) for u in self._u_aux for x in (u, u.diff(t))]
                both = [e.subs(zero) for e in both]
            conv = _core.sym_many([_core.tidy(e) for e in both])
            fr_all, frstar_all = sp.Matrix(conv[:n]), -sp.Matrix(conv[k:k + n])
            fr, frstar = fr_all, frstar_all
            if s["cons"] is not None:
                N = s["cons"][2]
                fr, frstar = N.T * fr, N.T * frstar
            if k > n:  # the auxiliary speeds' rows follow
                fr_aux, frstar_aux = sp.Matrix(conv[n:k]), -sp.Matrix(conv[k + n:])
                ca = self._aux_projection()
                if ca is not None:
                    # The dependent speeds move with the auxiliary ones through the constraints:
                    # their rows join the auxiliary rows, F_aux + C_a^T F_dep (sympy's second Kane).
                    dep = s["cons_dep"]
                    fr_aux = fr_aux + ca.T * fr_all.extract(dep, [0])
                    frstar_aux = frstar_aux + ca.T * frstar_all.extract(dep, [0])
                fr = fr.col_join(fr_aux)
                frstar = frstar.col_join(frstar_aux)
            s["fr"], s["frstar"] = fr, frstar
        return s["fr"], s["frstar"]

    @property
    def mass_matrix(self):
        """``M`` of ``M u' = f`` (for a constrained system: the reduced equations stacked over the
        velocity constraints' time derivatives, as sympy gives it)."""
        self._need()
        s = self._converted()
        if s["cons"] is not None:
            A, _, N = s["cons"]
            return (N.T * s["M"]).col_join(A)
        return s["M"]

    @property
    def forcing(self):
        """``f`` of ``M u' = f``."""
        self._need()
        s = self._converted()
        if s["cons"] is not None:
            _, abias, N = s["cons"]
            return (N.T * s["f"]).col_join(-abias)
        return s["f"]

    @property
    def mass_matrix_kin(self):
        """The coordinate rates' coefficients in the kinematic differential equations."""
        return sp.eye(len(self._q)) if self.explicit_kinematics else self._k_kqdot

    @property
    def forcing_kin(self):
        """The kinematic differential equations' right side."""
        if self.explicit_kinematics:
            return self._qdot_sol
        # K q' - kd: so that mass_matrix_kin * q' - forcing_kin is the user's equations as written.
        return self._k_kqdot * sp.Matrix(self._qdot) - sp.Matrix(self._kd_given)

    @property
    def mass_matrix_full(self):
        """``[[M_kin, 0], [0, M]]`` for the state ``[q; u]``."""
        m = self.mass_matrix
        nq, nu = len(self._q), m.cols
        top = self.mass_matrix_kin.row_join(sp.zeros(nq, nu))
        return top.col_join(sp.zeros(m.rows, nq).row_join(m))

    @property
    def forcing_full(self):
        """``[f_kin; f]``."""
        return self.forcing_kin.col_join(self.forcing)

    @property
    def fr(self):
        """The generalized active forces."""
        self._need()
        return self._fr_frstar()[0]

    @property
    def frstar(self):
        """The generalized inertia forces."""
        self._need()
        return self._fr_frstar()[1]

    @property
    def auxiliary_eqs(self):
        """The equations the auxiliary speeds bring (their non-contributing forces), in sympy's sign:
        ``F_r + F_r* = 0`` for each auxiliary speed (the crate writes them ``-F_r - F_r*``)."""
        self._need()
        if not self._u_aux:
            raise ValueError("No auxiliary speeds have been defined.")
        if self._aux_projection() is not None:
            fr, frstar = self._fr_frstar()
            k = len(self._u) - len(self._u_dep)
            return fr[k:, :] + frstar[k:, :]
        return -self._converted()["aux"]

    def rhs(self, inv_method=None):
        """``[q'; u']`` solved symbolically (by sympy's LU solve, as sympy does)."""
        self._need()
        if inv_method is None:
            udot = self.mass_matrix.LUsolve(self.forcing)
        else:
            udot = self.mass_matrix.inv(method=inv_method) * self.forcing
        return self._qdot_sol.col_join(udot)

    def to_linearizer(self, linear_solver="LU"):
        """A ``Linearizer`` over these equations, held as symdyn expressions (nothing is converted to
        sympy until a result is, or one of sympy's ``f_0 ... f_a`` is read). Constrained systems
        linearize over the independent states, as sympy's do; auxiliary speeds are not supported."""
        self._need()
        if self._u_aux:
            raise NotImplementedError("linearizing a system with auxiliary speeds")
        realm = self._realm
        t = _core.BRIDGE.time
        to_sd = lambda x: realm.ex(sd(x))  # noqa: E731
        m_rows, f, _, cons = self._raw
        q = [to_sd(x) for x in self._q]
        u = [to_sd(x) for x in self._u]
        qd = [to_sd(x.diff(t)) for x in self._q]
        ud = [to_sd(x.diff(t)) for x in self._u]
        # As sympy's: the kinematic differential equations solved for q' (explicit, whichever form the
        # full matrices show).
        k1 = [-realm.ex(e) for e in self._qdot_sd]
        full = [f[i] - _dot_sd(row, ud) for i, row in enumerate(m_rows)]
        nq, nu = len(q), len(u)
        fc, fv, fa, dyn = [], [], [], full
        if cons is not None:
            a_rows, b, a, dep = cons
            ind = [i for i in range(nu) if i not in dep]
            fv = [_dot_sd(row, u) + b[i] for i, row in enumerate(a_rows)]
            fa = self._acceleration_rows(realm, ud) or [_dot_sd(row, ud) + a[i] for i, row in enumerate(a_rows)]
            # The dynamics projected on the constraints' null space: N^T (f - M u'), as sympy's
            # nonholonomic partial velocities give them.
            adep = [[row[j] for j in dep] for row in a_rows]
            cols = [[-row[j] for row in a_rows] for j in ind]
            c = _solve(adep, cols, len(dep))  # c[d][i]: the dependent speed d per independent i
            dyn = [full[i] + _dot_sd([c[d][k] for d in range(len(dep))], [full[j] for j in dep])
                   for k, i in enumerate(ind)]
            fc = [to_sd(x) for x in self._f_h]
        r = _inputs_in(f)
        form = _Form(k0=qd, k1=k1, fa=fa, dyn=dyn, fc=fc, fv=fv, q=q, u=u, qd=qd, ud=ud, lams=[],
                     r=[to_sd(x) for x in r], ind_q=list(range(nq - len(self._q_dep))),
                     dep_q=list(range(nq - len(self._q_dep), nq)), ind_u=list(range(nu - len(self._u_dep))),
                     dep_u=list(range(nu - len(self._u_dep), nu)))
        sympy_vars = (self._q, self._u, self._q_ind, self._q_dep, self._u_ind, self._u_dep, r, [])
        return Linearizer._from_symdyn(form, sympy_vars, self._linearizer_parts, to_sd)

    def _acceleration_rows(self, realm, ud):
        """The acceleration constraints the user gave, in the speeds (``q'`` from the kinematics), or
        ``None``."""
        if self._f_a_given is None:
            return None
        t = _core.BRIDGE.time
        qd = [(realm.ex(sd(x.diff(t))), realm.ex(e)) for x, e in zip(self._q, self._qdot_sd)]
        return [realm.ex(sd(e)).subs(qd) for e in self._f_a_given]

    def _linearizer_parts(self):
        """sympy's ``f_0 ... f_a`` of this system as sympy matrices (what its ``to_linearizer`` gives)."""
        t = _core.BRIDGE.time
        qd = sp.Matrix([x.diff(t) for x in self._q])
        fr, frstar = self._fr_frstar()
        u_zero = {x: 0 for x in list(qd) + self._u}
        ud_zero = {x.diff(t): 0 for x in self._u}
        kd = self.kindiffdict()
        f_v = sp.Matrix(self._f_nh) if self._f_nh else sp.Matrix()
        if self._f_a_given is not None:
            f_a = sp.Matrix(self._f_a_given).subs(kd)
        else:
            f_a = f_v.diff(t).subs(kd) if self._f_nh else sp.Matrix()
        f_2 = msubs(frstar, u_zero)
        return {"f_0": qd, "f_1": -self._qdot_sol, "f_2": f_2, "f_3": msubs(frstar, ud_zero) + fr,
                "f_4": sp.zeros(len(f_2), 1), "f_c": sp.Matrix(self._f_h) if self._f_h else sp.Matrix(),
                "f_v": f_v, "f_a": f_a}

    def linearize(self, *, new_method=None, linear_solver="LU", **kwargs):
        """The equations linearized about ``op_point``: ``(M, A, B, r)`` of ``M dx' = A dx + B dr``,
        or with ``A_and_B=True`` ``(A, B, r)`` of ``dx' = A dx + B dr`` (``x = [q; u]``, ``r`` the
        inputs in sympy's order). Done on symdyn's expressions; see ``Linearizer``."""
        lin = self.to_linearizer(linear_solver=linear_solver)
        return lin.linearize(**kwargs) + (lin.r,)

    def _compile_model(self, values):
        """The model ``kanes_equations`` formed, with ``values`` for its constants: as sympy keeps what
        was formed, a body or point changed afterwards does not change what is compiled (it was
        rebuilt from the objects as they were then). A value for a symbol the equations do not hold
        is refused (``ParameterError``)."""
        self._need()
        realm = self._realm
        vals = [(realm.ex(_core.BRIDGE.table.build([("sym", PI, "constant")])), math.pi)]
        for s, v in values.items():
            vals.append((realm.ex(sd(s)), float(v)))
        return _symdyn.with_values(self._model, vals)


class _Equations:
    """What ``kanes_equations`` returns: ``(fr, frstar)``, converted to sympy when first looked at
    (unpacking, indexing), so a script that reads only ``mass_matrix`` and ``forcing`` pays for
    those alone."""

    def __init__(self, km):
        self._km = km

    def _pair(self):
        return self._km._fr_frstar()

    def __iter__(self):
        return iter(self._pair())

    def __getitem__(self, i):
        return self._pair()[i]

    def __len__(self):
        return 2

    def __eq__(self, other):
        return tuple(self._pair()) == tuple(other)

    def __repr__(self):
        return repr(tuple(self._pair()))
