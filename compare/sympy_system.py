"""The three-link spatial arm of `symdyn::models::spatial_arm`, built with sympy.physics.mechanics'
joints, System, actuators and pathways (sympy >= 1.13), timed from definition to `form_eoms()` and to
the mass matrix and forcing; then x' at a fixed state, to check the two engines agree.

    python3 compare/sympy_system.py            # or target/compare-venv/bin/python (bash compare/venv.sh)
"""
import sys
import time

import sympy as sm
import sympy.physics.mechanics as me


def build():
    q = me.dynamicsymbols("q1:4")
    u = me.dynamicsymbols("u1:4")
    torques = me.dynamicsymbols("T1:4")
    m1, m2, m3, l1, l2, l3, g, k, l0, c, d = sm.symbols("m1 m2 m3 l1 l2 l3 g k L0 c d")
    ground = me.RigidBody("ground")
    links = [me.RigidBody(f"link{i + 1}", mass=m) for i, m in enumerate((m1, m2, m3))]
    rod = lambda m, l: m * l**2 / 12
    links[0].inertia = (me.inertia(links[0].frame, rod(m1, l1), rod(m1, l1), 0), links[0].masscenter)
    links[1].inertia = (me.inertia(links[1].frame, 0, rod(m2, l2), rod(m2, l2)), links[1].masscenter)
    links[2].inertia = (me.inertia(links[2].frame, 0, rod(m3, l3), rod(m3, l3)), links[2].masscenter)
    a, b, e = links
    base = me.PinJoint("base", ground, a, coordinates=q[0], speeds=u[0],
                       child_point=-l1 / 2 * a.frame.z, joint_axis=ground.frame.z)
    shoulder = me.PinJoint("shoulder", a, b, coordinates=q[1], speeds=u[1], parent_point=l1 / 2 * a.frame.z,
                           child_point=-l2 / 2 * b.frame.x, joint_axis=a.frame.y)
    elbow = me.PinJoint("elbow", b, e, coordinates=q[2], speeds=u[2], parent_point=l2 / 2 * b.frame.x,
                        child_point=-l3 / 2 * e.frame.x, joint_axis=b.frame.y)
    system = me.System.from_newtonian(ground)
    system.add_joints(base, shoulder, elbow)
    tip = e.masscenter.locatenew("tip", l3 / 2 * e.frame.x)
    tip.v2pt_theory(e.masscenter, ground.frame, e.frame)
    anchor = ground.masscenter.locatenew("G", d * ground.frame.x)
    anchor.set_vel(ground.frame, 0)
    path = me.LinearPathway(anchor, tip)
    system.add_actuators(me.LinearSpring(k, path, l0), me.LinearDamper(c, path))
    for joint, torque, parent, child in ((base, torques[0], ground, a), (shoulder, torques[1], a, b),
                                         (elbow, torques[2], b, e)):
        system.add_actuators(me.TorqueActuator(torque, joint.joint_axis, child, parent))
    system.apply_uniform_gravity(-g * ground.frame.z)
    return system, q, u, torques, (m1, m2, m3, l1, l2, l3, g, k, l0, c, d)


def main():
    t0 = time.perf_counter()
    system, q, u, torques, consts = build()
    t1 = time.perf_counter()
    system.form_eoms()
    t2 = time.perf_counter()
    mm, ff = system.mass_matrix_full, system.forcing_full
    t3 = time.perf_counter()
    print(f"sympy {sm.__version__}: definition {1e3 * (t1 - t0):.1f} ms, form_eoms {1e3 * (t2 - t1):.1f} ms, "
          f"mass_matrix_full and forcing_full {1e3 * (t3 - t2):.1f} ms, total {t3 - t0:.3f} s")
    values = dict(zip(consts, (1.0, 0.8, 0.5, 0.4, 0.5, 0.4, 9.81, 20.0, 0.3, 0.5, 0.6)))
    state = dict(zip(list(q) + list(u), (0.3, -0.4, 0.7, 0.5, -0.2, 0.9)))
    state.update(dict(zip(torques, (0.1, -0.2, 0.05))))
    sub = {**values, **state}
    xdot = sm.Matrix(mm.subs(sub)).LUsolve(sm.Matrix(ff.subs(sub)))
    print("x' at q = (0.3, -0.4, 0.7), u = (0.5, -0.2, 0.9), T = (0.1, -0.2, 0.05):")
    print(", ".join(f"{float(v):.15e}" for v in xdot))
    return 0


if __name__ == "__main__":
    sys.exit(main())
