"""sympy.physics.mechanics on the n-link pendulum on a cart, as symdyn::models::n_pendulum_cart builds it.

Rod i is frame B_i, B_{i-1} rotated by -q_i about n_z (relative angles, all zero upright); joint points
P_i = P_{i-1} + l_i b_i,y; mass centers at mid-rod; central inertia m_i l_i^2 / 12 about b_x and b_z; the
cart a particle of mass m_A at x n_x with the force F n_x; gravity -g n_y. Speeds u = q'.

Usage: python compare/sympy_nlink.py [--linearize] [--derive-only] 1 2 4 6 8 10
Each n runs in a fresh process; prints the Kane derivation seconds (model building included) and the
count_ops of the (n+1)^2 entries of M and the n+1 of f, before and after sympy's cse.
"""

import subprocess
import sys
import time


def derive(n):
    import sympy as sm
    import sympy.physics.mechanics as me

    t0 = time.perf_counter()
    x = me.dynamicsymbols("x")
    q = list(me.dynamicsymbols(f"q1:{n + 1}"))
    u = list(me.dynamicsymbols(f"u0:{n + 1}"))
    f_in = me.dynamicsymbols("F")
    m_a, g = sm.symbols("m_A g")
    m = sm.symbols(f"m1:{n + 1}")
    lengths = sm.symbols(f"l1:{n + 1}")
    frame_n = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame_n, 0)
    cart = origin.locatenew("A", x * frame_n.x)
    cart.set_vel(frame_n, x.diff() * frame_n.x)
    bodies = [me.Particle("Pa", cart, m_a)]
    loads = [(cart, f_in * frame_n.x - m_a * g * frame_n.y)]
    parent, joint = frame_n, cart
    for i in range(n):
        rod = parent.orientnew(f"B{i + 1}", "Axis", (-q[i], frame_n.z))
        center = joint.locatenew(f"G{i + 1}", lengths[i] / 2 * rod.y)
        center.v2pt_theory(joint, frame_n, rod)
        tip = joint.locatenew(f"P{i + 1}", lengths[i] * rod.y)
        tip.v2pt_theory(joint, frame_n, rod)
        izz = m[i] * lengths[i] ** 2 / 12
        bodies.append(me.RigidBody(f"R{i + 1}", center, rod, m[i], (me.inertia(rod, izz, 0, izz), center)))
        loads.append((center, -m[i] * g * frame_n.y))
        parent, joint = rod, tip
    coords = [x] + q
    kane = me.KanesMethod(frame_n, q_ind=coords, u_ind=u, kd_eqs=[c.diff() - s for c, s in zip(coords, u)])
    kane.kanes_equations(bodies, loads)
    mass, forcing = kane.mass_matrix, kane.forcing
    seconds = time.perf_counter() - t0
    if DERIVE_ONLY:
        print(f"sympy_nlink n={n} kane_s={seconds:.4f}", flush=True)
        return
    entries = list(mass) + list(forcing)
    before = sum(sm.count_ops(e) for e in entries)
    replacements, reduced = sm.cse(entries)
    after = sum(sm.count_ops(r) for _, r in replacements) + sum(sm.count_ops(e) for e in reduced)
    print(f"sympy_nlink n={n} kane_s={seconds:.4f} ops={before} ops_after_cse={after}", flush=True)
    if LINEARIZE:
        # Upright, at rest, F = 0: A and B with the operating point substituted, then numbers.
        op = {c: 0 for c in coords}
        op.update({s: 0 for s in u})
        op.update({c.diff(): 0 for c in coords})
        t0 = time.perf_counter()
        a, b, _ = kane.linearize(A_and_B=True, op_point=op, linear_solver="LU")
        values = {m_a: 10.0, g: 9.81, **{mi: 1.0 for mi in m}, **{li: 1.0 for li in lengths}}
        a_num = sm.Matrix(a).subs(values).evalf()
        lin_s = time.perf_counter() - t0
        print(f"sympy_linearize n={n} seconds={lin_s:.4f} A[1,1]={float(a_num[n + 2, 1]) if n > 0 else 0:.9f}", flush=True)


LINEARIZE = "--linearize" in sys.argv
# Only the derivation's time (no count_ops or cse after it): for the largest n sympy finishes.
DERIVE_ONLY = "--derive-only" in sys.argv

if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a not in ("--linearize", "--derive-only")]
    if len(args) == 2 and args[0] == "--one":
        derive(int(args[1]))
    else:
        extra = (["--linearize"] if LINEARIZE else []) + (["--derive-only"] if DERIVE_ONLY else [])
        for arg in args or ["1", "2", "4"]:
            subprocess.run([sys.executable, __file__, "--one", arg, *extra], check=True, timeout=600)
