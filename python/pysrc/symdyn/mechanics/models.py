"""The example systems sympy.physics.mechanics.models names, built on symdyn.mechanics and formed by
Kane's method: masses in series with springs and dampers, and an n-link pendulum on a cart. (The
crate's own models, compiled, are ``symdyn.models``.)"""

import sympy as sp
from sympy.physics.vector import dynamicsymbols

from ..vector.frame import ReferenceFrame
from ..vector.point import Point
from .kane import KanesMethod
from .particle import Particle


def multi_mass_spring_damper(n=1, apply_gravity=False, apply_external_forces=False):
    """``n`` masses in a column along ``N.x``, each hung from the one before (the first from a fixed
    point) by a spring ``k_i`` and a damper ``c_i``: coordinate ``x_i`` is mass ``i``'s displacement
    from the one before, ``v_i`` its rate. Gravity ``g`` acts along ``N.x``; external forces ``f_i`` on
    each mass. Returns the ``KanesMethod`` with its equations formed."""
    mass = sp.symbols(f"m:{n}")
    stiffness = sp.symbols(f"k:{n}")
    damping = sp.symbols(f"c:{n}")
    g = sp.symbols("g")
    x, v, f = (list(dynamicsymbols(f"{name}:{n}")) for name in ("x", "v", "f"))
    ceiling = ReferenceFrame("N")
    origin = Point("origin")
    origin.set_vel(ceiling, 0)
    points, bodies, loads, kd = [], [], [], []
    previous = origin
    for i in range(n):
        p = previous.locatenew(f"P{i}", x[i] * ceiling.x)
        p.set_vel(ceiling, sum(v[j] for j in range(i + 1)) * ceiling.x)
        points.append(p)
        bodies.append(Particle(f"mass{i}", p, mass[i]))
        kd.append(x[i].diff() - v[i])
        force = (-stiffness[i] * x[i] - damping[i] * v[i]) * ceiling.x
        loads.append((p, force))
        if i > 0:
            loads.append((previous, -force))
        if apply_gravity:
            loads.append((p, mass[i] * g * ceiling.x))
        if apply_external_forces:
            loads.append((p, f[i] * ceiling.x))
        previous = p
    km = KanesMethod(ceiling, q_ind=x, u_ind=v, kd_eqs=kd)
    km.kanes_equations(bodies, loads)
    return km


def n_link_pendulum_on_cart(n=1, cart_force=True, joint_torques=False):
    """A cart of mass ``m0`` on ``N.x`` (coordinate ``q0``) carrying ``n`` massless links of lengths
    ``l0 .. l(n-1)``, each with a point mass ``m1 .. mn`` at its end; link ``i``'s angle ``q_i`` is
    measured from upright (``N.y``, positive about ``N.z``), gravity ``g`` acts along ``-N.y``. ``F``
    pushes the cart; ``T_i`` turns link ``i`` against the one before. Speeds ``u_i`` are the angles'
    rates. Returns the ``KanesMethod`` with its equations formed."""
    if n <= 0:
        raise ValueError("The number of links must be a positive integer.")
    q, u = list(dynamicsymbols(f"q:{n + 1}")), list(dynamicsymbols(f"u:{n + 1}"))
    if joint_torques:
        torques = list(dynamicsymbols(f"T1:{n + 1}"))
    mass = sp.symbols(f"m:{n + 1}")
    length = sp.symbols(f"l:{n}")
    g, t = sp.symbols("g"), dynamicsymbols._t
    frame = ReferenceFrame("I")
    origin = Point("O")
    origin.set_vel(frame, 0)
    cart = Point("P0")
    cart.set_pos(origin, q[0] * frame.x)
    cart.set_vel(frame, u[0] * frame.x)
    bodies = [Particle("Pa0", cart, mass[0])]
    loads = [(cart, -mass[0] * g * frame.y)]
    if cart_force:
        loads.append((cart, dynamicsymbols("F") * frame.x))
    kd = [q[0].diff(t) - u[0]]
    frames = [frame]
    previous = cart
    for i in range(1, n + 1):
        link = frame.orientnew(f"A{i}", "Axis", [q[i], frame.z])
        link.set_ang_vel(frame, u[i] * frame.z)
        frames.append(link)
        p = previous.locatenew(f"P{i}", length[i - 1] * link.y)
        p.v2pt_theory(previous, frame, link)
        bodies.append(Particle(f"Pa{i}", p, mass[i]))
        loads.append((p, -mass[i] * g * frame.y))
        if joint_torques:
            loads.append((link, torques[i - 1] * frame.z))
            if i > 1:
                loads.append((frames[i - 1], -torques[i - 1] * frame.z))
        kd.append(q[i].diff(t) - u[i])
        previous = p
    km = KanesMethod(frame, q_ind=list(q), u_ind=list(u), kd_eqs=kd)
    km.kanes_equations(bodies, loads)
    return km
