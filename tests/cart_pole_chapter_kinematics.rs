//! Sections 30.1 to 30.5 and the partial-velocity table of 30.8 of the cart-pole chapter, symbolically.
//!
//! Each boxed quantity is checked twice: as the canonical expression the chapter writes (exact node
//! equality of every measure number, in the frame the chapter writes it in), and numerically at random
//! states against the chapter's formula expressed in N.

use symdyn::kinematics::{Frame, Point, Vector, partial_velocities};
use symdyn::symbolic::{Bindings, Expr, Symbol};

struct Chapter {
    x: Symbol,
    theta: Symbol,
    l: Symbol,
    rx: Symbol,
    ry: Symbol,
    n: Frame,
    b: Frame,
    no: Point,
    a: Point,
    bcm: Point,
}

fn chapter() -> Chapter {
    let x = Symbol::coordinate("x");
    let theta = Symbol::coordinate("theta");
    let l = Symbol::constant("L");
    let n = Frame::newtonian("N");
    // theta is the angle from n_y to b_y with -n_z sense.
    let b = n.orient_axis("B", &-n.z(), &theta.expr()).unwrap();
    let no = Point::fixed_in("No", &n);
    let a = no.locate("A", n.x() * x.expr());
    let bcm = a.locate("Bcm", b.y() * l.expr());
    Chapter { x, theta, l, rx: Symbol::dynamic("R_x"), ry: Symbol::dynamic("R_y"), n, b, no, a, bcm }
}

fn e(s: &Symbol) -> Expr {
    s.expr()
}

/// Exact canonical equality of a vector with the chapter's measure numbers in one frame.
fn assert_in_frame(v: &Vector, frame: &Frame, want: [Expr; 3]) {
    let terms = v.terms();
    assert_eq!(terms.len(), 1, "{v} should be written in {frame} only");
    assert_eq!(&terms[0].0, frame);
    assert_eq!(terms[0].1, want, "{v}");
}

/// Numeric agreement at random states of `v` with `want`, both expressed in N.
fn assert_numerically(c: &Chapter, v: &Vector, want: &Vector) {
    let got = v.components_in(&c.n).unwrap();
    let exp = want.components_in(&c.n).unwrap();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    };
    for _ in 0..200 {
        let mut b = Bindings::new();
        for s in [&c.x, &c.theta] {
            for k in 0..3 {
                b.set_derivative(s, k, rnd());
            }
        }
        b.set(&c.l, rnd()).set(&c.rx, rnd()).set(&c.ry, rnd());
        for i in 0..3 {
            let (g, w) = (got[i].eval(&b).unwrap(), exp[i].eval(&b).unwrap());
            assert!((g - w).abs() <= 1e-12 * (1.0 + w.abs()), "component {i}: {g} vs {w}");
        }
    }
}

#[test]
fn rotation_table_30_2() {
    let c = chapter();
    let (s, co) = (e(&c.theta).sin(), e(&c.theta).cos());
    let r = c.b.dcm(&c.n).unwrap();
    let want = [
        [co.clone(), -&s, Expr::zero()],
        [s.clone(), co.clone(), Expr::zero()],
        [Expr::zero(), Expr::zero(), Expr::one()],
    ];
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(r[(i, j)], want[i][j], "entry ({i}, {j})");
        }
    }
    // and the table read the other way: n_i . b_j
    assert_eq!(c.n.dcm(&c.b).unwrap(), r.transpose());
    assert_eq!(c.b.x().dot(&c.n.x()).unwrap(), co);
    assert_eq!(c.b.x().dot(&c.n.y()).unwrap(), -&s);
    assert_eq!(c.b.y().dot(&c.n.x()).unwrap(), s);
}

#[test]
fn angular_velocity_and_acceleration_30_2() {
    let c = chapter();
    let w = c.b.ang_vel_in(&c.n).unwrap();
    assert_in_frame(&w, &c.b, [Expr::zero(), Expr::zero(), -c.theta.dt_n(1)]);
    assert_eq!(w.to_string(), "-theta' b_z");
    let alpha = c.b.ang_acc_in(&c.n).unwrap();
    assert_in_frame(&alpha, &c.b, [Expr::zero(), Expr::zero(), -c.theta.dt_n(2)]);
    assert_eq!(alpha.to_string(), "-theta'' b_z");
    assert_eq!(c.n.ang_vel_in(&c.b).unwrap().to_string(), "theta' b_z");
}

#[test]
fn positions_30_3() {
    let c = chapter();
    let r_a = c.a.pos_from(&c.no).unwrap();
    assert_in_frame(&r_a, &c.n, [e(&c.x), Expr::zero(), Expr::zero()]);
    let r_b_a = c.bcm.pos_from(&c.a).unwrap();
    assert_in_frame(&r_b_a, &c.b, [Expr::zero(), e(&c.l), Expr::zero()]);
    let r_b = c.bcm.pos_from(&c.no).unwrap();
    assert_eq!(r_b.to_string(), "x n_x + L b_y");
    assert_numerically(&c, &r_b, &(c.n.x() * e(&c.x) + c.b.y() * e(&c.l)));
    assert_eq!(c.no.pos_from(&c.bcm).unwrap().to_string(), "-x n_x - L b_y");
}

#[test]
fn velocities_and_accelerations_30_3() {
    let c = chapter();
    let (x, th, l) = (&c.x, &c.theta, e(&c.l));
    let v_a = c.a.vel(&c.n).unwrap();
    assert_in_frame(&v_a, &c.n, [x.dt_n(1), Expr::zero(), Expr::zero()]);
    let v = c.bcm.vel(&c.n).unwrap();
    assert_eq!(v.to_string(), "x' n_x + L*theta' b_x");
    let want_v = c.n.x() * x.dt_n(1) + c.b.x() * (&l * th.dt_n(1));
    assert_numerically(&c, &v, &want_v);
    let acc = c.bcm.acc(&c.n).unwrap();
    assert_eq!(acc.to_string(), "x'' n_x + L*theta'' b_x - L*theta'^2 b_y");
    let want_a = c.n.x() * x.dt_n(2) + c.b.x() * (&l * th.dt_n(2)) - c.b.y() * (&l * th.dt_n(1).powi(2));
    assert_numerically(&c, &acc, &want_a);
    let a_a = c.a.acc(&c.n).unwrap();
    assert_in_frame(&a_a, &c.n, [x.dt_n(2), Expr::zero(), Expr::zero()]);
    // The two-point theorem gives the same velocity (A and Bcm are both fixed in B? No: A is the pin,
    // fixed in B, so Bcm from A by the two-point theorem in B).
    let v2 = c.bcm.v2pt(&c.a, &c.n, &c.b).unwrap();
    assert_numerically(&c, &v2, &want_v);
    let a2 = c.bcm.a2pt(&c.a, &c.n, &c.b).unwrap();
    assert_numerically(&c, &a2, &want_a);
}

#[test]
fn pin_moment_about_bcm_30_4() {
    let c = chapter();
    let r = c.a.pos_from(&c.bcm).unwrap(); // -L b_y
    let force = c.n.x() * e(&c.rx) + c.n.y() * e(&c.ry);
    let m = r.cross(&force).unwrap();
    let (l, th) = (e(&c.l), e(&c.theta));
    let want = &l * th.cos() * e(&c.rx) - &l * th.sin() * e(&c.ry);
    // symdyn keeps the common factor: L*(cos(theta)*R_x - sin(theta)*R_y); expanded, it is the chapter's.
    assert_eq!(m.to_string(), "L*(cos(theta)*R_x - sin(theta)*R_y) b_z");
    let z = m.components_in(&c.b).unwrap();
    assert!(z[0].is_zero() && z[1].is_zero());
    assert_eq!(z[2].expand().unwrap(), want);
    assert_numerically(&c, &m, &(c.b.z() * want));
}

#[test]
fn partial_velocities_30_8() {
    let c = chapter();
    let u = [c.x.dt_n(1), c.theta.dt_n(1)];
    let pa = partial_velocities(&c.a.vel(&c.n).unwrap(), &u, &c.n).unwrap();
    assert_in_frame(&pa[0], &c.n, [Expr::one(), Expr::zero(), Expr::zero()]);
    assert!(pa[1].is_zero());
    let pb = partial_velocities(&c.bcm.vel(&c.n).unwrap(), &u, &c.n).unwrap();
    assert_in_frame(&pb[0], &c.n, [Expr::one(), Expr::zero(), Expr::zero()]);
    assert_in_frame(&pb[1], &c.b, [e(&c.l), Expr::zero(), Expr::zero()]);
    let pw = partial_velocities(&c.b.ang_vel_in(&c.n).unwrap(), &u, &c.n).unwrap();
    assert!(pw[0].is_zero());
    assert_in_frame(&pw[1], &c.b, [Expr::zero(), Expr::zero(), Expr::int(-1)]);
}

#[test]
fn latex_in_the_chapters_notation() {
    let c = chapter();
    assert_eq!(c.bcm.vel(&c.n).unwrap().latex(), "\\dot{x} \\hat{n}_x + L \\dot{\\theta} \\hat{b}_x");
}

#[test]
fn angular_momentum_with_products_of_inertia_30_6_3() {
    use symdyn::kinematics::Dyadic;
    let c = chapter();
    let i: Vec<Expr> =
        ["I_xx", "I_yy", "I_zz", "I_xy", "I_yz", "I_xz"].iter().map(|n| Symbol::constant(*n).expr()).collect();
    let (ixx, iyy, izz, ixy, iyz, ixz) = (&i[0], &i[1], &i[2], &i[3], &i[4], &i[5]);
    let inertia = Dyadic::inertia(&c.b, [ixx.clone(), iyy.clone(), izz.clone(), ixy.clone(), iyz.clone(), ixz.clone()]);
    let w = c.b.ang_vel_in(&c.n).unwrap();
    let h = inertia.dot(&w).unwrap();
    let (td, tdd) = (c.theta.dt_n(1), c.theta.dt_n(2));
    assert_in_frame(&h, &c.b, [-ixz * &td, -iyz * &td, -izz * &td]);
    let dh = h.dt(&c.n).unwrap();
    let want = [-(iyz * td.powi(2) + ixz * &tdd), ixz * td.powi(2) - iyz * &tdd, -izz * &tdd];
    let got = dh.components_in(&c.b).unwrap();
    for k in 0..3 {
        assert_eq!(got[k].expand().unwrap(), want[k].expand().unwrap(), "b component {k}: {}", got[k]);
    }
    // Euler's form gives the same: I.alpha + w x I.w.
    let euler = &inertia.dot(&c.b.ang_acc_in(&c.n).unwrap()).unwrap() + &w.cross(&h).unwrap();
    assert!(euler.is_equivalent(&dh, &c.b).unwrap());
}
