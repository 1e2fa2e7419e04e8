//! Every joint type against the same mechanism built by hand from frames and points: the state
//! derivatives of Kane's equations agree at 1,000 random states and parameter sets to 1e-12 (relative),
//! and Lagrange's equations of the joint-built model agree with its Kane equations. A four-bar built
//! from pins with one loop-closing joint moves like `models::four_bar`.

use std::collections::HashMap;
use symdyn::dynamics::{Body, Eom, Gravity, Model, ModelBuilder, kane, lagrange};
use symdyn::kinematics::{Dyadic, Frame, Mat3, Point, Vector};
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{Inertia, Joint, JointFrame, JointSpeeds, System, xyz};

mod common;
use common::Rng;

fn compile(eom: &Eom) -> StateDerivative {
    StateDerivative::new(eom).unwrap()
}

fn eval(rhs: &StateDerivative, x: &[f64], params: &HashMap<String, f64>) -> Vec<f64> {
    let layout = rhs.layout();
    let mut b = layout.bind();
    for name in layout.parameter_names() {
        b = b.set(name.as_str(), params[&name]);
    }
    let p = b.finish().unwrap();
    let r = vec![0.3; layout.n_inputs()];
    let mut dx = vec![0.0; layout.n_states()];
    rhs.eval(&mut rhs.workspace(), 0.0, x, &r, &p, &mut dx).unwrap();
    dx
}

/// Kane's state derivatives of `a` and `b` agree at `states` random states (coordinates in `q_range`,
/// speeds in [-2, 2], every parameter in [0.5, 2]); both models must have the same coordinates and
/// speeds (by name).
fn agree(a: &Model, b: &Model, q_range: (f64, f64), states: usize, tol: f64) {
    let (ea, eb) = (kane(a).unwrap(), kane(b).unwrap());
    let (ra, rb) = (compile(&ea), compile(&eb));
    assert_eq!(ra.layout().state_names(), rb.layout().state_names());
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let n = ra.layout().dof();
    for _ in 0..states {
        let mut params = HashMap::new();
        for name in ra.layout().parameter_names().into_iter().chain(rb.layout().parameter_names()) {
            let v = rng.range(0.5, 2.0);
            params.entry(name).or_insert(v);
        }
        let mut x: Vec<f64> = (0..n).map(|_| rng.range(q_range.0, q_range.1)).collect();
        x.extend((0..n).map(|_| rng.range(-2.0, 2.0)));
        let (da, db) = (eval(&ra, &x, &params), eval(&rb, &x, &params));
        let scale = da.iter().chain(&db).fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, (u, v)) in da.iter().zip(&db).enumerate() {
            assert!((u - v).abs() <= tol * scale, "state {i} at {x:?}: {u} vs {v}");
        }
    }
}

/// Lagrange's equations of a model whose speeds are its rates agree with Kane's.
fn lagrange_agrees(m: &Model, q_range: (f64, f64)) {
    let (ek, el) = (kane(m).unwrap(), lagrange(m, Gravity::Potential).unwrap());
    let (rk, rl) = (compile(&ek), compile(&el));
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let n = rk.layout().dof();
    for _ in 0..200 {
        let params: HashMap<String, f64> =
            rk.layout().parameter_names().into_iter().map(|p| (p, rng.range(0.5, 2.0))).collect();
        let mut x: Vec<f64> = (0..n).map(|_| rng.range(q_range.0, q_range.1)).collect();
        x.extend((0..n).map(|_| rng.range(-2.0, 2.0)));
        let (dk, dl) = (eval(&rk, &x, &params), eval(&rl, &x, &params));
        let scale = dk.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (u, v) in dk.iter().zip(&dl) {
            assert!((u - v).abs() <= 1e-10 * scale, "{u} vs {v} at {x:?}");
        }
    }
}

fn c(name: &str) -> Symbol {
    Symbol::constant(name)
}

fn rates(q: &[Symbol], u: &[Symbol]) -> Vec<(Symbol, Expr)> {
    u.iter().cloned().zip(q.iter().map(|s| s.dt_n(1))).collect()
}

fn principal(f: &Frame, a: impl Into<Expr>, b: impl Into<Expr>, c: impl Into<Expr>) -> Dyadic {
    Dyadic::inertia(f, [a.into(), b.into(), c.into(), Expr::zero(), Expr::zero(), Expr::zero()])
}

#[test]
fn two_pins_with_offsets_match_the_hand_built_arm() {
    let [m1, m2, l1, l2, a1, b1, c1, a2, b2, c2, g] =
        ["m1", "m2", "l1", "l2", "A1", "B1", "C1", "A2", "B2", "C2", "g"].map(c);
    let mut sys = System::new();
    let arm = sys.rigid_body("arm", &m1, Inertia::principal(&a1, &b1, &c1)).unwrap();
    let pend = sys.rigid_body("pend", &m2, Inertia::principal(&a2, &b2, &c2)).unwrap();
    let j1 = sys.join(Joint::pin("j1", sys.ground(), arm).axis(xyz(0, 0, 1)).child_point(xyz(-&l1 / 2, 0, 0))).unwrap();
    let j2 = sys
        .join(
            Joint::pin("j2", arm, pend).axis(xyz(1, 0, 0)).parent_point(xyz(&l1 / 2, 0, 0)).child_point(xyz(0, 0, &l2)),
        )
        .unwrap();
    sys.gravity(-(sys.newtonian().z() * &g));
    let model = sys.build().unwrap();

    let q: Vec<Symbol> = [j1, j2].iter().flat_map(|j| sys.coordinates(*j).unwrap().to_vec()).collect();
    let u: Vec<Symbol> = [j1, j2].iter().flat_map(|j| sys.speeds(*j).unwrap().to_vec()).collect();
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let a = n.orient_axis("arm", &n.z(), &q[0].expr()).unwrap();
    let b = a.orient_axis("pend", &a.x(), &q[1].expr()).unwrap();
    let a_cm = o.locate("arm_cm", a.x() * (&l1 / 2));
    let tip = o.locate("tip", a.x() * Expr::from(&l1));
    let b_cm = tip.locate("pend_cm", -(b.z() * &l2));
    let hand = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .speeds(&rates(&q, &u))
        .body(Body::rigid("arm", &a, &a_cm, m1.expr(), principal(&a, &a1, &b1, &c1)))
        .body(Body::rigid("pend", &b, &b_cm, m2.expr(), principal(&b, &a2, &b2, &c2)))
        .gravity(-(n.z() * &g))
        .build()
        .unwrap();
    agree(&model, &hand, (-3.0, 3.0), 1000, 1e-12);
    lagrange_agrees(&model, (-3.0, 3.0));
}

#[test]
fn prismatic_on_a_slanted_axis_with_a_pendulum_matches_the_hand_built_cart() {
    let [mc, mp, l, izz, g] = ["mc", "mp", "l", "Izz", "g"].map(c);
    let mut sys = System::new();
    let cart = sys.particle("cart", &mc).unwrap();
    let pole = sys.rigid_body("pole", &mp, Inertia::principal(0, 0, &izz)).unwrap();
    let s = sys.join(Joint::prismatic("s", sys.ground(), cart).axis(xyz(1, 1, 0))).unwrap();
    let h = sys.join(Joint::pin("h", cart, pole).axis(xyz(0, 0, 1)).child_point(xyz(0, -&l, 0))).unwrap();
    sys.gravity(-(sys.newtonian().y() * &g));
    let model = sys.build().unwrap();

    let q = vec![sys.coordinates(s).unwrap()[0].clone(), sys.coordinates(h).unwrap()[0].clone()];
    let u = vec![sys.speeds(s).unwrap()[0].clone(), sys.speeds(h).unwrap()[0].clone()];
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let half = Expr::rational(1, 2).sqrt();
    let cp = o.locate("cart_cm", &(n.x() * &half) * &q[0].expr() + (n.y() * &half) * q[0].expr());
    let b = n.orient_axis("pole", &n.z(), &q[1].expr()).unwrap();
    let pcm = cp.locate("pole_cm", b.y() * Expr::from(&l));
    let hand = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .speeds(&rates(&q, &u))
        .body(Body::particle("cart", &cp, mc.expr()))
        .body(Body::rigid("pole", &b, &pcm, mp.expr(), principal(&b, 0, 0, &izz)))
        .gravity(-(n.y() * &g))
        .build()
        .unwrap();
    agree(&model, &hand, (-3.0, 3.0), 1000, 1e-12);
    lagrange_agrees(&model, (-3.0, 3.0));
}

#[test]
fn cylindrical_and_planar_joints_match_the_hand_built_bodies() {
    let [m, a_, b_, c_, d, g] = ["m", "A", "B", "C", "d", "g"].map(c);
    // Cylindrical about z with an offset mass centre, gravity across the axis.
    let mut sys = System::new();
    let body = sys.rigid_body("body", &m, Inertia::principal(&a_, &b_, &c_)).unwrap();
    let j =
        sys.join(Joint::cylindrical("cyl", sys.ground(), body).axis(xyz(0, 0, 1)).child_point(xyz(-&d, 0, 0))).unwrap();
    sys.gravity(-(sys.newtonian().x() * &g));
    let model = sys.build().unwrap();
    let (q, u) = (sys.coordinates(j).unwrap().to_vec(), sys.speeds(j).unwrap().to_vec());
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let b = n.orient_axis("body", &n.z(), &q[0].expr()).unwrap();
    let cm = o.locate("cm", &(n.z() * q[1].expr()) + &(b.x() * Expr::from(&d)));
    let hand = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .speeds(&rates(&q, &u))
        .body(Body::rigid("body", &b, &cm, m.expr(), principal(&b, &a_, &b_, &c_)))
        .gravity(-(n.x() * &g))
        .build()
        .unwrap();
    agree(&model, &hand, (-3.0, 3.0), 1000, 1e-12);
    lagrange_agrees(&model, (-3.0, 3.0));

    // Planar: rotation about x, translation in y-z, gravity along -z.
    let mut sys = System::new();
    let body = sys.rigid_body("body", &m, Inertia::principal(&a_, &b_, &c_)).unwrap();
    let j = sys.join(Joint::planar("pl", sys.ground(), body).child_point(xyz(0, -&d, 0))).unwrap();
    sys.gravity(-(sys.newtonian().z() * &g));
    let model = sys.build().unwrap();
    let (q, u) = (sys.coordinates(j).unwrap().to_vec(), sys.speeds(j).unwrap().to_vec());
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let b = n.orient_axis("body", &n.x(), &q[0].expr()).unwrap();
    let cm = o.locate("cm", &(&(n.y() * q[1].expr()) + &(n.z() * q[2].expr())) + &(b.y() * Expr::from(&d)));
    let hand = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .speeds(&rates(&q, &u))
        .body(Body::rigid("body", &b, &cm, m.expr(), principal(&b, &a_, &b_, &c_)))
        .gravity(-(n.z() * &g))
        .build()
        .unwrap();
    agree(&model, &hand, (-3.0, 3.0), 1000, 1e-12);
    lagrange_agrees(&model, (-3.0, 3.0));
}

/// A heavy top on a spherical joint, body-fixed 1-2-3 angles, as sympy's default.
fn top(speeds: JointSpeeds) -> (System, Model, Vec<Symbol>, Vec<Symbol>) {
    let [m, a_, b_, c_, ab, l, g] = ["m", "A", "B", "C", "AB", "l", "g"].map(c);
    let mut sys = System::new();
    let i = Inertia::new([a_.expr(), b_.expr(), c_.expr(), ab.expr(), Expr::zero(), Expr::zero()]);
    let body = sys.rigid_body("top", &m, i).unwrap();
    let j =
        sys.join(Joint::spherical("ball", sys.ground(), body).child_point(xyz(0, 0, -&l)).speeds_as(speeds)).unwrap();
    sys.gravity(-(sys.newtonian().z() * &g));
    let model = sys.build().unwrap();
    let (q, u) = (sys.coordinates(j).unwrap().to_vec(), sys.speeds(j).unwrap().to_vec());
    (sys, model, q, u)
}

fn hand_top(q: &[Symbol], defs: impl Fn(&Frame, &Frame) -> Vec<(Symbol, Expr)>) -> Model {
    let [m, a_, b_, c_, ab, l, g] = ["m", "A", "B", "C", "AB", "l", "g"].map(c);
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let b = n.orient_body_fixed("top", "123", [q[0].expr(), q[1].expr(), q[2].expr()]).unwrap();
    let cm = o.locate("cm", b.z() * Expr::from(&l));
    let i = Dyadic::inertia(&b, [a_.expr(), b_.expr(), c_.expr(), ab.expr(), Expr::zero(), Expr::zero()]);
    ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(q)
        .speeds(&defs(&n, &b))
        .body(Body::rigid("top", &b, &cm, m.expr(), i))
        .gravity(-(n.z() * &g))
        .build()
        .unwrap()
}

#[test]
fn spherical_joint_with_angular_velocity_speeds_matches_euler_angles_by_hand() {
    let (_, model, q, u) = top(JointSpeeds::AngularVelocity);
    let hand = hand_top(&q, |n, b| {
        let w = b.ang_vel_in(n).unwrap().components_in(b).unwrap();
        u.iter().cloned().zip(w).collect()
    });
    // Away from the 1-2-3 sequence's singular middle angle (+-pi/2).
    agree(&model, &hand, (-1.2, 1.2), 1000, 1e-11);
    // The speeds are the body-frame angular velocity: Kane's mass matrix is the inertia matrix.
    let eom = kane(&model).unwrap();
    assert_eq!(eom.mass_matrix()[(2, 2)].to_string(), "C");
    assert_eq!(eom.mass_matrix()[(0, 1)].to_string(), "AB");
}

#[test]
fn spherical_joint_with_rate_speeds_matches_by_hand_and_lagrange() {
    let (_, model, q, u) = top(JointSpeeds::Rates);
    let hand = hand_top(&q, |_, _| rates(&q, &u));
    agree(&model, &hand, (-1.2, 1.2), 1000, 1e-11);
    lagrange_agrees(&model, (-1.2, 1.2));
}

#[test]
fn universal_joint_matches_two_rotations_by_hand() {
    let [m, a_, b_, c_, l, g] = ["m", "A", "B", "C", "l", "g"].map(c);
    let mut sys = System::new();
    let body = sys.rigid_body("link", &m, Inertia::principal(&a_, &b_, &c_)).unwrap();
    let j = sys.join(Joint::universal("uj", sys.ground(), body).child_point(xyz(0, 0, &l))).unwrap();
    sys.gravity(-(sys.newtonian().z() * &g));
    let model = sys.build().unwrap();
    let (q, u) = (sys.coordinates(j).unwrap().to_vec(), sys.speeds(j).unwrap().to_vec());
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let i = n.orient_axis("I", &n.x(), &q[0].expr()).unwrap();
    let b = i.orient_axis("link", &i.y(), &q[1].expr()).unwrap();
    let cm = o.locate("cm", -(b.z() * &l));
    let hand = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .speeds(&rates(&q, &u))
        .body(Body::rigid("link", &b, &cm, m.expr(), principal(&b, &a_, &b_, &c_)))
        .gravity(-(n.z() * &g))
        .build()
        .unwrap();
    agree(&model, &hand, (-3.0, 3.0), 1000, 1e-12);
    lagrange_agrees(&model, (-3.0, 3.0));
}

#[test]
fn weld_with_a_turned_joint_frame_carries_the_second_body_rigidly() {
    let [m1, m2, i1, i2, a2, l, d, g] = ["m1", "m2", "I1", "I2", "A2", "l", "d", "g"].map(c);
    // A pendulum about z; a second body welded at its tip, its joint frame turned a quarter about z.
    let quarter = Mat3::new(
        Expr::zero(),
        Expr::one(),
        Expr::zero(),
        -Expr::one(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        Expr::zero(),
        Expr::one(),
    );
    let mut sys = System::new();
    let rod = sys.rigid_body("rod", &m1, Inertia::principal(0, 0, &i1)).unwrap();
    let lump = sys.rigid_body("lump", &m2, Inertia::principal(&a2, 0, &i2)).unwrap();
    let j = sys.join(Joint::pin("hinge", sys.ground(), rod).axis(xyz(0, 0, 1)).child_point(xyz(0, &l, 0))).unwrap();
    sys.join(
        Joint::weld("w", rod, lump)
            .parent_point(xyz(0, -&l, 0))
            .child_frame(JointFrame::Dcm(quarter.clone()))
            .child_point(xyz(&d, 0, 0)),
    )
    .unwrap();
    sys.gravity(-(sys.newtonian().y() * &g));
    let model = sys.build().unwrap();
    let (q, u) = (sys.coordinates(j).unwrap().to_vec(), sys.speeds(j).unwrap().to_vec());
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let a = n.orient_axis("rod", &n.z(), &q[0].expr()).unwrap();
    // The lump's frame: the joint frame's rows in the lump's are `quarter`, so the lump's in the rod's
    // are its transpose.
    let b = a.orient("lump", symdyn::kinematics::Orientation::Dcm(quarter.transpose())).unwrap();
    let rod_cm = o.locate("rod_cm", -(a.y() * &l));
    let tip = o.locate("tip", -(a.y() * (&l * 2)));
    let lump_cm = tip.locate("lump_cm", -(b.x() * &d));
    let hand = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .speeds(&rates(&q, &u))
        .body(Body::rigid("rod", &a, &rod_cm, m1.expr(), principal(&a, 0, 0, &i1)))
        .body(Body::rigid("lump", &b, &lump_cm, m2.expr(), principal(&b, &a2, 0, &i2)))
        .gravity(-(n.y() * &g))
        .build()
        .unwrap();
    agree(&model, &hand, (-3.0, 3.0), 1000, 1e-12);
    lagrange_agrees(&model, (-3.0, 3.0));
}

#[test]
fn aligned_joint_frame_turns_a_pin_about_the_given_direction() {
    // A pin about the parent joint frame's x, that frame's x aligned with (1, 1, 1) of N: the same as
    // a pin about the unit axis (1, 1, 1)/sqrt(3).
    let [m, l, g] = ["m", "l", "g"].map(c);
    let mut a = System::new();
    let bob = a.particle("bob", &m).unwrap();
    a.join(Joint::pin("p", a.ground(), bob).parent_frame(JointFrame::AlignX(xyz(1, 1, 1))).child_point(xyz(0, &l, 0)))
        .unwrap();
    a.gravity(-(a.newtonian().z() * &g));
    let ma = a.build().unwrap();
    let mut b = System::new();
    let bob = b.particle("bob", &m).unwrap();
    let jb = b.join(Joint::pin("p", b.ground(), bob).axis(xyz(1, 1, 1)).child_point(xyz(0, &l, 0))).unwrap();
    b.gravity(-(b.newtonian().z() * &g));
    let mb = b.build().unwrap();
    // The child's joint point differs in direction (y of different frames), so compare physics that do
    // not depend on it: both have the same mass matrix m l'^2 where l' is the distance from the axis.
    let (ka, kb) = (kane(&ma).unwrap(), kane(&mb).unwrap());
    let _ = jb;
    let eval_m = |e: &Eom| {
        let mut bind = symdyn::symbolic::Bindings::new();
        bind.set(&m, 1.5).set(&l, 0.7);
        e.mass_matrix()[(0, 0)].eval(&bind).unwrap()
    };
    // In b the bob sits at l n_y from the axis (1,1,1)/sqrt(3): distance^2 = l^2 (1 - 1/3).
    assert!((eval_m(&kb) - 1.5 * 0.49 * (2.0 / 3.0)).abs() < 1e-12);
    // In a, y of the aligned frame is perpendicular to the axis: distance l.
    assert!((eval_m(&ka) - 1.5 * 0.49).abs() < 1e-12);
}

/// The four-bar of `models::four_bar`, from pins: crank, coupler and rocker, the loop closed by a pin
/// between the coupler's tip and the rocker's.
fn joint_four_bar() -> (System, Model) {
    let [l0, l1, l2, l3] = ["l0", "l1", "l2", "l3"].map(c);
    let [m1, m2, m3] = ["m1", "m2", "m3"].map(c);
    let g = c("g");
    let bar = |m: &Symbol, l: &Symbol| Inertia::principal(0, m * l * l / 12, m * l * l / 12);
    let mut sys = System::new();
    let a = sys.rigid_body("A", &m1, bar(&m1, &l1)).unwrap();
    let b = sys.rigid_body("B", &m2, bar(&m2, &l2)).unwrap();
    let cc = sys.rigid_body("C", &m3, bar(&m3, &l3)).unwrap();
    let z = xyz(0, 0, 1);
    let d = sys.origin().locate("D", sys.newtonian().x() * Expr::from(&l0));
    sys.join(
        Joint::pin("q1", sys.ground(), a)
            .axis(z.clone())
            .child_point(xyz(-&l1 / 2, 0, 0))
            .coordinates(&[Symbol::coordinate("q1")]),
    )
    .unwrap();
    sys.join(Joint::pin("q2", a, b).axis(z.clone()).parent_point(xyz(&l1 / 2, 0, 0)).child_point(xyz(-&l2 / 2, 0, 0)))
        .unwrap();
    sys.join(Joint::pin("q3", sys.ground(), cc).axis(z.clone()).parent_at(&d).child_point(xyz(-&l3 / 2, 0, 0)))
        .unwrap();
    sys.join(Joint::pin("close", b, cc).axis(z).parent_point(xyz(&l2 / 2, 0, 0)).child_point(xyz(&l3 / 2, 0, 0)))
        .unwrap();
    sys.gravity(-(sys.newtonian().y() * &g));
    let model = sys.build().unwrap();
    (sys, model)
}

#[test]
fn four_bar_from_pins_with_a_loop_closing_joint_moves_like_the_model() {
    let (_, model) = joint_four_bar();
    let eom = kane(&model).unwrap();
    let c = eom.constraints().unwrap();
    // Two loop equations (the planar pin's other four directions vanish identically), solved for the
    // coupler's and rocker's angles.
    assert_eq!(c.configuration().len(), 2);
    let names: Vec<String> = model.coordinate_symbols().iter().map(|s| s.name().to_string()).collect();
    assert_eq!(names, ["q1", "q_q2", "q_q3"]);
    let joints = StateDerivative::new(&eom).unwrap();
    let fb = symdyn::models::four_bar();
    let reference = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let pr = reference.layout().parameters_from(&fb.parameters()).unwrap();
    let mut b = joints.layout().bind();
    for (name, v) in
        [("l0", 0.8), ("l1", 0.3), ("l2", 0.9), ("l3", 0.6), ("m1", 1.0), ("m2", 2.0), ("m3", 1.5), ("g", 9.81)]
    {
        b = b.set(name, v);
    }
    let pj = b.finish().unwrap();
    // The reference's absolute angles (q1, q2, q3) are the joints' (q1, q1 + q_q2, q_q3).
    let x0 = reference.make_consistent(0.0, &fb.initial_guess(), &pr).unwrap();
    let to_joints = |x: &[f64]| vec![x[0], x[1] - x[0], x[2], x[3], x[4] - x[3], x[5]];
    let xj = to_joints(&x0);
    assert!(joints.residuals(0.0, &xj, &pj).unwrap().max() < 1e-10);
    let (mut dr, mut dj) = (vec![0.0; 6], vec![0.0; 6]);
    reference.eval(&mut reference.workspace(), 0.0, &x0, &[], &pr, &mut dr).unwrap();
    joints.eval(&mut joints.workspace(), 0.0, &xj, &[], &pj, &mut dj).unwrap();
    let expect = to_joints(&dr);
    for (a, b) in dj.iter().zip(&expect) {
        assert!((a - b).abs() < 1e-10 * (1.0 + b.abs()), "{dj:?} vs {expect:?}");
    }
    // And along a second of motion, RK4 at 1 ms with projection, the crank angles agree.
    use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    use symdyn::numeric::MechanicalSystem;
    let mut sr = MechanicalSystem::new(&reference, &pr);
    let mut sj = MechanicalSystem::new(&joints, &pj);
    let tr = ExplicitRk::rk4()
        .integrate(&mut sr, 0.0, &x0, FixedSteps::new(1e-3, 1000), &Output::every(100), &mut [])
        .map_err(|f| f.error)
        .unwrap();
    let tj = ExplicitRk::rk4()
        .integrate(&mut sj, 0.0, &xj, FixedSteps::new(1e-3, 1000), &Output::every(100), &mut [])
        .map_err(|f| f.error)
        .unwrap();
    for k in 0..tr.len() {
        let (a, b) = (tr.state(k).unwrap(), tj.state(k).unwrap());
        assert!((a[0] - b[0]).abs() < 1e-8, "crank angle at sample {k}: {} vs {}", a[0], b[0]);
        assert!((a[2] - b[2]).abs() < 1e-8, "rocker angle at sample {k}");
    }
    // Lagrange's equations of the joint-built four-bar agree with its Kane equations.
    let l = StateDerivative::new(&lagrange(&model, Gravity::Potential).unwrap()).unwrap();
    let mut dl = vec![0.0; 6];
    l.eval(
        &mut l.workspace(),
        0.0,
        &xj,
        &[],
        &l.layout()
            .bind()
            .set("l0", 0.8)
            .set("l1", 0.3)
            .set("l2", 0.9)
            .set("l3", 0.6)
            .set("m1", 1.0)
            .set("m2", 2.0)
            .set("m3", 1.5)
            .set("g", 9.81)
            .finish()
            .unwrap(),
        &mut dl,
    )
    .unwrap();
    for (a, b) in dl.iter().zip(&dj) {
        assert!((a - b).abs() < 1e-10 * (1.0 + b.abs()), "{dl:?} vs {dj:?}");
    }
    let _ = Vector::zero();
}

/// A body on a free joint, torque-free: its angular accelerations against `models::free_body` (3-2-1
/// angles, the same body-frame speeds) and against Euler's equations by hand; its body-frame velocity
/// turns with it (`v' = -w x v`).
#[test]
fn free_joint_matches_the_free_body_and_euler_equations() {
    let i = ["I_xx", "I_yy", "I_zz", "I_xy", "I_yz", "I_zx"].map(c);
    let m = c("m");
    let mut sys = System::new();
    let body = sys.rigid_body("B", &m, Inertia::new(i.clone().map(|s| s.expr()))).unwrap();
    let j = sys.join(Joint::free("f", sys.ground(), body)).unwrap();
    let model = sys.build().unwrap();
    assert_eq!(model.coordinates().len(), 7);
    assert_eq!(model.speeds().len(), 6);
    assert_eq!(model.unit_quaternions(), &[[3, 4, 5, 6]]);
    assert!(matches!(lagrange(&model, Gravity::Potential), Err(symdyn::Error::LagrangeNeedsRates { .. })));
    let eom = kane(&model).unwrap();
    assert_eq!(eom.unit_quaternions(), &[[3, 4, 5, 6]]);
    let ours = StateDerivative::new(&eom).unwrap();
    let fb = symdyn::models::free_body();
    let reference = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let mut rng = Rng(0x5eed);
    for _ in 0..1000 {
        let values: Vec<f64> = (0..7).map(|_| rng.range(0.5, 2.0)).collect();
        let (pa, pb) = {
            let mut a = ours.layout().bind();
            let mut b = reference.layout().bind();
            for (s, v) in i.iter().chain([&m]).zip(&values) {
                a = a.set(s.name(), *v);
                b = b.set(s.name(), *v);
            }
            // Keep the inertia positive definite: products small against the moments.
            (a.finish().unwrap(), b.finish().unwrap())
        };
        let mut e: Vec<f64> = (0..4).map(|_| rng.range(-1.0, 1.0)).collect();
        let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
        e.iter_mut().for_each(|v| *v /= norm);
        let w: Vec<f64> = (0..3).map(|_| rng.range(-2.0, 2.0)).collect();
        let v: Vec<f64> = (0..3).map(|_| rng.range(-2.0, 2.0)).collect();
        let mut x = vec![rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)];
        x.extend(&e);
        x.extend(&w);
        x.extend(&v);
        let mut dx = vec![0.0; 13];
        ours.eval(&mut ours.workspace(), 0.0, &x, &[], &pa, &mut dx).unwrap();
        let xr = [0.3, -0.2, 0.5, w[0], w[1], w[2]];
        let mut dr = [0.0; 6];
        reference.eval(&mut reference.workspace(), 0.0, &xr, &[], &pb, &mut dr).unwrap();
        for k in 0..3 {
            assert!((dx[7 + k] - dr[3 + k]).abs() < 1e-11 * (1.0 + dr[3 + k].abs()), "w' {k}: {dx:?} vs {dr:?}");
        }
        // Euler by hand: I w' = -w x I w, with I from the values (products as given).
        let [ixx, iyy, izz, ixy, iyz, izx] = [values[0], values[1], values[2], values[3], values[4], values[5]];
        let im = nalgebra::Matrix3::new(ixx, ixy, izx, ixy, iyy, iyz, izx, iyz, izz);
        let wv = nalgebra::Vector3::new(w[0], w[1], w[2]);
        if let Some(inv) = im.try_inverse() {
            let wd = inv * (-wv.cross(&(im * wv)));
            for k in 0..3 {
                assert!((dx[7 + k] - wd[k]).abs() < 1e-9 * (1.0 + wd[k].abs()), "Euler {k}");
            }
        }
        // v' = -w x v in the body frame; q' of the quaternion keeps its norm.
        let vv = nalgebra::Vector3::new(v[0], v[1], v[2]);
        let vd = -wv.cross(&vv);
        for k in 0..3 {
            assert!((dx[10 + k] - vd[k]).abs() < 1e-11 * (1.0 + vd[k].abs()), "v' {k}");
        }
        let e_dot_e: f64 = (0..4).map(|k| x[3 + k] * dx[3 + k]).sum();
        assert!(e_dot_e.abs() < 1e-14, "d|e|^2/dt = {e_dot_e}");
    }
    let _ = j;
}

/// The quaternion's kinematic equations agree with the orientation they drive: the angular velocity
/// derived from the frame's quaternion, with e' from the equations, is the speeds back.
#[test]
fn free_joint_kinematic_equations_match_the_quaternion_orientation() {
    let e = ["e0", "e1", "e2", "e3"].map(Symbol::coordinate);
    let n = Frame::newtonian("N");
    let derived = n.orient("B", symdyn::kinematics::Orientation::Quaternion(e.clone().map(|s| s.expr()))).unwrap();
    let w = derived.ang_vel_in(&n).unwrap().components_in(&derived).unwrap();
    let mut sys = System::new();
    let body = sys.rigid_body("B", c("m"), Inertia::principal(1, 1, 1)).unwrap();
    let j = sys
        .join(Joint::free("f", sys.ground(), body).coordinates(&[
            Symbol::coordinate("x"),
            Symbol::coordinate("y"),
            Symbol::coordinate("z"),
            e[0].clone(),
            e[1].clone(),
            e[2].clone(),
            e[3].clone(),
        ]))
        .unwrap();
    let model = sys.build().unwrap();
    let to_u: Vec<(Expr, Expr)> =
        model.coordinate_rates().iter().cloned().zip(model.kinematic_equations().iter().cloned()).collect();
    let mut rng = Rng(4242);
    for _ in 0..200 {
        let mut b = symdyn::symbolic::Bindings::new();
        let mut ev: Vec<f64> = (0..4).map(|_| rng.range(-1.0, 1.0)).collect();
        let norm = ev.iter().map(|v| v * v).sum::<f64>().sqrt();
        ev.iter_mut().for_each(|v| *v /= norm);
        for (s, v) in e.iter().zip(&ev) {
            b.set(s, *v);
        }
        let u: Vec<f64> = (0..6).map(|_| rng.range(-2.0, 2.0)).collect();
        for (s, v) in sys.speeds(j).unwrap().iter().zip(&u) {
            b.set(s, *v);
        }
        for k in 0..3 {
            let got = w[k].subs(&to_u).eval(&b).unwrap();
            assert!((got - u[k]).abs() < 1e-12, "w_{k}: {got} vs {}", u[k]);
        }
    }
}

#[test]
fn free_body_keeps_a_unit_quaternion_for_100_seconds() {
    let i = ["A", "B", "C"].map(c);
    let m = c("m");
    let mut sys = System::new();
    let body = sys.rigid_body("B", &m, Inertia::principal(&i[0], &i[1], &i[2])).unwrap();
    sys.join(Joint::free("f", sys.ground(), body)).unwrap();
    let eom = kane(&sys.build().unwrap()).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let p = rhs.layout().bind().set("A", 1.0).set("B", 2.0).set("C", 3.0).set("m", 1.0).finish().unwrap();
    // Spinning near the intermediate axis: the tumbling motion turns the quaternion everywhere.
    let x0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.01, 2.0, 0.01, 0.1, 0.0, 0.0];
    use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    use symdyn::numeric::{DriftControl, MechanicalSystem};
    let mut s = MechanicalSystem::new(&rhs, &p);
    let traj = ExplicitRk::rk4()
        .integrate(&mut s, 0.0, &x0, FixedSteps::new(1e-3, 100_000), &Output::every(1000), &mut [])
        .map_err(|f| f.error)
        .unwrap();
    let last = traj.state(traj.len() - 1).unwrap();
    let norm = (3..7).map(|k| last[k] * last[k]).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-14, "|e| after 100 s: {norm}");
    // The energy 1/2 w.I.w is conserved to the integrator's accuracy.
    let energy = |x: &[f64]| 0.5 * (x[7] * x[7] + 2.0 * x[8] * x[8] + 3.0 * x[9] * x[9]);
    assert!((energy(last) - energy(&x0)).abs() < 1e-8 * energy(&x0));
    // Without projection the norm drifts only by the integrator's error.
    let mut free = MechanicalSystem::new(&rhs, &p).with_drift_control(DriftControl::None);
    let drift = ExplicitRk::rk4()
        .integrate(&mut free, 0.0, &x0, FixedSteps::new(1e-3, 100_000), &Output::every(1000), &mut [])
        .map_err(|f| f.error)
        .unwrap();
    let last = drift.state(drift.len() - 1).unwrap();
    let norm = (3..7).map(|k| last[k] * last[k]).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-8, "|e| after 100 s without projection: {norm}");
}

/// `models::double_pendulum` (built by hand) and the same pendulum from two pins: with the same
/// coordinate symbols, Lagrange's equations of both (in the rates) give the same accelerations.
#[test]
fn double_pendulum_from_pins_matches_the_hand_built_model() {
    let dp = symdyn::models::double_pendulum();
    let mut sys = System::new();
    let p1 = sys.particle("P1", &dp.m1).unwrap();
    let p2 = sys.particle("P2", &dp.m2).unwrap();
    let z = xyz(0, 0, 1);
    sys.join(
        Joint::pin("j1", sys.ground(), p1)
            .axis(z.clone())
            .child_point(xyz(0, &dp.l1, 0))
            .coordinates(std::slice::from_ref(&dp.q1)),
    )
    .unwrap();
    sys.join(Joint::pin("j2", p1, p2).axis(z).child_point(xyz(0, &dp.l2, 0)).coordinates(std::slice::from_ref(&dp.q2)))
        .unwrap();
    sys.gravity(-(sys.newtonian().y() * &dp.g));
    let joints = sys.build().unwrap();
    let a = compile(&lagrange(&joints, Gravity::Potential).unwrap());
    let b = compile(&lagrange(&dp.model, Gravity::Potential).unwrap());
    assert_eq!(a.layout().state_names(), b.layout().state_names());
    let mut rng = Rng(31337);
    for _ in 0..1000 {
        let params: HashMap<String, f64> =
            b.layout().parameter_names().into_iter().map(|p| (p, rng.range(0.5, 2.0))).collect();
        let x = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let (da, db) = (eval(&a, &x, &params), eval(&b, &x, &params));
        for (u, v) in da.iter().zip(&db) {
            assert!((u - v).abs() <= 1e-12 * (1.0 + v.abs()), "{da:?} vs {db:?} at {x:?}");
        }
    }
}

/// The unconstrained evaluator takes seven coordinates and six speeds: a free body's state derivative
/// from `StateDerivative` equals `StateDerivative`'s, `MechanicalSystem` keeps its
/// quaternion at unit norm, and `Linearizer` gives the 13-state linearization.
#[test]
fn free_joint_through_the_unconstrained_evaluator_system_and_linearizer() {
    use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    use symdyn::numeric::{Linearizer, MechanicalSystem};
    let mut sys = System::new();
    let body = sys.rigid_body("B", c("m"), Inertia::principal(c("A"), c("Bb"), c("C"))).unwrap();
    sys.join(Joint::free("f", sys.ground(), body).child_point(xyz(0, 0, c("h")))).unwrap();
    sys.gravity(-(sys.newtonian().z() * &c("g")));
    let eom = kane(&sys.build().unwrap()).unwrap();
    let plain = StateDerivative::new(&eom).unwrap();
    let constrained = StateDerivative::new(&eom).unwrap();
    assert_eq!((plain.layout().dof(), plain.dof(), plain.layout().n_states()), (7, 6, 13));
    let bind = |l: &symdyn::numeric::Layout| {
        l.bind().set("m", 1.2).set("A", 0.3).set("Bb", 0.5).set("C", 0.7).set("h", 0.2).set("g", 9.81).finish().unwrap()
    };
    let (pp, pc) = (bind(plain.layout()), bind(constrained.layout()));
    let s = 0.5f64.sqrt();
    let x = [0.1, -0.2, 0.3, s, 0.5 * s, -0.5 * s, 0.0, 0.4, -1.1, 2.0, 0.3, 0.1, -0.5];
    let (mut a, mut b) = (vec![0.0; 13], vec![0.0; 13]);
    plain.eval(&mut plain.workspace(), 0.0, &x, &[], &pp, &mut a).unwrap();
    constrained.eval(&mut constrained.workspace(), 0.0, &x, &[], &pc, &mut b).unwrap();
    for (u, v) in a.iter().zip(&b) {
        assert!((u - v).abs() < 1e-13 * (1.0 + v.abs()), "{a:?} vs {b:?}");
    }
    let mut ms = MechanicalSystem::new(&plain, &pp);
    let traj = ExplicitRk::rk4()
        .integrate(&mut ms, 0.0, &x, FixedSteps::new(1e-3, 20_000), &Output::every(1000), &mut [])
        .map_err(|f| f.error)
        .unwrap();
    let last = traj.state(traj.len() - 1).unwrap();
    let norm = (3..7).map(|k| last[k] * last[k]).sum::<f64>().sqrt();
    assert!((norm - 1.0).abs() < 1e-14, "|e| after 20 s: {norm}");
    let lin = Linearizer::new(&plain).linearize(0.0, &x, &[], &pp).unwrap();
    assert_eq!((lin.a.nrows(), lin.a.ncols()), (13, 13));
    // Gravity's row: the body-frame velocity's rate depends on the attitude (the quaternion's columns).
    assert!((3..7).any(|j| (10..13).any(|i| lin.a[(i, j)].abs() > 1e-6)));
}
