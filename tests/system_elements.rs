//! Force elements and pathways against independent references: the energy balance at random states
//! (d/dt of kinetic plus gravity plus spring energy equals the input power less what dampers and
//! friction dissipate, each term written here by hand), Lagrange with the springs as potentials
//! against Lagrange with them as loads and against Kane, and the pathways' lengths and the power of
//! their loads against hand geometry.

use std::collections::HashMap;
use symdyn::dynamics::{Gravity, Model, kane, lagrange};
use symdyn::kinematics::{Frame, Point};
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::{Bindings, Evaluator, Expr, Symbol};
use symdyn::system::{
    Actuator, CoulombFriction, DuffingSpring, Inertia, Joint, LinearDamper, LinearSpring, Pathway, System, xyz,
};

mod common;
use common::Rng;

fn c(name: &str) -> Symbol {
    Symbol::constant(name)
}

/// A double pendulum about z with every element: a spring, a damper and a force actuator along a line
/// from a ground point to the tip, a linear spring and an actuator on the first pin, a Duffing spring,
/// a damper and Coulomb friction (Stribeck, viscous, smoothed) on the second.
fn loaded_double_pendulum() -> (Model, [Symbol; 2], [Symbol; 2]) {
    let [m1, m2, l1, l2, i1, i2, g] = ["m1", "m2", "l1", "l2", "I1", "I2", "g"].map(c);
    let [k, l0, cp, kj, q0, kd, beta, cj] = ["k", "L0", "c_p", "k_j", "q0", "k_d", "beta", "c_j"].map(c);
    let [mu_k, mu_s, v_s, sigma, normal, sharp, gx, gy] =
        ["mu_k", "mu_s", "v_s", "sigma", "N_f", "s_f", "gx", "gy"].map(c);
    let (tau, force) = (Symbol::input("tau"), Symbol::input("F"));
    let mut sys = System::new();
    let a = sys.rigid_body("A", &m1, Inertia::principal(0, 0, &i1)).unwrap();
    let b = sys.rigid_body("B", &m2, Inertia::principal(0, 0, &i2)).unwrap();
    let z = xyz(0, 0, 1);
    let j1 = sys.join(Joint::pin("j1", sys.ground(), a).axis(z.clone()).child_point(xyz(0, &l1 / 2, 0))).unwrap();
    let j2 = sys
        .join(Joint::pin("j2", a, b).axis(z).parent_point(xyz(0, -&l1 / 2, 0)).child_point(xyz(0, &l2 / 2, 0)))
        .unwrap();
    let tip = sys.point(b, "tip", xyz(0, -&l2 / 2, 0)).unwrap();
    let anchor = sys.origin().locate("G", &(sys.newtonian().x() * &gx) + &(sys.newtonian().y() * &gy));
    let path = Pathway::linear(&anchor, &tip).unwrap();
    sys.add(&LinearSpring::new(&k, &l0, path.clone())).unwrap();
    sys.add(&LinearDamper::new(&cp, path.clone())).unwrap();
    sys.add(&Actuator::new(&force, path)).unwrap();
    sys.add(&LinearSpring::new(&kj, &q0, j1)).unwrap();
    sys.add(&Actuator::new(&tau, j1)).unwrap();
    sys.add(&DuffingSpring::new(&kd, &beta, 0, j2)).unwrap();
    sys.add(&LinearDamper::new(&cj, j2)).unwrap();
    sys.add(&CoulombFriction::new(&mu_k, &normal, &sharp, j2).stribeck(&mu_s, &v_s).viscous(&sigma)).unwrap();
    sys.gravity(-(sys.newtonian().y() * &g));
    sys.inputs(&[tau.clone(), force.clone()]);
    let q = [sys.coordinates(j1).unwrap()[0].clone(), sys.coordinates(j2).unwrap()[0].clone()];
    let u = [sys.speeds(j1).unwrap()[0].clone(), sys.speeds(j2).unwrap()[0].clone()];
    (sys.build().unwrap(), q, u)
}

fn draw_parameters(rng: &mut Rng, names: &[String]) -> HashMap<String, f64> {
    names.iter().map(|n| (n.clone(), rng.range(0.5, 2.0))).collect()
}

fn bind(rhs: &StateDerivative, values: &HashMap<String, f64>) -> symdyn::numeric::Parameters {
    let mut b = rhs.layout().bind();
    for name in rhs.layout().parameter_names() {
        b = b.set(name.as_str(), values[&name]);
    }
    b.finish().unwrap()
}

#[test]
fn energy_balance_of_every_element_at_random_states() {
    let (model, q, u) = loaded_double_pendulum();
    let eom = kane(&model).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let e_dot = Evaluator::new(&[model.total_energy().unwrap().dt()]);
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let names = rhs.layout().parameter_names();
    for _ in 0..1000 {
        let p = draw_parameters(&mut rng, &names);
        let x = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let r = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let mut dx = [0.0; 4];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &r, &bind(&rhs, &p), &mut dx).unwrap();
        let mut b = Bindings::new();
        for s in model.constants() {
            b.set(s, p[s.name()]);
        }
        for i in 0..2 {
            b.set(&q[i], x[i]).set_derivative(&q[i], 1, dx[i]).set(&u[i], x[2 + i]).set_derivative(&u[i], 1, dx[2 + i]);
        }
        let got = e_dot.eval(&b).unwrap()[0];
        // By hand: the tip at l1 (sin q1, -cos q1) + l2 (sin(q1+q2), -cos(q1+q2)); the line to the anchor.
        let v = |n: &str| p[n];
        let (q1, q2, w1, w2) = (x[0], x[1], x[2], x[3]);
        let (tx, ty) =
            (v("l1") * q1.sin() + v("l2") * (q1 + q2).sin(), -v("l1") * q1.cos() - v("l2") * (q1 + q2).cos());
        let (vx, vy) = (
            v("l1") * q1.cos() * w1 + v("l2") * (q1 + q2).cos() * (w1 + w2),
            v("l1") * q1.sin() * w1 + v("l2") * (q1 + q2).sin() * (w1 + w2),
        );
        let (dxl, dyl) = (tx - v("gx"), ty - v("gy"));
        let len = (dxl * dxl + dyl * dyl).sqrt();
        let len_dot = (dxl * vx + dyl * vy) / len;
        let friction = -(v("mu_k") * v("N_f") + (v("mu_s") - v("mu_k")) * v("N_f") * (-(w2 / v("v_s")).powi(2)).exp())
            * (v("s_f") * w2).tanh()
            - v("sigma") * w2;
        let power = r[0] * w1 + r[1] * len_dot - v("c_p") * len_dot * len_dot - v("c_j") * w2 * w2 + friction * w2;
        let scale = 1.0 + power.abs() + got.abs();
        assert!((got - power).abs() <= 1e-10 * scale, "dE/dt {got} against the power {power} at {x:?}");
    }
}

#[test]
fn springs_as_potentials_or_as_loads_give_the_same_equations() {
    let (model, _, _) = loaded_double_pendulum();
    let k = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    let lp = StateDerivative::new(&lagrange(&model, Gravity::Potential).unwrap()).unwrap();
    let ll = StateDerivative::new(&lagrange(&model, Gravity::Load).unwrap()).unwrap();
    let mut rng = Rng(0xdead_beef_cafe_f00d);
    let names = k.layout().parameter_names();
    for _ in 0..1000 {
        let p = draw_parameters(&mut rng, &names);
        let x = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let r = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        let mut out = [[0.0; 4]; 3];
        for (rhs, dx) in [&k, &lp, &ll].into_iter().zip(out.iter_mut()) {
            rhs.eval(&mut rhs.workspace(), 0.0, &x, &r, &bind(rhs, &p), dx).unwrap();
        }
        let scale = out.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
        for i in 0..4 {
            assert!((out[0][i] - out[1][i]).abs() <= 1e-10 * scale, "Kane {:?} Lagrange(V) {:?}", out[0], out[1]);
            assert!((out[1][i] - out[2][i]).abs() <= 1e-10 * scale, "Lagrange(V) {:?} (loads) {:?}", out[1], out[2]);
        }
    }
}

/// Evaluates `e` with every coordinate and rate in `values` and the constants given.
fn at(e: &Expr, values: &[(&Symbol, f64, f64)], consts: &[(&Symbol, f64)]) -> f64 {
    let mut b = Bindings::new();
    for (s, v, d) in values {
        b.set(s, *v).set_derivative(s, 1, *d);
    }
    for (s, v) in consts {
        b.set(s, *v);
    }
    e.eval(&b).unwrap()
}

/// The power of a pathway's loads, `sum F_i . v_i`, must be `F L'` for points that stay on it.
fn power_of_loads(path: &Pathway, n: &Frame, force: &Expr) -> Expr {
    let mut parts = Vec::new();
    for l in path.loads(force).unwrap() {
        match l {
            symdyn::dynamics::Load::Force { point, force } => parts.push(force.dot(&point.vel(n).unwrap()).unwrap()),
            symdyn::dynamics::Load::Torque { .. } => unreachable!("pathways apply forces"),
        }
    }
    Expr::sum(&parts)
}

#[test]
fn obstacle_set_length_and_power() {
    let [x, y] = [Symbol::coordinate("x"), Symbol::coordinate("y")];
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let eye = o.locate("E", n.y() * Expr::int(2));
    let p = o.locate("P", &(n.x() * x.expr()) + &(n.z() * y.expr()));
    let path = Pathway::obstacle_set(&[o.clone(), eye, p]).unwrap();
    let (xv, yv): (f64, f64) = (1.5, -0.5);
    let expect = 2.0 + (xv * xv + 4.0 + yv * yv).sqrt();
    assert!((at(&path.length().unwrap(), &[(&x, xv, 0.3), (&y, yv, -0.7)], &[]) - expect).abs() < 1e-14);
    let f = Symbol::constant("F");
    let power = power_of_loads(&path, &n, &f.expr());
    let rate = path.extension_velocity().unwrap() * f.expr();
    for (xv, yv, xd, yd) in [(1.5, -0.5, 0.3, -0.7), (-0.2, 2.0, 1.1, 0.4)] {
        let vals = [(&x, xv, xd), (&y, yv, yd)];
        let (a, b) = (at(&power, &vals, &[(&f, 1.3)]), at(&rate, &vals, &[(&f, 1.3)]));
        assert!((a - b).abs() < 1e-13, "{a} vs {b}");
    }
    assert!(matches!(Pathway::obstacle_set(std::slice::from_ref(&o)), Err(symdyn::Error::LengthMismatch { .. })));
}

#[test]
fn sphere_pathway_is_a_great_circle_and_its_loads_do_the_work_of_the_tension() {
    let q: Vec<Symbol> = (1..=4).map(|i| Symbol::coordinate(format!("q{i}"))).collect();
    let r = Symbol::constant("R");
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let fa = n.orient_body_fixed("A", "321", [q[0].expr(), q[1].expr(), Expr::zero()]).unwrap();
    let fb = n.orient_body_fixed("B", "321", [q[2].expr(), q[3].expr(), Expr::zero()]).unwrap();
    let a = o.locate("a", fa.x() * &r);
    let b = o.locate("b", fb.x() * &r);
    let path = Pathway::sphere(&a, &b, &o, &r).unwrap();
    let f = Symbol::constant("F");
    let power = power_of_loads(&path, &n, &f.expr());
    let rate = path.extension_velocity().unwrap() * f.expr();
    let len = path.length().unwrap();
    let mut rng = Rng(77);
    for _ in 0..200 {
        let v: Vec<f64> = (0..4).map(|_| rng.range(-1.2, 1.2)).collect();
        let d: Vec<f64> = (0..4).map(|_| rng.range(-1.0, 1.0)).collect();
        let vals: Vec<(&Symbol, f64, f64)> = (0..4).map(|i| (&q[i], v[i], d[i])).collect();
        let consts = [(&r, 0.7), (&f, -2.0)];
        // The x axis of a 3-2-1 (yaw, pitch) frame: (cos y cos p, sin y cos p, -sin p).
        let ua = [v[0].cos() * v[1].cos(), v[0].sin() * v[1].cos(), -v[1].sin()];
        let ub = [v[2].cos() * v[3].cos(), v[2].sin() * v[3].cos(), -v[3].sin()];
        let cosang: f64 = ua.iter().zip(&ub).map(|(x, y)| x * y).sum();
        let expect = 0.7 * cosang.clamp(-1.0, 1.0).acos();
        assert!((at(&len, &vals, &consts) - expect).abs() < 1e-12);
        let (p, w) = (at(&power, &vals, &consts), at(&rate, &vals, &consts));
        assert!((p - w).abs() < 1e-10 * (1.0 + w.abs()), "{p} vs {w}");
    }
}

#[test]
fn cylinder_pathway_is_a_helix_wound_about_the_axis() {
    let q: Vec<Symbol> = (1..=4).map(|i| Symbol::coordinate(format!("q{i}"))).collect();
    let r = Symbol::constant("R");
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let fa = n.orient_axis("A", &n.z(), &q[0].expr()).unwrap();
    let fb = n.orient_axis("B", &n.z(), &q[2].expr()).unwrap();
    let a = o.locate("a", &(fa.x() * &r) + &(n.z() * q[1].expr()));
    let b = o.locate("b", &(fb.x() * &r) + &(n.z() * q[3].expr()));
    let path = Pathway::cylinder(&a, &b, &o, &(n.z() * 3), &r).unwrap();
    let f = Symbol::constant("F");
    let power = power_of_loads(&path, &n, &f.expr());
    let rate = path.extension_velocity().unwrap() * f.expr();
    let len = path.length().unwrap();
    let mut rng = Rng(99);
    for _ in 0..200 {
        let v: Vec<f64> = (0..4).map(|_| rng.range(-3.0, 3.0)).collect();
        let d: Vec<f64> = (0..4).map(|_| rng.range(-1.0, 1.0)).collect();
        let vals: Vec<(&Symbol, f64, f64)> = (0..4).map(|i| (&q[i], v[i], d[i])).collect();
        let consts = [(&r, 0.4), (&f, 1.5)];
        // Wound right-handed about z from a to b: the angle from q1 to q3 in [0, 2 pi).
        let angle = (v[2] - v[0]).rem_euclid(2.0 * std::f64::consts::PI);
        let expect = ((0.4 * angle).powi(2) + (v[3] - v[1]).powi(2)).sqrt();
        assert!((at(&len, &vals, &consts) - expect).abs() < 1e-12, "{} vs {expect}", at(&len, &vals, &consts));
        let (p, w) = (at(&power, &vals, &consts), at(&rate, &vals, &consts));
        assert!((p - w).abs() < 1e-10 * (1.0 + w.abs()), "{p} vs {w}");
    }
}

/// The three-link spatial arm against sympy 1.14's `System.form_eoms()` for the same mechanism
/// (`compare/sympy_system.py`, which printed these accelerations at this state).
#[test]
fn spatial_arm_matches_sympy_system_form_eoms() {
    let arm = symdyn::models::spatial_arm().unwrap();
    let rhs = StateDerivative::new(&kane(&arm.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&arm.parameters()).unwrap();
    let x = [0.3, -0.4, 0.7, 0.5, -0.2, 0.9];
    let mut dx = [0.0; 6];
    rhs.eval(&mut rhs.workspace(), 0.0, &x, &[0.1, -0.2, 0.05], &p, &mut dx).unwrap();
    let sympy = [0.5, -0.2, 0.9, -4.687157755222452, 8.168107947848588, 93.18640354047369];
    for (a, b) in dx.iter().zip(&sympy) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{dx:?} against sympy's {sympy:?}");
    }
    // Lagrange's, with the spring as a potential, agrees too.
    let l = StateDerivative::new(&lagrange(&arm.model, Gravity::Potential).unwrap()).unwrap();
    let pl = l.layout().parameters_from(&arm.parameters()).unwrap();
    l.eval(&mut l.workspace(), 0.0, &x, &[0.1, -0.2, 0.05], &pl, &mut dx).unwrap();
    for (a, b) in dx.iter().zip(&sympy) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "Lagrange {dx:?} against sympy's {sympy:?}");
    }
}

/// The geodesic lengths that sympy's `test_wrapping_geometry.py` publishes for its `WrappingSphere`
/// and `WrappingCylinder` (pairs of points on the surface and the expected length), evaluated at
/// `r = 0.7`, `x = 1.3`, `q = 0.9`. The pairs of coincident points are left out: a pathway refuses them.
#[test]
fn wrapping_lengths_match_sympys_published_values() {
    use std::f64::consts::PI;
    let (r, xv, qv): (f64, f64, f64) = (0.7, 1.3, 0.9);
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let at = |name: &str, v: [f64; 3]| {
        o.locate(name, &(&(n.x() * Expr::float(v[0])) + &(n.y() * Expr::float(v[1]))) + &(n.z() * Expr::float(v[2])))
    };
    let h2 = 0.5f64.sqrt();
    let t3 = (1.0f64 / 3.0).sqrt();
    let sphere: [([f64; 3], [f64; 3], f64); 5] = [
        ([r, 0.0, 0.0], [0.0, r, 0.0], PI * r / 2.0),
        ([r, 0.0, 0.0], [-r, 0.0, 0.0], PI * r),
        ([-r, 0.0, 0.0], [r, 0.0, 0.0], PI * r),
        ([r, 0.0, 0.0], [r * h2, r * h2, 0.0], PI * r / 4.0),
        ([r * h2, r * h2, 0.0], [r * t3, r * t3, r * t3], r * (6.0f64.sqrt() / 3.0).acos()),
    ];
    for (k, (a, b, expect)) in sphere.iter().enumerate() {
        let path = Pathway::sphere(&at("a", *a), &at("b", *b), &o, Expr::float(r)).unwrap();
        let got = path.length().unwrap().eval(&Bindings::new()).unwrap();
        assert!((got - expect).abs() < 1e-12, "sphere case {k}: {got} against {expect}");
    }
    // (axis sign, p1, p2, expected) with the axis along +-n_x.
    let cylinder: [(f64, [f64; 3], [f64; 3], f64); 9] = [
        (1.0, [0.0, r, 0.0], [1.0, r, 0.0], 1.0),
        (1.0, [0.0, r, 0.0], [-xv, r, 0.0], xv),
        (-1.0, [0.0, r, 0.0], [xv, r, 0.0], xv),
        (1.0, [0.0, r, 0.0], [0.0, 0.0, r], PI / 2.0 * r),
        (-1.0, [0.0, r, 0.0], [0.0, 0.0, r], 3.0 * PI / 2.0 * r),
        (1.0, [0.0, 0.0, r], [0.0, r, 0.0], 3.0 * PI / 2.0 * r),
        (-1.0, [0.0, 0.0, r], [0.0, r, 0.0], PI / 2.0 * r),
        (1.0, [0.0, r, 0.0], [0.0, r * qv.cos(), r * qv.sin()], r * qv),
        (-1.0, [0.0, r, 0.0], [0.0, r * qv.cos(), r * qv.sin()], r * (2.0 * PI - qv)),
    ];
    for (k, (sense, a, b, expect)) in cylinder.iter().enumerate() {
        let axis = n.x() * Expr::float(*sense);
        let path = Pathway::cylinder(&at("a", *a), &at("b", *b), &o, &axis, Expr::float(r)).unwrap();
        let got = path.length().unwrap().eval(&Bindings::new()).unwrap();
        assert!((got - expect).abs() < 1e-12, "cylinder case {k}: {got} against {expect}");
    }
}
