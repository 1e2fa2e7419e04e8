"""symdyn.mechanics's Linearizer against two independent references: sympy's own Linearizer on the
same scripts, and finite differences of the compiled state derivative."""

import numpy as np
import pytest
import sympy as sp
import sympy.physics.mechanics as spm

import symdyn
import symdyn.mechanics as sdm

from test_mechanics import cart_pole


def joints_system(me):
    """A double pendulum on pin joints with a spring, a damper and a torque actuator."""
    q1, q2, u1, u2, T = me.dynamicsymbols("q1 q2 u1 u2 T")
    l1, l2, m1, m2, g, k, c = sp.symbols("l1 l2 m1 m2 g k c")
    ground = me.RigidBody("ground")
    link1 = me.RigidBody("link1", mass=m1)
    link1.central_inertia = me.inertia(link1.frame, 0, 0, m1 * l1**2 / 12)
    link2 = me.RigidBody("link2", mass=m2)
    link2.central_inertia = me.inertia(link2.frame, 0, 0, m2 * l2**2 / 12)
    j1 = me.PinJoint("J1", ground, link1, q1, u1, child_point=l1 / 2 * link1.frame.x, joint_axis=ground.frame.z)
    j2 = me.PinJoint("J2", link1, link2, q2, u2, parent_point=-l1 / 2 * link1.frame.x,
                     child_point=l2 / 2 * link2.frame.x, joint_axis=link1.frame.z)
    system = me.System.from_newtonian(ground)
    system.add_joints(j1, j2)
    system.apply_uniform_gravity(-g * ground.frame.y)
    path = me.LinearPathway(ground.masscenter, link2.masscenter)
    system.add_actuators(me.LinearSpring(k, path), me.LinearDamper(c, path),
                         me.TorqueActuator(T, ground.frame.z, link1, ground))
    system.form_eoms()
    values = {l1: 1.0, l2: 0.8, m1: 1.2, m2: 0.7, g: 9.81, k: 10.0, c: 0.5}
    return system, (q1, q2, u1, u2, T), values


def numbers(m, values):
    return np.array(m.subs(values).tolist(), dtype=float)


@pytest.mark.parametrize("op", [{"q1": 0.1, "q2": 0.2}, {"q1": -0.7, "q2": 1.3}])
def test_a_joints_system_linearizes_as_sympy_does(op):
    results = []
    for me in (spm, sdm):
        system, (q1, q2, u1, u2, T), values = joints_system(me)
        point = {q1: op["q1"], q2: op["q2"], u1: 0, u2: 0, T: 0}
        point.update({x.diff(): 0 for x in (q1, q2, u1, u2)})
        A, B, r = system.eom_method.linearize(A_and_B=True, op_point=point)
        M, A_, B_, _ = system.eom_method.linearize(op_point=point)
        results.append((numbers(A, values), numbers(B, values), numbers(M, values), numbers(A_, values),
                        numbers(B_, values), [str(x) for x in r]))
    (a0, b0, m0, am0, bm0, r0), (a1, b1, m1, am1, bm1, r1) = results
    assert r0 == r1 == ["T(t)"]
    for x, y in ((a0, a1), (b0, b1), (m0, m1), (am0, am1), (bm0, bm1)):
        assert np.abs(x - y).max() < 1e-10


def test_an_equilibrium_linearization_is_the_jacobian_of_the_compiled_state_derivative():
    km, (x, th, ux, uth, fc, ma, mb, L, izz, g) = cart_pole(sdm)
    values = {ma: 1.0, mb: 0.4, L: 0.6, izz: 0.05, g: 9.81}
    A, B, r = km.linearize(A_and_B=True, op_point={x: 0.3, th: 0, ux: 0, uth: 0, fc: 0})
    A, B = numbers(A, values), numbers(B, values)
    compiled = symdyn.compile(km, parameters=values)
    x0, h = np.array([0.3, 0.0, 0.0, 0.0]), 1e-6
    fd = np.array([(compiled.rhs(0, x0 + h * e, [0.0]) - compiled.rhs(0, x0 - h * e, [0.0])) / (2 * h)
                   for e in np.eye(4)]).T
    fd_b = ((compiled.rhs(0, x0, [h]) - compiled.rhs(0, x0, [-h])) / (2 * h)).reshape(4, 1)
    assert np.abs(A - fd).max() < 1e-7 and np.abs(B - fd_b).max() < 1e-7


def test_lagranges_method_linearizes_as_sympy_does():
    out = []
    for me in (spm, sdm):
        q, F = me.dynamicsymbols("q F")
        m, g, L = sp.symbols("m g L")
        N = me.ReferenceFrame("N")
        O = me.Point("O")
        O.set_vel(N, 0)
        A = N.orientnew("A", "Axis", (q, N.z))
        P = O.locatenew("P", L * A.x)
        P.v2pt_theory(O, N, A)
        pa = me.Particle("pa", P, m)
        pa.potential_energy = -m * g * L * sp.cos(q)
        lm = me.LagrangesMethod(me.Lagrangian(N, pa), [q], forcelist=[(P, F * A.y)], frame=N)
        lm.form_lagranges_equations()
        t = me.dynamicsymbols._t
        point = {q: 0.4, q.diff(t): 0.0, q.diff(t, 2): 0.0, F: 0}
        res = lm.linearize(q_ind=[q], qd_ind=[q.diff(t)], op_point=point, A_and_B=True)
        out.append(numbers(res[0], {m: 2.0, g: 9.81, L: 0.5}))
    # A of x = [q; q'] (sympy 1.14 finds no input in this forcing: only A is compared).
    assert out[0].shape == out[1].shape == (2, 2) and np.abs(out[0] - out[1]).max() < 1e-12


def test_a_float_zero_reads_as_sympys_zero():
    km, (x, th, ux, uth, fc, *_rest) = cart_pole(sdm)
    A, B, r = km.linearize(A_and_B=True, op_point={x: 0, th: 0.3, ux: 0.0, uth: 0, fc: 0})
    assert A[2, 0] == 0 and A[2, 0] is sp.S.Zero


def nonminimal_pendulum(me, given_acceleration):
    """sympy's non-minimal pendulum: the mass's x and y as coordinates, its length a configuration
    constraint and the radial velocity a velocity constraint (x and its speed dependent)."""
    q1, q2, u1, u2 = me.dynamicsymbols("q1 q2 u1 u2")
    L, m, g = sp.symbols("L m g")
    t = me.dynamicsymbols._t
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    A = N.orientnew("A", "axis", [sp.atan(q2 / q1), N.z])
    P = O.locatenew("P", q1 * N.x + q2 * N.y)
    P.set_vel(N, u1 * N.x + u2 * N.y)
    f_c = sp.Matrix([sp.sqrt(q1**2 + q2**2) - L])
    f_v = sp.Matrix([P.vel(N).express(A).dot(A.x)])
    extra = {"acceleration_constraints": f_v.diff(t)} if given_acceleration else {}
    km = me.KanesMethod(N, q_ind=[q2], u_ind=[u2], q_dependent=[q1], u_dependent=[u1],
                        configuration_constraints=f_c, velocity_constraints=f_v,
                        kd_eqs=[q1.diff(t) - u1, q2.diff(t) - u2], **extra)
    km.kanes_equations([me.Particle("pP", P, m)], [(P, m * g * N.x)])
    return km, (q1, q2, u1, u2, L, m, g)


@pytest.mark.parametrize("given_acceleration", [False, True])
def test_a_constrained_kane_system_linearizes_as_sympy_does_away_from_equilibrium(given_acceleration):
    # A swinging state (not an equilibrium, so the rates u' stay in A): the constraint map through
    # the dependent coordinate and speed is exercised in full.
    results = []
    for me in (spm, sdm):
        km, (q1, q2, u1, u2, L, m, g) = nonminimal_pendulum(me, given_acceleration)
        th, w, Lv = 0.4, 0.9, 1.3
        t = me.dynamicsymbols._t
        op = {q1: L * sp.cos(th), q2: L * sp.sin(th), u1: -L * w * sp.sin(th), u2: L * w * sp.cos(th),
              u1.diff(t): 0.2, u2.diff(t): -0.3}
        A, B, r = km.linearize(op_point=op, A_and_B=True)
        M, A_, B_, _ = km.linearize(op_point=op)
        vals = {L: Lv, m: 0.8, g: 9.81}
        results.append((numbers(A, vals), numbers(M, vals), numbers(A_, vals), B.shape, list(r)))
    (a0, m0, am0, b0, r0), (a1, m1, am1, b1, r1) = results
    assert a0.shape == a1.shape == (2, 2) and m0.shape == m1.shape == (4, 4) and am0.shape == am1.shape == (4, 2)
    assert b0 == b1 == (0, 0) and r0 == r1 == []
    for x, y in ((a0, a1), (m0, m1), (am0, am1)):
        assert np.abs(x - y).max() < 1e-10


def test_a_lagrange_system_with_a_multiplier_linearizes_as_sympy_does():
    results = []
    for me in (spm, sdm):
        q1, q2 = me.dynamicsymbols("q1:3")
        t = me.dynamicsymbols._t
        L, m, g = sp.symbols("L m g")
        N = me.ReferenceFrame("N")
        O = me.Point("O")
        O.set_vel(N, 0)
        P = O.locatenew("P", q1 * N.x + q2 * N.y)
        P.set_vel(N, P.pos_from(O).dt(N))
        lag = me.Lagrangian(N, me.Particle("pP", P, m))
        lm = me.LagrangesMethod(lag, [q1, q2], hol_coneqs=[q1**2 + q2**2 - L**2], forcelist=[(P, m * g * N.x)],
                                frame=N)
        lm.form_lagranges_equations()
        th = 0.5
        op = {q1: L * sp.cos(th), q2: L * sp.sin(th), q1.diff(t): 0, q2.diff(t): 0,
              q1.diff(t, 2): 0, q2.diff(t, 2): 0}
        op.update(lm.solve_multipliers(op_point=op))
        A, B, r = lm.linearize([q2], [q2.diff(t)], [q1], [q1.diff(t)], op_point=op, A_and_B=True)
        M, A_, B_, _ = lm.linearize([q2], [q2.diff(t)], [q1], [q1.diff(t)], op_point=op)
        vals = {L: 1.1, m: 0.7, g: 9.81}
        results.append((numbers(A, vals), numbers(M, vals), numbers(A_, vals)))
    for x, y in zip(*results):
        assert x.shape == y.shape
        assert np.abs(x - y).max() < 1e-10


def test_a_singular_constraint_jacobian_is_refused_by_name():
    km, (q1, q2, u1, u2, L, m, g) = nonminimal_pendulum(sdm, False)
    # At q1 = 0 the length constraint does not fix q1 to first order: its Jacobian in q1 vanishes.
    with pytest.raises(ValueError, match="singular"):
        km.linearize(op_point={q1: 0, q2: L, u1: 0, u2: 0}, A_and_B=True)
