//! Kane's equations accumulated over the kinematic tree (`kane`) against the body-by-body form
//! (`kane_by_bodies`, every body's partial velocities dotted with its `m a`): for every model, planar and
//! spatial, open and closed, with rolling contacts and with speeds that are not the rates, the mass
//! matrices and forcing vectors are equal in value, entry by entry, at 200 random points (coordinates,
//! their rates, speeds, inputs and parameters all drawn); and Lagrange's mass matrix, formed from the
//! kinetic energy over the same tree, equals the body-by-body one where the speeds are the rates.

mod common;

use common::Rng;
use symdyn::dynamics::{Eom, Gravity, Model, kane, kane_by_bodies, lagrange};
use symdyn::models;
use symdyn::symbolic::{Bindings, Evaluator, Expr, free_symbols_many};

fn entries(eom: &Eom) -> Vec<Expr> {
    let mut v: Vec<Expr> = eom.mass_matrix().iter().cloned().collect();
    v.extend(eom.forcing().iter().cloned());
    v
}

/// Values of `a` and `b` (the same shape) at `points` random bindings of every leaf either holds.
fn agree(name: &str, a: &[Expr], b: &[Expr], points: usize, seed: u64) {
    assert_eq!(a.len(), b.len(), "{name}: shapes");
    let mut all = a.to_vec();
    all.extend(b.iter().cloned());
    let leaves = free_symbols_many(&all);
    let (ea, eb) = (Evaluator::new(a), Evaluator::new(b));
    let mut rng = Rng(seed);
    for k in 0..points {
        let mut bind = Bindings::new();
        for leaf in &leaves {
            bind.set_leaf(leaf, rng.range(0.3, 1.7)).unwrap();
        }
        let (va, vb) = (ea.eval(&bind).unwrap(), eb.eval(&bind).unwrap());
        let scale = 1.0 + va.iter().chain(&vb).fold(0.0f64, |m, x| m.max(x.abs()));
        for (i, (x, y)) in va.iter().zip(&vb).enumerate() {
            assert!((x - y).abs() <= 1e-10 * scale, "{name}, point {k}, entry {i}: {x} vs {y}");
        }
    }
}

fn check(name: &str, model: &Model, seed: u64) {
    let tree = kane(model).unwrap();
    let flat = kane_by_bodies(model).unwrap();
    agree(name, &entries(&tree), &entries(&flat), 200, seed);
}

#[test]
fn planar_chains_up_to_twelve_links() {
    check("cart_pole", &models::cart_pole().model, 1);
    for n in [1, 2, 3, 5, 8, 12] {
        check(&format!("n_pendulum_cart({n})"), &models::n_pendulum_cart(n).model, 10 + n as u64);
    }
    check("double_pendulum", &models::double_pendulum().model, 2);
}

#[test]
fn spatial_bodies_and_joint_built_chains() {
    check("spinning_top", &models::spinning_top().model, 3);
    check("free_body", &models::free_body().model, 4);
    check("spatial_arm", &models::spatial_arm().unwrap().model, 5);
}

#[test]
fn closed_loops_and_rolling_contacts() {
    check("four_bar", &models::four_bar().model, 6);
    check("rolling_disc", &models::rolling_disc().model, 7);
    check("rolling_disc_in_rates", &models::rolling_disc_in_rates().model, 8);
    check("rolling_disc_rolling", &models::rolling_disc_rolling().model, 9);
    check("bicycle", &models::bicycle().model, 10);
}

#[test]
fn lagrange_over_the_tree_has_the_body_by_body_mass_matrix() {
    for n in [1, 2, 4, 8] {
        let model = models::n_pendulum_cart(n).model;
        let m_l: Vec<Expr> = lagrange(&model, Gravity::Potential).unwrap().mass_matrix().iter().cloned().collect();
        let m_k: Vec<Expr> = kane_by_bodies(&model).unwrap().mass_matrix().iter().cloned().collect();
        agree(&format!("n_pendulum_cart({n}) M"), &m_l, &m_k, 100, 20 + n as u64);
    }
    // And the whole equations (gravity through the potential, over the tree) against Kane's, body by
    // body, where the speeds are the rates and there are no constraints.
    for (name, model) in
        [("double_pendulum", models::double_pendulum().model), ("cart_pole", models::cart_pole().model)]
    {
        let l = lagrange(&model, Gravity::Potential).unwrap();
        agree(name, &entries(&l), &entries(&kane_by_bodies(&model).unwrap()), 100, 30);
    }
}

/// A bead sliding along a rod that turns about two axes, with a second rod hinged at the bead: offsets
/// that move in rotating frames (the Coriolis term of the propagated accelerations), a rigid body located
/// from a sliding point, and speeds that are not the rates (`u1 = q1'`, `u2 = q2' + q1'`, `u3 = 2 q3'`).
fn bead_on_turning_rod() -> Model {
    use symdyn::dynamics::{Body, Load, ModelBuilder};
    use symdyn::kinematics::{Dyadic, Frame, Point};
    use symdyn::symbolic::Symbol;
    let q: Vec<Symbol> = (1..=4).map(|i| Symbol::coordinate(format!("q{i}"))).collect();
    let u: Vec<Symbol> = (1..=4).map(|i| Symbol::speed(format!("u{i}"))).collect();
    let [m1, m2, l, g, k] = ["m1", "m2", "l", "g", "k"].map(Symbol::constant);
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let a = n.orient_axis("A", &n.z(), &q[0].expr()).unwrap();
    let b = a.orient_axis("B", &a.x(), &q[2].expr()).unwrap();
    let bead = o.locate("P", b.y() * q[1].expr() + a.z() * l.expr());
    let c = b.orient_axis("C", &b.z(), &q[3].expr()).unwrap();
    let g2 = bead.locate("G", c.x() * (l.expr() / 2));
    let i2 =
        Dyadic::inertia(&c, [m2.expr() / 12, m2.expr() / 7, m2.expr() / 5, Expr::zero(), Expr::zero(), Expr::zero()]);
    ModelBuilder::new(&n)
        .origin(&o)
        .body(Body::particle("bead", &bead, m1.expr()))
        .body(Body::rigid("rod", &c, &g2, m2.expr(), i2))
        .coordinates(&q)
        .speeds(&[
            (u[0].clone(), q[0].dt_n(1)),
            (u[1].clone(), q[1].dt_n(1) + q[0].dt_n(1)),
            (u[2].clone(), q[2].dt_n(1) * 2),
            (u[3].clone(), q[3].dt_n(1)),
        ])
        .load(Load::force(&bead, b.y() * (-(k.expr() * q[1].expr()))))
        .gravity(n.z() * -g.expr())
        .constants(&[m1, m2, l, g, k])
        .build()
        .unwrap()
}

#[test]
fn sliding_in_turning_frames_with_speeds_not_the_rates() {
    check("bead_on_turning_rod", &bead_on_turning_rod(), 40);
}
