"""symdyn.mechanics against the chapter's cart-pole, against sympy.physics.mechanics itself (the same
script run on both), and against sympy's own test modules."""

import math
import random

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as spm

import symdyn
import symdyn.mechanics as sdm

import sympy_suite


def cart_pole(me):
    """The chapter's inverted pendulum on a cart, as a sympy.physics.mechanics script."""
    x, th = me.dynamicsymbols("x theta")
    ux, uth = me.dynamicsymbols("u_x u_theta")
    fc = me.dynamicsymbols("F_c")
    ma, mb, L, izz, g = sp.symbols("m_A m_B L I_zz g")
    t = me.dynamicsymbols._t
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (-th, N.z))
    O = me.Point("O")
    O.set_vel(N, 0)
    A = O.locatenew("A", x * N.x)
    A.set_vel(N, x.diff(t) * N.x)
    G = A.locatenew("G", L * B.y)
    G.v2pt_theory(A, N, B)
    cart = me.Particle("cart", A, ma)
    rod = me.RigidBody("rod", G, B, mb, (me.inertia(B, 0, 0, izz), G))
    km = me.KanesMethod(N, q_ind=[x, th], u_ind=[ux, uth], kd_eqs=[x.diff(t) - ux, th.diff(t) - uth])
    km.kanes_equations([cart, rod], [(A, fc * N.x - ma * g * N.y), (G, -mb * g * N.y)])
    return km, (x, th, ux, uth, fc, ma, mb, L, izz, g)


def chain(me, n):
    """An n-link planar pendulum on a cart (frames by orientnew, velocities by v2pt_theory)."""
    t = me.dynamicsymbols._t
    x, ux, F = me.dynamicsymbols("x u_x F")
    qs = list(me.dynamicsymbols(f"q1:{n + 1}"))
    us = list(me.dynamicsymbols(f"u1:{n + 1}"))
    ma, g = sp.symbols("m_A g")
    ms, ls = sp.symbols(f"m1:{n + 1}"), sp.symbols(f"l1:{n + 1}")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    A = O.locatenew("A", x * N.x)
    A.set_vel(N, x.diff(t) * N.x)
    bodies = [me.Particle("cart", A, ma)]
    loads = [(A, F * N.x - ma * g * N.y)]
    frame, joint = N, A
    for i in range(n):
        B = frame.orientnew(f"B{i + 1}", "Axis", (-qs[i], frame.z))
        G = joint.locatenew(f"G{i + 1}", ls[i] / 2 * B.y)
        G.v2pt_theory(joint, N, B)
        P = joint.locatenew(f"P{i + 1}", ls[i] * B.y)
        P.v2pt_theory(joint, N, B)
        ic = ms[i] * ls[i] ** 2 / 12
        bodies.append(me.RigidBody(f"rod{i + 1}", G, B, ms[i], (me.inertia(B, ic, 0, ic), G)))
        loads.append((G, -ms[i] * g * N.y))
        frame, joint = B, P
    q, u = [x] + qs, [ux] + us
    km = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=[a.diff(t) - b for a, b in zip(q, u)])
    km.kanes_equations(bodies, loads)
    return km, q + u + [F] + [ma, g] + list(ms) + list(ls)


def test_cart_pole_is_the_chapters():
    km, (x, th, ux, uth, fc, ma, mb, L, izz, g) = cart_pole(sdm)
    M = sp.Matrix([[ma + mb, mb * L * sp.cos(th)], [mb * L * sp.cos(th), izz + mb * L**2]])
    f = sp.Matrix([fc + mb * L * sp.sin(th) * uth**2, mb * g * L * sp.sin(th)])
    assert sp.simplify(km.mass_matrix - M) == sp.zeros(2, 2)
    assert sp.simplify(km.forcing - f) == sp.zeros(2, 1)
    fr, frstar = km.kanes_equations()
    udot = sp.Matrix([ux.diff(), uth.diff()])
    assert sp.simplify(fr + frstar - (f - M * udot)) == sp.zeros(2, 1)
    assert km.kindiffdict() == {x.diff(): ux, th.diff(): uth}


@pytest.mark.parametrize("n", [1, 3])
def test_chain_matches_sympy(n):
    """The same script on sympy and on symdyn: M and f agree at random points (sympy's own
    derivation is the reference)."""
    ref, syms = chain(spm, n)
    ours, syms2 = chain(sdm, n)
    assert [str(s) for s in syms] == [str(s) for s in syms2]
    f_ref = sp.lambdify(syms, [ref.mass_matrix, ref.forcing])
    f_ours = sp.lambdify(syms2, [ours.mass_matrix, ours.forcing])
    rng = random.Random(7)
    for _ in range(50):
        v = [rng.uniform(-2, 2) for _ in syms]
        for a, b in zip(f_ref(*v), f_ours(*v)):
            assert np.allclose(np.array(a, dtype=float), np.array(b, dtype=float), rtol=1e-12, atol=1e-12)


def test_lagrange_matches_kane():
    """Lagrange's equations from the layer's Lagrangian against Kane's (speeds are the rates)."""
    me = sdm
    t = me.dynamicsymbols._t
    q1, q2 = me.dynamicsymbols("q1 q2")
    m, l, g = sp.symbols("m l g")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (q1, N.z))
    B = A.orientnew("B", "Axis", (q2, A.z))
    O = me.Point("O")
    O.set_vel(N, 0)
    P1 = O.locatenew("P1", l * A.x)
    P1.v2pt_theory(O, N, A)
    P2 = P1.locatenew("P2", l * B.x)
    P2.v2pt_theory(P1, N, B)
    pa, pb = me.Particle("pa", P1, m), me.Particle("pb", P2, m)
    pa.potential_energy = -m * g * P1.pos_from(O).dot(N.x)
    pb.potential_energy = -m * g * P2.pos_from(O).dot(N.x)
    lm = me.LagrangesMethod(me.Lagrangian(N, pa, pb), [q1, q2])
    lm.form_lagranges_equations()
    u1, u2 = me.dynamicsymbols("u1 u2")
    km = me.KanesMethod(N, [q1, q2], [u1, u2], kd_eqs=[q1.diff(t) - u1, q2.diff(t) - u2])
    km.kanes_equations([pa, pb], [(P1, m * g * N.x), (P2, m * g * N.x)])
    to_u = {q1.diff(t): u1, q2.diff(t): u2}
    assert sp.simplify(lm.mass_matrix.subs(to_u) - km.mass_matrix) == sp.zeros(2, 2)
    assert sp.simplify(lm.forcing.subs(to_u) - km.forcing) == sp.zeros(2, 1)


def test_vectors_match_sympy():
    """dot, cross, express, dt and dcm on a body-fixed 3-1-3 frame, against sympy's."""
    out = []
    for me in (spm, sdm):
        q1, q2, q3 = me.dynamicsymbols("q1:4")
        a, b = sp.symbols("a b")
        N = me.ReferenceFrame("N")
        B = me.ReferenceFrame("B")
        B.orient_body_fixed(N, (q1, q2, q3), "313")
        C = B.orientnew("C", "Axis", (q2, B.x))
        v = a * B.x + q1 * C.y + b * N.z
        w = q3 * C.z - a * N.x
        out.append([v.dot(w), (v ^ w).to_matrix(N), v.express(C).to_matrix(C), v.dt(N).to_matrix(B),
                    C.dcm(N), C.ang_vel_in(N).to_matrix(N), C.ang_acc_in(N).to_matrix(C),
                    (me.inertia(B, a, b, a, a) & w).to_matrix(N)])
    mats = [sp.Matrix([e]) for e in out[0]]
    dyn = sorted(set().union(*[spm.find_dynamicsymbols(m) for m in mats]), key=str)
    consts = sorted(set().union(*[m.free_symbols for m in mats]) - {spm.dynamicsymbols._t}, key=str)
    rng = random.Random(3)
    for _ in range(20):
        vals = {s: rng.uniform(-2, 2) for s in dyn + consts}
        for r, o in zip(*out):
            d = spm.msubs(sp.Matrix([r]) - sp.Matrix([o]), vals).evalf()
            assert max(abs(float(x)) for x in d) < 1e-12


def slider_pendulum(me):
    """A cart on a prismatic joint with a spring and a damper to the ground, a rod on a pin joint
    driven by a torque between cart and rod, gravity: System, joints, actuators, pathways."""
    s_, q, v, u, T = me.dynamicsymbols("s q v u T")
    m, l, g, k, c = sp.symbols("m l g k c")
    ground = me.RigidBody("ground")
    cf, cp = me.ReferenceFrame("C"), me.Point("Cp")
    cart = me.RigidBody("cart", cp, cf, m, (me.inertia(cf, 1, 1, 1), cp))
    rf, rp = me.ReferenceFrame("R"), me.Point("Rm")
    rod = me.RigidBody("rod", rp, rf, m, (me.inertia(rf, m * l**2 / 12, 0, m * l**2 / 12), rp))
    system = me.System.from_newtonian(ground)
    system.add_joints(
        me.PrismaticJoint("slider", ground, cart, coordinates=s_, speeds=v, joint_axis=ground.x),
        me.PinJoint("pin", cart, rod, coordinates=q, speeds=u, child_point=-l / 2 * rf.y, joint_axis=cf.z),
    )
    system.apply_uniform_gravity(-g * ground.y)
    path = me.LinearPathway(ground.masscenter, cart.masscenter)
    system.add_actuators(me.LinearSpring(k, path, 1), me.LinearDamper(c, path), me.TorqueActuator(T, cf.z, rod, cart))
    system.form_eoms()
    return system, [s_, q, v, u, m, l, g, k, c, T]


def test_system_with_joints_and_actuators_matches_sympy():
    ref, syms = slider_pendulum(spm)
    ours, syms2 = slider_pendulum(sdm)
    assert list(ours.q) == list(ref.q) and list(ours.u) == list(ref.u)
    f_ref = sp.lambdify(syms, [ref.mass_matrix, ref.forcing])
    f_ours = sp.lambdify(syms2, [ours.mass_matrix, ours.forcing])
    rng = random.Random(5)
    for _ in range(50):
        v = [rng.uniform(0.5, 2.0) for _ in syms]
        for a, b in zip(f_ref(*v), f_ours(*v)):
            assert np.allclose(np.array(a, dtype=float), np.array(b, dtype=float), rtol=1e-12, atol=1e-12)
    assert isinstance(ours.eom_method, sdm.KanesMethod)


def test_compile_a_system_matches_sympys_rhs():
    """symdyn.compile on the layer's System against sympy's own System's M^-1 f, lambdified."""
    ref, syms = slider_pendulum(spm)
    ours, _ = slider_pendulum(sdm)
    s_, q, v, u, m, l, g, k, c, T = syms
    values = {m: 1.3, l: 0.7, g: 9.81, k: 5.0, c: 0.2}
    sd = symdyn.compile(ours, parameters=values)
    assert sd.states == ["s", "q", "v", "u"] and sd.inputs == ["T"]
    udot = sp.lambdify([s_, q, v, u, T], (ref.mass_matrix.LUsolve(ref.forcing)).subs(values))
    rng = random.Random(9)
    for _ in range(50):
        x = [rng.uniform(0.2, 2.0) for _ in range(4)]
        torque = rng.uniform(-1, 1)
        got = sd.rhs(0.0, x, [torque])
        want = np.concatenate([x[2:], np.array(udot(*x, torque), dtype=float).ravel()])
        assert np.allclose(got, want, rtol=1e-10, atol=1e-12)
    t, X, names = sd.simulate([1.0, 0.1, 0.0, 0.0], 1.0, h=1e-3, r=[0.0])
    assert names == sd.states and np.all(np.isfinite(X))


def test_compile_a_kanes_method():
    """symdyn.compile on the layer's cart-pole gives the chapter's x' at random states."""
    km, (x, th, ux, uth, fc, ma, mb, L, izz, g) = cart_pole(sdm)
    values = {ma: 10.0, mb: 1.0, L: 0.5, izz: 0.08333, g: 9.8}
    sd = symdyn.compile(km, parameters=values)
    assert sd.states[:2] == ["x", "theta"]
    assert sd.inputs == ["F_c"]
    rng = random.Random(11)
    for _ in range(100):
        s = [rng.uniform(-3, 3) for _ in range(4)]
        F = rng.uniform(-5, 5)
        d = sd.rhs(0.0, s, [F])
        c, si = math.cos(s[1]), math.sin(s[1])
        m = np.array([[10.0 + 1.0, 0.5 * c], [0.5 * c, 0.08333 + 0.25]])
        f = np.array([F + 0.5 * si * s[3] ** 2, 9.8 * 0.5 * si])
        assert np.allclose(d, np.concatenate([s[2:], np.linalg.solve(m, f)]), rtol=1e-12, atol=1e-12)
    with pytest.raises(symdyn.ParameterError):
        symdyn.compile(km, parameters={ma: 1.0})


def test_pi_is_exact():
    """pi crosses as itself: a frame turned by pi/2 - q has cos(q) and sin(q) in its dcm, and a
    compiled model binds pi to its value."""
    me = sdm
    q, u = me.dynamicsymbols("q u")
    m, g, l = sp.symbols("m g l")
    N = me.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (sp.pi / 2 - q, N.z))
    assert B.dcm(N) == sp.Matrix([[sp.sin(q), sp.cos(q), 0], [-sp.cos(q), sp.sin(q), 0], [0, 0, 1]])
    O = me.Point("O")
    O.set_vel(N, 0)
    P = O.locatenew("P", l * B.x)
    P.v2pt_theory(O, N, B)
    km = me.KanesMethod(N, [q], [u], kd_eqs=[q.diff() - u])
    km.kanes_equations([me.Particle("p", P, m)], [(P, -m * g * N.y)])
    rhs = symdyn.compile(km, parameters={m: 2.0, g: 9.81, l: 0.5})
    # At theta = pi/2 - q from N.x, theta'' = -g cos(theta) / l, so q'' = g sin(q) / l.
    for qv in (0.0, 0.3, 1.2):
        assert np.allclose(rhs.rhs(0.0, [qv, 0.0]), [0.0, 9.81 * math.sin(qv) / 0.5], rtol=1e-13, atol=1e-12)


def test_errors():
    me = sdm
    q = me.dynamicsymbols("q")
    N, B = me.ReferenceFrame("N"), me.ReferenceFrame("B")
    with pytest.raises(ValueError):
        N.x.dot(B.x)  # not connected
    with pytest.raises(TypeError):
        N.x * N.y
    with pytest.raises(ValueError):
        me.KanesMethod(N, [sp.Symbol("q")], [sp.Symbol("u")], kd_eqs=[0])
    constrained = me.LagrangesMethod(q.diff() ** 2 - q ** 2, [q], hol_coneqs=[q - 1])
    constrained.form_lagranges_equations()
    with pytest.raises(ValueError, match="dependent coordinates"):
        constrained.linearize(op_point={q: 1})  # the dependent coordinate not named
    lm = me.LagrangesMethod(q.diff() ** 2, [q])
    lm.form_lagranges_equations()
    with pytest.raises(ValueError, match="no lagrange multipliers"):
        lm.solve_multipliers()
    with pytest.raises(NotImplementedError, match="variables"):
        me.express(N.x | N.x, N, variables=True)
    with pytest.raises(ValueError, match="not connected"):
        N.x.express(B, variables=True)
    with pytest.raises(ValueError, match="not been defined"):
        me.Point("P").vel(N)
    with pytest.raises(NotImplementedError, match="Foo"):
        B.orient(N, "Foo", [q, N.z])


# sympy's own tests, run with their imports rewritten to symdyn (``sympy_suite.py``): every test
# module's share of what sympy itself passes under the same runner. ``FLOORS`` is the number of sympy's
# passing tests that symdyn passed when it was last raised, per module (sympy 1.14, hash seed 0; 890 of 948): a
# module that falls below its floor fails here; one above it is reported, so that the floor is raised
# with the change.
FLOORS = {
    "biomechanics/test_activation.py": 42,
    "biomechanics/test_curve.py": 239,
    "biomechanics/test_mixin.py": 10,
    "biomechanics/test_musculotendon.py": 59,
    "mechanics/test_actuator.py": 108,
    "mechanics/test_body.py": 17,
    "mechanics/test_functions.py": 11,
    "mechanics/test_inertia.py": 3,
    "mechanics/test_joint.py": 25,
    "mechanics/test_jointsmethod.py": 8,
    "mechanics/test_kane.py": 9,
    "mechanics/test_kane2.py": 2,
    "mechanics/test_kane3.py": 0,
    "mechanics/test_kane4.py": 1,
    "mechanics/test_kane5.py": 2,
    "mechanics/test_lagrange.py": 6,
    "mechanics/test_lagrange2.py": 1,
    "mechanics/test_linearity_of_velocity_constraints.py": 1,
    "mechanics/test_linearize.py": 6,
    "mechanics/test_loads.py": 4,
    "mechanics/test_method.py": 1,
    "mechanics/test_models.py": 4,
    "mechanics/test_particle.py": 4,
    "mechanics/test_pathway.py": 84,
    "mechanics/test_rigidbody.py": 8,
    "mechanics/test_system.py": 5,
    "mechanics/test_system_class.py": 114,
    "mechanics/test_wrapping_geometry.py": 53,
    "vector/test_dyadic.py": 5,
    "vector/test_fieldfunctions.py": 6,
    "vector/test_frame.py": 28,
    "vector/test_functions.py": 10,
    "vector/test_output.py": 1,
    "vector/test_point.py": 22,
    "vector/test_printing.py": 12,
    "vector/test_vector.py": 10,
}


@pytest.fixture(scope="module")
def sympy_suite_table():
    return sympy_suite.measure(sympy_suite.modules())


def test_sympy_suite_no_module_falls_below_its_floor(sympy_suite_table):
    below = {m: (got, FLOORS[m]) for m, (_, got, _) in sympy_suite_table.items() if got < FLOORS.get(m, 0)}
    assert not below, f"modules below their floor (passed, floor): {below}"


def test_sympy_suite_overall_share(sympy_suite_table, capsys):
    ref = sum(r for r, _, _ in sympy_suite_table.values())
    got = sum(g for _, g, _ in sympy_suite_table.values())
    above = {m: (g, FLOORS.get(m, 0)) for m, (_, g, _) in sympy_suite_table.items() if g > FLOORS.get(m, 0)}
    with capsys.disabled():
        print(f"\nsympy's own tests: symdyn passes {got} of the {ref} sympy passes ({100 * got / ref:.1f} %)")
        if above:
            print(f"raise these floors in test_mechanics.py (passed, floor): {above}")
    assert ref > 900  # every installed module ran on sympy's side
    assert got >= 0.95 * ref, f"symdyn passes {got} of {ref}: under the 95 % the issue asks for"


def test_coordinate_variables_follow_the_frames():
    # A point at N[0] N.x + N[1] N.y seen from B, turned by q about N.z: B's variables are the rotated
    # ones (checked against the rotation written by hand).
    q = sdm.dynamicsymbols("q")
    N = sdm.ReferenceFrame("N")
    B = N.orientnew("B", "Axis", (q, N.z))
    bx = sdm.express(B[0], N, variables=True)
    assert sp.simplify(bx - (sp.cos(q) * N[0] + sp.sin(q) * N[1])) == 0
    assert N[0] != B[0] and N[0] == N.varlist[0]
    from symdyn.vector import curl, divergence, gradient

    assert divergence(N[0] * N.x + N[1] * N.y, N) == 2
    assert curl(-N[1] * N.x + N[0] * N.y, N) == 2 * N.z
    assert gradient(N[0] ** 2 + N[2], N) == 2 * N[0] * N.x + N.z


def test_auxiliary_equations_have_sympys_sign():
    # A particle sliding on the ground, its normal force N brought into evidence by an auxiliary
    # speed ua along y: by hand, F_r + F_r* for ua is N - m g (no acceleration along y).
    me = sdm
    t = me.dynamicsymbols._t
    g, m = sp.symbols("g m")
    q, u, ua, N = me.dynamicsymbols("q u ua N")
    F = me.ReferenceFrame("F")
    O = me.Point("O")
    O.set_vel(F, 0)
    P = O.locatenew("P", q * F.x)
    P.set_vel(F, u * F.x + ua * F.y)
    km = me.KanesMethod(F, [q], [u], kd_eqs=[q.diff(t) - u], u_auxiliary=[ua])
    km.kanes_equations([me.Particle("p", P, m)], [(P, (N - m * g) * F.y)])
    assert sp.simplify(km.auxiliary_eqs - sp.Matrix([N - m * g])) == sp.zeros(1, 1)


def test_auxiliary_speeds_in_velocity_constraints_project_as_in_sympy():
    # A particle whose y speed is dependent (u2 = u1 + sqrt(2) ua through the constraint) with an
    # auxiliary speed ua along (x - y)/sqrt(2) that the constraint names: the auxiliary equation takes
    # the dependent speed's row through C_a = sqrt(2), checked against sympy's own KanesMethod.
    out = []
    for me in (spm, sdm):
        t = me.dynamicsymbols._t
        g, m = sp.symbols("g m")
        q1, q2, u1, u2, ua, R = me.dynamicsymbols("q1 q2 u1 u2 ua R")
        F = me.ReferenceFrame("F")
        O = me.Point("O")
        O.set_vel(F, 0)
        n = (F.x - F.y) / sp.sqrt(2)
        P = O.locatenew("P", q1 * F.x + q2 * F.y)
        P.set_vel(F, u1 * F.x + u2 * F.y + ua * n)
        v = P.vel(F)
        km = me.KanesMethod(F, [q1, q2], [u1], kd_eqs=[q1.diff(t) - u1, q2.diff(t) - u2], u_dependent=[u2],
                            velocity_constraints=[v.dot(F.y) - v.dot(F.x)], u_auxiliary=[ua])
        fr, frstar = km.kanes_equations([me.Particle("p", P, m)], [(P, -m * g * F.y + R * n)])
        out.append((sp.Matrix(fr), sp.Matrix(frstar), km.auxiliary_eqs))
    for a, b in zip(*out):
        assert sp.simplify(a - b) == sp.zeros(*a.shape)
    # By hand: the auxiliary direction with the dependent speed's share is (x + y)/sqrt(2), so the
    # auxiliary equation is (R n - m g y - m a) . (x + y)/sqrt(2) = -m g/sqrt(2) - m (u1' + u2')/sqrt(2).
    u1, u2 = sdm.dynamicsymbols("u1 u2")
    g, m = sp.symbols("g m")
    hand = -(m * g + m * (u1.diff() + u2.diff())) / sp.sqrt(2)
    assert sp.simplify(out[1][2][0] - hand) == 0
