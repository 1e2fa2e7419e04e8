//! Dyadics: inertia dyadics, dot and cross from either side, matrices in a frame, the parallel-axis
//! theorem (checked against the textbook thin-rod results).

use symdyn::kinematics::{Dyadic, Frame, Mat3};
use symdyn::symbolic::{Expr, Symbol};

#[test]
fn thin_rod_about_its_end_by_the_parallel_axis_theorem() {
    let n = Frame::newtonian("N");
    let b = n.orient_axis("B", &n.z(), &Symbol::coordinate("q").expr()).unwrap();
    let (m, l) = (Symbol::constant("m").expr(), Symbol::constant("l").expr());
    let i_cm = &m * l.powi(2) / 12;
    let central =
        Dyadic::inertia(&b, [i_cm.clone(), Expr::zero(), i_cm.clone(), Expr::zero(), Expr::zero(), Expr::zero()]);
    let r = b.y() * (&l / 2);
    let end = central.parallel_axis(&m, &r, &b).unwrap().to_matrix(&b).unwrap();
    let third = &m * l.powi(2) / 3;
    let want = Mat3::new(
        third.clone(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        third,
    );
    for k in 0..9 {
        assert_eq!(end[k].expand().unwrap(), want[k], "entry {k}");
    }
}

#[test]
fn point_mass_inertia_and_dots_from_both_sides() {
    let n = Frame::newtonian("N");
    let (m, a) = (Symbol::constant("m").expr(), Symbol::constant("a").expr());
    let r = n.x() * a.clone();
    let d = Dyadic::point_mass(&m, &r, &n).unwrap();
    // m (a^2 U - a^2 x x): zero about x, m a^2 about y and z.
    assert!(d.dot(&n.x()).unwrap().is_zero());
    assert_eq!(d.dot(&n.y()).unwrap().to_string(), "a^2*m n_y");
    assert_eq!(d.dot_left(&n.z()).unwrap().to_string(), "a^2*m n_z");
}

#[test]
fn dyadic_in_a_rotated_frame_and_cross_products() {
    let n = Frame::newtonian("N");
    let q = Symbol::coordinate("q");
    let b = n.orient_axis("B", &n.z(), &q.expr()).unwrap();
    let xx = Dyadic::outer(&b.x(), &b.x());
    let m = xx.to_matrix(&n).unwrap();
    let (c, s) = (q.expr().cos(), q.expr().sin());
    assert_eq!(m[(0, 0)], c.powi(2));
    assert_eq!(m[(0, 1)], &c * &s);
    assert_eq!(m[(1, 1)], s.powi(2));
    // (x x) x y = x z ; z x (x x) = y x
    let right = Dyadic::outer(&n.x(), &n.x()).cross(&n.y()).unwrap();
    assert_eq!(right.to_matrix(&n).unwrap()[(0, 2)], Expr::one());
    let left = Dyadic::outer(&n.x(), &n.x()).cross_left(&n.z()).unwrap();
    assert_eq!(left.to_matrix(&n).unwrap()[(1, 0)], Expr::one());
    // unit dyadic dotted with anything gives it back
    let v = b.x() * Symbol::constant("k").expr();
    assert!(Dyadic::unit(&n).dot(&v).unwrap().is_equivalent(&v, &n).unwrap());
}
