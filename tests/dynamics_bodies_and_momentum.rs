//! Rigid bodies from inertia about another point, and the system's energy and momenta, against hand
//! derivations for the cart-pole.

use symdyn::dynamics::{Body, ModelBuilder, RigidBody, kane};
use symdyn::kinematics::{Dyadic, Frame, Point};
use symdyn::models::cart_pole;
use symdyn::symbolic::{Expr, Symbol};

#[test]
fn inertia_about_the_pivot_converts_to_the_mass_center() {
    // A thin rod of length l about its end has I = m l^2 / 3; about its middle, m l^2 / 12.
    let n = Frame::newtonian("N");
    let q = Symbol::coordinate("q");
    let b = n.orient_axis("B", &n.z(), &q.expr()).unwrap();
    let (m, l) = (Symbol::constant("m").expr(), Symbol::constant("l").expr());
    let o = Point::fixed_in("O", &n);
    let g = o.locate("G", b.x() * (&l / 2));
    let about_end = &m * l.powi(2) / 3;
    let i_end =
        Dyadic::inertia(&b, [Expr::zero(), about_end.clone(), about_end, Expr::zero(), Expr::zero(), Expr::zero()]);
    let rod = RigidBody::with_inertia_about("rod", &b, &g, m.clone(), i_end, &o).unwrap();
    let central = rod.inertia.to_matrix(&b).unwrap();
    assert_eq!(central[(2, 2)].expand().unwrap(), &m * l.powi(2) / 12);
    assert_eq!(central[(1, 1)].expand().unwrap(), &m * l.powi(2) / 12);
    assert!(central[(0, 0)].expand().unwrap().is_zero());
    // The rod as a compound pendulum about O: (m l^2 / 3) q'' = torque; here without gravity, M = m l^2 / 3.
    let model = ModelBuilder::new(&n).coordinates(&[q]).body(Body::Rigid(rod)).build().unwrap();
    let eom = kane(&model).unwrap();
    assert_eq!(eom.mass_matrix()[(0, 0)].expand().unwrap(), &m * l.powi(2) / 3);
}

#[test]
fn cart_pole_momenta_and_energy() {
    let cp = cart_pole();
    let (m_a, m_b, l, izz, g) = (cp.m_a.expr(), cp.m_b.expr(), cp.l.expr(), cp.i_zz.expr(), cp.g.expr());
    let (th, xd, thd) = (cp.theta.expr(), cp.x.dt_n(1), cp.theta.dt_n(1));
    // Linear momentum: m_A x' n_x + m_B (x' n_x + L theta' b_x).
    let p = cp.model.linear_momentum().unwrap().components_in(&cp.n).unwrap();
    assert!(p[0].is_equivalent(&((&m_a + &m_b) * &xd + &m_b * &l * &thd * th.cos())).unwrap());
    assert!(p[1].is_equivalent(&(-(&m_b * &l * &thd * th.sin()))).unwrap());
    // Angular momentum about A's instantaneous place is not needed; about No, by hand:
    // H = r^{Bcm/No} x m_B v^Bcm + I_zz w = ... its n_z measure:
    // (x n_x + L b_y) x m_B (x' n_x + L theta' b_x) - I_zz theta' n_z.
    let h = cp.model.angular_momentum(&cp.no).unwrap().components_in(&cp.n).unwrap();
    let (s, c) = (th.sin(), th.cos());
    // r = (x + L s, L c, 0); v = (x' + L theta' c, -L theta' s, 0); (r x v)_z = r_x v_y - r_y v_x.
    let x = cp.x.expr();
    let rz = (&x + &l * &s) * (-(&l * &thd * &s)) - &l * &c * (&xd + &l * &thd * &c);
    assert!(h[2].is_equivalent(&(&m_b * rz - &izz * &thd)).unwrap());
    // Potential energy m_B g L cos(theta) (the cart at height zero), and the anchors' E(0) = 4.87552040986233 J.
    assert_eq!(cp.model.potential_energy().unwrap(), &m_b * &g * &l * th.cos());
    let mut b = cp.parameters();
    b.set(&cp.x, 0.0).set(&cp.theta, 0.1).set_derivative(&cp.x, 1, 0.0).set_derivative(&cp.theta, 1, 0.0);
    let e0 = cp.model.total_energy().unwrap().eval(&b).unwrap();
    assert!((e0 - 4.87552040986233).abs() < 1e-12, "{e0}");
}
