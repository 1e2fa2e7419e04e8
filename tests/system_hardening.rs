//! The third hardening round's findings in the system builder: each input that was taken without a
//! word (or failed later, naming nothing) is refused where it is given, with an error naming it.

use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::kinematics::Frame;
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{
    CoulombFriction, FirstOrderActivation, Inertia, Joint, JointFrame, Musculotendon, Pathway, System, xyz,
};

fn c(name: &str) -> Symbol {
    Symbol::constant(name)
}

#[test]
fn a_body_of_another_system_with_an_index_this_one_has() {
    let mut one = System::new();
    let a = one.particle("a", c("m")).unwrap();
    let mut other = System::new();
    let _b = other.particle("b", c("m")).unwrap();
    // `a` is index 1 in `one`; `other` has a body of index 1 too (`b`), which it used to take.
    let e = other.join(Joint::pin("j", other.ground(), a)).unwrap_err();
    assert_eq!(e, Error::ForeignHandle { what: "body", index: 1 });
    assert!(e.to_string().contains("another System"), "{e}");
    let j = one.join(Joint::pin("j", one.ground(), a)).unwrap();
    let _k = other.join(Joint::pin("k", other.ground(), _b)).unwrap();
    assert_eq!(other.coordinates(j).unwrap_err(), Error::ForeignHandle { what: "joint", index: 0 });
}

#[test]
fn a_body_named_as_the_ground() {
    let mut sys = System::new();
    let e = sys.particle("N", c("m")).unwrap_err();
    assert!(matches!(&e, Error::ReservedName { name, .. } if name == "N"), "{e}");
    assert!(e.to_string().contains("the ground"), "{e}");
}

#[test]
fn constants_and_inputs_declared_twice_or_of_the_wrong_kind() {
    let m = c("m");
    let build = |f: &dyn Fn(&mut System)| {
        let mut sys = System::new();
        let a = sys.particle("a", &m).unwrap();
        sys.join(Joint::prismatic("s", sys.ground(), a)).unwrap();
        f(&mut sys);
        sys.build()
    };
    let r = Symbol::input("r");
    let e = build(&|s| {
        s.constants(std::slice::from_ref(&m)).constants(std::slice::from_ref(&m));
    })
    .unwrap_err();
    assert_eq!(e, Error::DefinedTwice { what: "constant", name: "m".into() });
    let e = build(&|s| {
        s.inputs(std::slice::from_ref(&r)).inputs(std::slice::from_ref(&r));
    })
    .unwrap_err();
    assert_eq!(e, Error::DefinedTwice { what: "input", name: "r".into() });
    let q = Symbol::coordinate("x");
    let e = build(&|s| {
        s.inputs(std::slice::from_ref(&q));
    })
    .unwrap_err();
    assert!(matches!(&e, Error::WrongKind { name, role: "an input", .. } if name == "x"), "{e}");
    let e = build(&|s| {
        s.constants(std::slice::from_ref(&r));
    })
    .unwrap_err();
    assert!(matches!(&e, Error::WrongKind { role: "a constant", .. }), "{e}");
    // Declared once each, both build.
    build(&|s| {
        s.constants(std::slice::from_ref(&m)).inputs(std::slice::from_ref(&r));
    })
    .unwrap();
}

#[test]
fn a_joint_point_not_fixed_in_the_parent() {
    let mut sys = System::new();
    let [m, ia, ib, l, dd] = ["m", "A", "B", "l", "d"].map(c);
    let a = sys.rigid_body("a", &m, Inertia::principal(&ia, &ia, &ia)).unwrap();
    let b = sys.rigid_body("b", &m, Inertia::principal(&ib, &ib, &ib)).unwrap();
    let cc = sys.particle("cc", &m).unwrap();
    sys.join(Joint::pin("ja", sys.ground(), a).child_point(xyz(0, &l, 0))).unwrap();
    sys.join(Joint::pin("jb", a, b).child_point(xyz(0, &l, 0))).unwrap();
    // b's mass centre moves in a (b turns about its own pin): not a point of a.
    let bcm = sys.mass_center(b).unwrap();
    let e = sys.join(Joint::pin("jc", a, cc).parent_at(&bcm)).unwrap_err();
    assert!(matches!(&e, Error::NotFixedInFrame { point, frame, .. } if point == bcm.name() && frame == "a"), "{e}");
    // A point of a's is taken: one made from a's mass centre, and b's joint point on a.
    let pa = sys.point(a, "pa", xyz(&dd, 0, 0)).unwrap();
    sys.join(Joint::pin("jc", a, cc).parent_at(&pa)).unwrap();
    // The ground's own points are fixed in it; a point of a's is not one of the ground's.
    let d = sys.particle("d", &m).unwrap();
    let e = sys.join(Joint::pin("jd", sys.ground(), d).parent_at(&pa)).unwrap_err();
    assert!(matches!(&e, Error::NotFixedInFrame { frame, .. } if frame == "N"), "{e}");
    let o2 = sys.origin().locate("O2", sys.newtonian().x() * 2);
    sys.join(Joint::pin("jd", sys.ground(), d).parent_at(&o2)).unwrap();
    sys.build().unwrap();
}

#[test]
fn wrapping_pathways_with_ends_off_the_surface() {
    let sys = System::new();
    let (n, o) = (sys.newtonian().clone(), sys.origin().clone());
    let a = o.locate("A", n.x() * 2);
    let b = o.locate("B", n.y() * 2);
    // Distance 2 from a unit sphere's centre: refused (the length came out as a quarter circle, 1.5708).
    let e = Pathway::sphere(&a, &b, &o, 1).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { element: "sphere pathway", value, .. } if value == "A"), "{e}");
    Pathway::sphere(&a, &b, &o, 2).unwrap();
    // Symbolic: ends at distance r on a sphere of radius r are on it; of radius R they are not.
    let (r, big_r) = (c("r"), c("R"));
    let ar = o.locate("Ar", n.x() * r.expr());
    let br = o.locate("Br", n.z() * r.expr());
    Pathway::sphere(&ar, &br, &o, &r).unwrap();
    assert!(Pathway::sphere(&ar, &br, &o, &big_r).is_err());
    // A cylinder about z: distance from the axis counts, height along it does not.
    let a = o.locate("Ac", n.x() * 1 + n.z() * 5);
    let b = o.locate("Bc", n.y() * 1);
    Pathway::cylinder(&a, &b, &o, &n.z(), 1).unwrap();
    let far = o.locate("Far", n.y() * 3);
    let e = Pathway::cylinder(&a, &far, &o, &n.z(), 1).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { element: "cylinder pathway", value, .. } if value == "Far"), "{e}");
}

fn slider() -> (System, symdyn::system::JointId) {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let s = sys.join(Joint::prismatic("s", sys.ground(), a)).unwrap();
    (sys, s)
}

#[test]
fn element_parameters_are_checked_where_they_are_given() {
    let (mut sys, s) = slider();
    let e = sys.add(&CoulombFriction::new(0.3, 10, 100, (s, 0)).stribeck(0.5, 0)).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("Stribeck velocity")), "{e}");
    let e = sys.add(&CoulombFriction::new(0.3, -10, 100, (s, 0))).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("normal force")), "{e}");

    let mut act = FirstOrderActivation::de_groote_2016("m");
    act.tau_a = Expr::zero();
    let e = act.add_to(&mut sys).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("tau_a")), "{e}");
    let mut act = FirstOrderActivation::de_groote_2016("m");
    act.tau_d = Expr::float(f64::INFINITY);
    assert!(act.add_to(&mut sys).is_err());

    let insertion = sys.origin().locate("P", sys.newtonian().y() * 3);
    let path = Pathway::linear(sys.origin(), &insertion).unwrap();
    let a = FirstOrderActivation::de_groote_2016("b").activation.expr();
    let mt = |opt: f64, slack: f64| Musculotendon::new(path.clone(), a.clone(), 500, opt, slack);
    let e = sys.add(&mt(f64::INFINITY, 0.2)).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("optimal fibre length")), "{e}");
    let e = sys.add(&mt(0.1, -0.2)).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("tendon slack")), "{e}");
    let e = sys.add(&mt(0.1, 0.2).fiber_damping(-1.0)).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("damping")), "{e}");
    let e = sys.add(&mt(0.1, 0.2).optimal_pennation(2.0)).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { why, .. } if why.contains("pennation")), "{e}");
    sys.add(&mt(0.1, 0.2).optimal_pennation(0.2)).unwrap();
}

#[test]
fn an_axis_is_a_direction_at_any_scale() {
    for s in [1e200, 1e-200, 1.0, 3.5e-320] {
        let mut sys = System::new();
        let a = sys.particle("a", c("m")).unwrap();
        sys.join(Joint::prismatic("s", sys.ground(), a).axis(xyz(0, 0, s))).unwrap();
        let eom = kane(&sys.build().unwrap()).unwrap();
        // A particle sliding along z: M = [m] whatever the axis's length.
        assert_eq!(eom.mass_matrix()[(0, 0)].to_string(), "m", "scale {s}");
    }
}

/// The rotation an `AlignX` frame makes is orthonormal to round-off however close `v` is to -x.
#[test]
fn align_x_near_minus_x() {
    for eps in [0.0, 1e-12, 3e-8, 1e-6, 3e-4, 1e-3, 0.1] {
        let mut sys = System::new();
        let a = sys.rigid_body("a", c("m"), Inertia::principal(c("A"), c("A"), c("A"))).unwrap();
        let v = [Expr::float(-1.0), Expr::float(eps), Expr::float(eps / 2.0)];
        let j = sys
            .join(Joint::pin("p", sys.ground(), a).parent_frame(JointFrame::AlignX(v)))
            .unwrap_or_else(|e| panic!("eps {eps}: {e}"));
        let (p, _) = sys.joint_frames(j).unwrap();
        let m = p.dcm(sys.newtonian()).unwrap();
        let num = |e: &Expr| e.as_number().map(|n| n.to_f64()).unwrap_or(f64::NAN);
        let r: Vec<f64> = (0..9).map(|k| num(&m[(k / 3, k % 3)])).collect();
        let mut worst = 0.0f64;
        for i in 0..3 {
            for k in 0..3 {
                let d: f64 = (0..3).map(|l| r[i * 3 + l] * r[k * 3 + l]).sum();
                worst = worst.max((d - if i == k { 1.0 } else { 0.0 }).abs());
            }
        }
        assert!(worst < 1e-14, "eps {eps}: orthogonality {worst:e}");
        // Its x axis is along v (normalized), expressed in N.
        let norm = (1.0 + 1.25 * eps * eps).sqrt();
        let want = [-1.0 / norm, eps / norm, eps / 2.0 / norm];
        let x_in_n: Vec<f64> = (0..3).map(|k| r[k * 3]).collect::<Vec<_>>();
        let x_row: Vec<f64> = (0..3).map(|k| r[k]).collect::<Vec<_>>();
        let ok = |g: &[f64]| g.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-14);
        assert!(ok(&x_in_n) || ok(&x_row), "eps {eps}: {r:?}");
    }
    let _ = Frame::newtonian("unused");
}

/// A model with no states (a particle welded to the ground) goes through every numeric path.
#[test]
fn a_model_with_no_states() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    sys.join(Joint::weld("w", sys.ground(), a)).unwrap();
    let rhs = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    assert_eq!(rhs.layout().n_states(), 0);
    let p = rhs.layout().bind().set("m", 1.0).finish().unwrap();
    let mut ws = rhs.workspace();
    rhs.eval(&mut ws, 0.0, &[], &[], &p, &mut []).unwrap();
    let mut bws = rhs.batch_workspace();
    rhs.eval_batch(&mut bws, &[0.0, 1.0, 2.0], &[], &[], &p, &mut []).unwrap();
    #[cfg(feature = "rayon")]
    {
        let mut wss = vec![rhs.batch_workspace(), rhs.batch_workspace()];
        rhs.eval_batch_parallel(&mut wss, &[0.0, 1.0, 2.0], &[], &[], &p, &mut []).unwrap();
    }
    let lin = rhs.linearize(0.0, &[], &[], &p).unwrap();
    assert_eq!(lin.a.len(), 0);
    rhs.emit_rust("welded").unwrap();
    rhs.emit_rust_batch("welded").unwrap();
    rhs.emit_c("welded").unwrap();
}

/// A spherical joint's named speeds must say what they are: ported from sympy (rates), they silently
/// became angular-velocity speeds and the equations were off by a relative 2.3.
#[test]
fn a_spherical_joints_named_speeds_need_their_meaning() {
    use symdyn::system::JointSpeeds;
    let m = c("m");
    let u: Vec<Symbol> = ["u1", "u2", "u3"].map(Symbol::speed).to_vec();
    let mut sys = System::new();
    let a = sys.rigid_body("a", &m, Inertia::principal(1, 2, 3)).unwrap();
    let e = sys.join(Joint::spherical("ball", sys.ground(), a).speeds(&u)).unwrap_err();
    assert_eq!(e, Error::SpeedsUnstated { joint: "ball".into() });
    assert!(e.to_string().contains("speeds_as(JointSpeeds::Rates)"), "{e}");
    for choice in [JointSpeeds::Rates, JointSpeeds::AngularVelocity] {
        let mut sys = System::new();
        let a = sys.rigid_body("a", &m, Inertia::principal(1, 2, 3)).unwrap();
        sys.join(Joint::spherical("ball", sys.ground(), a).speeds(&u).speeds_as(choice)).unwrap();
    }
    // Unnamed speeds keep the documented default.
    let mut sys = System::new();
    let a = sys.rigid_body("a", &m, Inertia::principal(1, 2, 3)).unwrap();
    sys.join(Joint::spherical("ball", sys.ground(), a)).unwrap();
}

/// A missing parameter error names every parameter left without a value, not the first; a declared
/// constant the equations never read (an inertia about an axis the body never turns about) may be
/// left unbound.
#[test]
fn missing_parameters_are_named_together_and_unused_ones_are_optional() {
    let [m, l, g, ix, iy, iz] = ["m", "l", "g", "Ix", "Iy", "Iz"].map(c);
    let mut sys = System::new();
    let a = sys.rigid_body("a", &m, Inertia::principal(&ix, &iy, &iz)).unwrap();
    sys.join(Joint::pin("p", sys.ground(), a).axis(xyz(0, 0, 1)).child_point(xyz(0, &l, 0))).unwrap();
    sys.gravity(-(sys.newtonian().y() * &g));
    sys.constants(&[m.clone(), l.clone(), g.clone(), ix.clone(), iy.clone(), iz.clone()]);
    let rhs = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    let layout = rhs.layout();
    assert_eq!(layout.unused_parameters(), [ix.clone(), iy.clone()]);
    let e = layout.bind().set("m", 1.0).finish().unwrap_err();
    assert_eq!(e, Error::MissingParameter { names: vec!["l".into(), "g".into(), "Iz".into()] });
    assert!(e.to_string().contains("l, g, Iz"), "{e}");
    let p = layout.bind().set("m", 1.0).set("l", 0.5).set("g", 9.81).set("Iz", 0.1).finish().unwrap();
    let mut dx = [0.0; 2];
    rhs.eval(&mut rhs.workspace(), 0.0, &[0.3, 0.0], &[], &p, &mut dx).unwrap();
    // theta'' = -m g l sin(theta) / (Iz + m l^2)
    let want = -9.81 * 0.5 * 0.3f64.sin() / (0.1 + 0.25);
    assert!((dx[1] - want).abs() < 1e-14, "{dx:?}");
}

/// Redundant or impossible constraints of the user's are named as theirs, with their count and rank
/// (they were reported as "the loop closed by joint (the velocity constraints) cannot be solved").
#[test]
fn redundant_user_constraints_are_named_with_their_rank() {
    let m = c("m");
    let mut sys = System::new();
    let a = sys.particle("a", &m).unwrap();
    let j = sys.join(Joint::planar("pl", sys.ground(), a)).unwrap();
    let u: Vec<Expr> = sys.speeds(j).unwrap().iter().map(Symbol::expr).collect();
    // u1 = 0 and 2 u1 = 0: one constraint said twice.
    sys.velocity_constraints(&[u[1].clone(), Expr::int(2) * &u[1]]);
    let e = sys.build().unwrap_err();
    assert!(
        matches!(&e, Error::ConstraintsUnsolvable { subject, count: 2, rank: Some(1), .. }
            if subject.contains("2 velocity constraints")),
        "{e}"
    );
    assert!(e.to_string().contains("of rank 1"), "{e}");
    let mut sys2 = System::new();
    let b = sys2.particle("a", &m).unwrap();
    let j2 = sys2.join(Joint::planar("pl", sys2.ground(), b)).unwrap();
    let q2: Vec<Expr> = sys2.coordinates(j2).unwrap().iter().map(Symbol::expr).collect();
    sys2.configuration_constraints(&[q2[1].clone() - 1, q2[1].clone() - 2]);
    let e = sys2.build().unwrap_err();
    assert!(
        matches!(&e, Error::ConstraintsUnsolvable { subject, .. } if subject.contains("2 configuration constraints")),
        "{e}"
    );
}

/// A force element on a loop-closing joint (which made no coordinates) names the joint.
#[test]
fn a_spring_on_a_loop_closing_joint_names_the_joint() {
    use symdyn::system::LinearSpring;
    let [m, l, k] = ["m", "l", "k"].map(c);
    let mut sys = System::new();
    let a = sys.rigid_body("a", &m, Inertia::principal(0, 0, &m)).unwrap();
    let b = sys.rigid_body("b", &m, Inertia::principal(0, 0, &m)).unwrap();
    let z = xyz(0, 0, 1);
    sys.join(Joint::pin("j1", sys.ground(), a).axis(z.clone()).child_point(xyz(-&l, 0, 0))).unwrap();
    sys.join(Joint::pin("j2", a, b).axis(z.clone()).parent_point(xyz(&l, 0, 0)).child_point(xyz(-&l, 0, 0))).unwrap();
    let far = sys.origin().locate("D", sys.newtonian().x() * Expr::from(&l));
    let close =
        sys.join(Joint::spherical("close", sys.ground(), b).parent_at(&far).child_point(xyz(&l, 0, 0))).unwrap();
    let e = sys.add(&LinearSpring::new(&k, 0, (close, 0))).unwrap_err();
    assert!(
        matches!(&e, Error::NotAttached { needed_by, .. } if needed_by.contains("loop-closing joint `close`")),
        "{e}"
    );
}
