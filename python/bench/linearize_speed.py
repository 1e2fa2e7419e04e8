"""Linearizing a ``System`` built from joints and actuators, on sympy and on symdyn.mechanics: the same
script, its ``me`` bound to each backend, each in a fresh process (no shared caches).

Two models (written for sympy 1.14's modern API):

- ``pendulum_spring``: a double pendulum on pin joints with a spring and a damper from the ground to
  the second link's mass centre and a torque actuator on the first joint;
- ``cart_double_pendulum``: a cart on a prismatic joint with a double pendulum on pin joints, a force
  actuator on the cart and a torque actuator at the first hinge (``TorqueActuator.at_pin_joint``);
- ``four_bar``: a constrained one, a planar four-bar of three links on pin joints whose loop is closed by
  two holonomic constraints (the coupler's and the rocker's angles dependent), under gravity with a
  torque on the crank; linearized over the independent crank angle and speed at a configuration that
  closes the loop (found by Newton's method).

Timed: building the system and ``form_eoms()`` (``eoms_s``), and
``system.eom_method.linearize(A_and_B=True, op_point=...)`` (``linearize_s``), best of ``--repeat``
fresh processes. Each run's A and B, with numbers for the constants, are checked against the other
backend's to 1e-9.

    python python/bench/linearize_speed.py [--repeat 3]

prints ``linearize model=<> backend=<sympy|symdyn> eoms_s=<> linearize_s=<>`` per model and backend,
then the ratio.
"""

import argparse
import json
import subprocess
import sys

WORKER = r'''
import json, sys, time
import sympy as sm
backend, model = sys.argv[1], sys.argv[2]
if backend == "symdyn":
    import symdyn.mechanics as me
else:
    import sympy.physics.mechanics as me

def pendulum_spring():
    q1, q2, u1, u2, T = me.dynamicsymbols("q1 q2 u1 u2 T")
    l1, l2, m1, m2, g, k, c = sm.symbols("l1 l2 m1 m2 g k c")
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
    op = {q1: 0.1, q2: 0.2, u1: 0, u2: 0, T: 0}
    op.update({x.diff(): 0 for x in (q1, q2, u1, u2)})
    return system, op, {l1: 1, l2: 1, m1: 1, m2: 1, g: 9.81, k: 10, c: 1}

def cart_double_pendulum():
    q1, q2, q3, u1, u2, u3 = me.dynamicsymbols("q1:4 u1:4")
    F, T = me.dynamicsymbols("F T")
    l1, l2, m0, m1, m2, g = sm.symbols("l1 l2 m0 m1 m2 g")
    rail = me.RigidBody("rail")
    cart = me.RigidBody("cart", mass=m0)
    link1 = me.RigidBody("link1", mass=m1)
    link1.central_inertia = me.inertia(link1.frame, m1 * l1**2 / 12, 0, m1 * l1**2 / 12)
    link2 = me.RigidBody("link2", mass=m2)
    link2.central_inertia = me.inertia(link2.frame, m2 * l2**2 / 12, 0, m2 * l2**2 / 12)
    slider = me.PrismaticJoint("slider", rail, cart, q1, u1, joint_axis=rail.frame.x)
    hinge1 = me.PinJoint("hinge1", cart, link1, q2, u2, child_point=-l1 / 2 * link1.frame.y,
                         joint_axis=cart.frame.z)
    hinge2 = me.PinJoint("hinge2", link1, link2, q3, u3, parent_point=l1 / 2 * link1.frame.y,
                         child_point=-l2 / 2 * link2.frame.y, joint_axis=link1.frame.z)
    system = me.System.from_newtonian(rail)
    system.add_joints(slider, hinge1, hinge2)
    system.apply_uniform_gravity(-g * rail.frame.y)
    system.add_actuators(me.ForceActuator(F, me.LinearPathway(rail.masscenter, cart.masscenter)),
                         me.TorqueActuator.at_pin_joint(T, hinge1))
    op = {q1: 0.5, q2: 0, q3: 0, u1: 0, u2: 0, u3: 0, F: 0, T: 0}
    op.update({x.diff(): 0 for x in (q1, q2, q3, u1, u2, u3)})
    return system, op, {l1: 1, l2: 1, m0: 2, m1: 1, m2: 1, g: 9.81}

def four_bar():
    import math
    q1, q2, q3, u1, u2, u3, T = me.dynamicsymbols("q1:4 u1:4 T")
    g = sm.symbols("g")
    l0, l1, l2, l3 = 1.2, 0.4, 1.0, 0.8
    ground = me.RigidBody("ground")
    links = []
    for name, length in (("crank", l1), ("coupler", l2), ("rocker", l3)):
        b = me.RigidBody(name, mass=length)
        b.central_inertia = me.inertia(b.frame, 0, 0, length**3 / 12)
        links.append(b)
    crank, coupler, rocker = links
    j1 = me.PinJoint("J1", ground, crank, q1, u1, child_point=-l1 / 2 * crank.frame.x, joint_axis=ground.frame.z)
    j2 = me.PinJoint("J2", crank, coupler, q2, u2, parent_point=l1 / 2 * crank.frame.x,
                     child_point=-l2 / 2 * coupler.frame.x, joint_axis=crank.frame.z)
    j3 = me.PinJoint("J3", coupler, rocker, q3, u3, parent_point=l2 / 2 * coupler.frame.x,
                     child_point=-l3 / 2 * rocker.frame.x, joint_axis=coupler.frame.z)
    system = me.System.from_newtonian(ground)
    system.add_joints(j1, j2, j3)
    end = rocker.masscenter.locatenew("end", l3 / 2 * rocker.frame.x)
    gap = end.pos_from(ground.masscenter) - l0 * ground.frame.x
    system.add_holonomic_constraints(gap.dot(ground.frame.x), gap.dot(ground.frame.y))
    system.q_ind, system.q_dep = [q1], [q2, q3]
    system.u_ind, system.u_dep = [u1], [u2, u3]
    system.apply_uniform_gravity(-g * ground.frame.y)
    system.add_actuators(me.TorqueActuator(T, ground.frame.z, crank, ground))
    # The loop closed at crank angle 0.5 (Newton's method on the two closure equations).
    a1, a2, a3 = 0.5, -0.6, -1.6
    for _ in range(50):
        s12, s123 = a1 + a2, a1 + a2 + a3
        fx = l1 * math.cos(a1) + l2 * math.cos(s12) + l3 * math.cos(s123) - l0
        fy = l1 * math.sin(a1) + l2 * math.sin(s12) + l3 * math.sin(s123)
        j = [[-l2 * math.sin(s12) - l3 * math.sin(s123), -l3 * math.sin(s123)],
             [l2 * math.cos(s12) + l3 * math.cos(s123), l3 * math.cos(s123)]]
        det = j[0][0] * j[1][1] - j[0][1] * j[1][0]
        a2 -= (j[1][1] * fx - j[0][1] * fy) / det
        a3 -= (-j[1][0] * fx + j[0][0] * fy) / det
    op = {q1: a1, q2: a2, q3: a3, u1: 0, u2: 0, u3: 0, T: 0}
    op.update({x.diff(): 0 for x in (u1, u2, u3)})
    return system, op, {g: 9.81}

t0 = time.perf_counter()
system, op, values = {"pendulum_spring": pendulum_spring, "cart_double_pendulum": cart_double_pendulum,
                      "four_bar": four_bar}[model]()
system.validate_system()
system.form_eoms()
t1 = time.perf_counter()
# On the four-bar sympy's default LU stops at a round-off pivot (an entry 5.6e-17 that is exactly zero
# at the closed loop) and calls the matrix singular: sympy gets Gauss-Jordan there (symdyn's own
# elimination pivots on magnitude either way and ignores the option).
kw = {"linear_solver": "GJ"} if model == "four_bar" else {}
A, B, r = system.eom_method.linearize(A_and_B=True, op_point=op, **kw)
t2 = time.perf_counter()
num = lambda m: [[float(x) for x in row] for row in m.subs(values).tolist()]
print(json.dumps({"eoms_s": t1 - t0, "linearize_s": t2 - t1, "A": num(A), "B": num(B), "r": [str(x) for x in r]}))
'''


def run(backend, model):
    out = subprocess.run([sys.executable, "-c", WORKER, backend, model], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    for model in ("pendulum_spring", "cart_double_pendulum", "four_bar"):
        best = {}
        for backend in ("sympy", "symdyn"):
            runs = [run(backend, model) for _ in range(args.repeat)]
            best[backend] = min(runs, key=lambda d: d["linearize_s"])
            b = best[backend]
            print(f"linearize model={model} backend={backend} eoms_s={min(d['eoms_s'] for d in runs):.4f} "
                  f"linearize_s={b['linearize_s']:.4f}", flush=True)
        a, b = best["sympy"], best["symdyn"]
        worst = max(abs(x - y) for k in ("A", "B") for ra, rb in zip(a[k], b[k]) for x, y in zip(ra, rb))
        if a["r"] != b["r"] or worst > 1e-9:
            raise SystemExit(f"{model}: the backends disagree (inputs {a['r']} / {b['r']}, largest difference {worst})")
        print(f"# {model}: A and B agree to {worst:.1e}; linearize {a['linearize_s'] / b['linearize_s']:.0f}x "
              f"sympy's, eoms {a['eoms_s'] / b['eoms_s']:.0f}x", flush=True)


if __name__ == "__main__":
    main()
