//! Every bad input to the system builder is a typed error that names what is wrong.

use symdyn::Error;
use symdyn::dynamics::ModelBuilder;
use symdyn::kinematics::Point;
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{Inertia, Joint, LinearSpring, Pathway, System, xyz};

fn c(name: &str) -> Symbol {
    Symbol::constant(name)
}

#[test]
fn a_joint_between_a_body_and_itself() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let e = sys.join(Joint::pin("j", a, a)).unwrap_err();
    assert_eq!(e, Error::JointToItself { joint: "j".into(), body: "a".into() });
    assert!(e.to_string().contains("joins body `a` to itself"));
}

#[test]
fn a_parent_not_attached_yet_and_a_body_never_attached() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let b = sys.particle("b", c("m2")).unwrap();
    let e = sys.join(Joint::pin("j", a, b)).unwrap_err();
    assert!(matches!(&e, Error::NotAttached { body, .. } if body == "a"), "{e}");
    assert!(matches!(sys.frame(a), Err(Error::NotAttached { .. })));
    sys.join(Joint::pin("j", sys.ground(), a)).unwrap();
    let e = sys.build().unwrap_err();
    assert!(matches!(&e, Error::NotAttached { body, .. } if body == "b"), "{e}");
}

#[test]
fn a_body_attached_twice_without_closing_a_loop() {
    let mut sys = System::new();
    let a = sys.rigid_body("a", c("m"), Inertia::principal(c("A"), c("B"), c("C"))).unwrap();
    sys.join(Joint::pin("j", sys.ground(), a).axis(xyz(0, 0, 1))).unwrap();
    // A ball joint at the point the pin already holds constrains nothing more.
    let e = sys.join(Joint::spherical("again", sys.ground(), a)).unwrap_err();
    assert_eq!(e, Error::AttachedTwice { body: "a".into(), joint: "again".into() });
}

#[test]
fn names_used_twice_and_bodies_of_another_system() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    assert!(matches!(sys.particle("a", c("m")), Err(Error::DefinedTwice { what: "body", .. })));
    sys.join(Joint::prismatic("s", sys.ground(), a)).unwrap();
    let b = sys.particle("b", c("m")).unwrap();
    assert!(matches!(sys.join(Joint::prismatic("s", a, b)), Err(Error::DefinedTwice { what: "joint", .. })));
    let mut other = System::new();
    let e = other.join(Joint::pin("j", other.ground(), b)).unwrap_err();
    assert_eq!(e, Error::ForeignHandle { what: "body", index: 2 });
}

#[test]
fn a_zero_axis() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let e = sys.join(Joint::pin("j", sys.ground(), a).axis(xyz(0, 0, 0))).unwrap_err();
    assert!(matches!(&e, Error::ZeroVector { what } if what.contains("joint `j`")), "{e}");
    let b = sys.particle("b", c("m")).unwrap();
    let e = sys.join(Joint::universal("u", sys.ground(), b).second_axis(xyz(0, 0, 0))).unwrap_err();
    assert!(matches!(&e, Error::ZeroVector { what } if what.contains("second axis")), "{e}");
}

#[test]
fn a_pathway_of_zero_length() {
    let sys = System::new();
    let o = sys.origin();
    let e = Pathway::linear(o, o).unwrap_err();
    assert_eq!(e, Error::ZeroLengthPathway { what: "linear", a: "O".into(), b: "O".into() });
    let same = o.locate("P", symdyn::kinematics::Vector::zero());
    assert!(matches!(Pathway::linear(o, &same), Err(Error::ZeroLengthPathway { .. })));
    let p = o.locate("Q", sys.newtonian().x() * 2);
    assert!(matches!(Pathway::sphere(o, &p, o, -1), Err(Error::InvalidElement { .. })));
    assert!(matches!(
        Pathway::cylinder(o, &p, o, &symdyn::kinematics::Vector::zero(), 1),
        Err(Error::ZeroVector { .. })
    ));
}

#[test]
fn negative_stiffness_damping_and_friction() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let j = sys.join(Joint::prismatic("s", sys.ground(), a)).unwrap();
    let e = sys.add(&LinearSpring::new(-3, 0, j)).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { element: "linear spring", value, .. } if value == "-3"), "{e}");
    let path = Pathway::linear(sys.origin(), &sys.mass_center(a).unwrap()).unwrap();
    assert!(matches!(sys.add(&LinearSpring::new(1, -1, path)), Err(Error::InvalidElement { .. })));
    assert!(matches!(sys.add(&symdyn::system::LinearDamper::new(-0.5, j)), Err(Error::InvalidElement { .. })));
    let fr = symdyn::system::CoulombFriction::new(0.3, 1, 0, j);
    assert!(matches!(sys.add(&fr), Err(Error::InvalidElement { why, .. }) if why.contains("sharpness")));
    // A symbolic stiffness is the user's to keep positive.
    sys.add(&LinearSpring::new(c("k"), 0, j)).unwrap();
}

#[test]
fn a_joint_load_on_a_coordinate_with_no_conjugate_load() {
    let mut sys = System::new();
    let a = sys.rigid_body("a", c("m"), Inertia::principal(c("A"), c("B"), c("C"))).unwrap();
    let j = sys.join(Joint::spherical("ball", sys.ground(), a)).unwrap();
    let e = sys.add(&LinearSpring::new(c("k"), 0, (j, 1))).unwrap_err();
    assert!(matches!(&e, Error::InvalidElement { value, .. } if value == "q1_ball"), "{e}");
    let e = sys.add(&LinearSpring::new(c("k"), 0, (j, 7))).unwrap_err();
    assert_eq!(e, Error::UnknownIndex { what: "joint coordinate", index: 7, count: 3 });
}

#[test]
fn wrong_coordinates_or_speeds_for_a_joint() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let e = sys.join(Joint::planar("p", sys.ground(), a).coordinates(&[Symbol::coordinate("x")])).unwrap_err();
    assert_eq!(e, Error::LengthMismatch { what: "joint coordinates", expected: 3, got: 1 });
    let e = sys.join(Joint::pin("p", sys.ground(), a).coordinates(&[c("k")])).unwrap_err();
    assert!(matches!(e, Error::NotACoordinate { .. }));
    let e = sys.join(Joint::pin("p", sys.ground(), a).speeds(&[Symbol::input("r")])).unwrap_err();
    assert!(matches!(e, Error::NotASpeed { .. }));
}

#[test]
fn an_over_constrained_loop_cannot_be_solved() {
    // Two pins about z, closed to the ground by a pin about x: its constraints outnumber what the
    // chain can move.
    let [m, l] = [c("m"), c("l")];
    let mut sys = System::new();
    let a = sys.rigid_body("a", &m, Inertia::principal(0, 0, &m)).unwrap();
    let b = sys.rigid_body("b", &m, Inertia::principal(0, 0, &m)).unwrap();
    let z = xyz(0, 0, 1);
    sys.join(Joint::pin("j1", sys.ground(), a).axis(z.clone()).child_point(xyz(-&l, 0, 0))).unwrap();
    sys.join(Joint::pin("j2", a, b).axis(z).parent_point(xyz(&l, 0, 0)).child_point(xyz(-&l, 0, 0))).unwrap();
    let far = sys.origin().locate("D", sys.newtonian().x() * Expr::from(&l));
    sys.join(Joint::pin("close", sys.ground(), b).axis(xyz(1, 0, 0)).parent_at(&far).child_point(xyz(&l, 0, 0)))
        .unwrap();
    let e = sys.build().unwrap_err();
    assert!(
        matches!(&e, Error::LoopUnsolvable { joint, why } if joint == "close" && why.contains("over-constrained")),
        "{e}"
    );
}

#[test]
fn dependent_coordinates_named_by_the_user_that_cannot_be_solved_for() {
    // A four-bar's loop with a pendulum beside it: naming the pendulum's angle as dependent leaves the
    // loop's equations unsolvable, and the error names the choice.
    let [m, l] = [c("m"), c("l")];
    let mut sys = System::new();
    let bodies: Vec<_> =
        ["a", "b", "cc", "dd"].iter().map(|n| sys.rigid_body(n, &m, Inertia::principal(0, 0, &m)).unwrap()).collect();
    let z = xyz(0, 0, 1);
    let j1 = sys.join(Joint::pin("j1", sys.ground(), bodies[0]).axis(z.clone()).child_point(xyz(-&l, 0, 0))).unwrap();
    sys.join(
        Joint::pin("j2", bodies[0], bodies[1]).axis(z.clone()).parent_point(xyz(&l, 0, 0)).child_point(xyz(-&l, 0, 0)),
    )
    .unwrap();
    let d = sys.origin().locate("D", sys.newtonian().x() * Expr::from(&l));
    sys.join(Joint::pin("j3", sys.ground(), bodies[2]).axis(z.clone()).parent_at(&d).child_point(xyz(-&l, 0, 0)))
        .unwrap();
    let jx = sys.join(Joint::pin("jx", sys.ground(), bodies[3]).axis(z.clone()).child_point(xyz(-&l, 0, 0))).unwrap();
    sys.join(Joint::pin("close", bodies[1], bodies[2]).axis(z).parent_point(xyz(&l, 0, 0)).child_point(xyz(&l, 0, 0)))
        .unwrap();
    let chosen = [sys.coordinates(j1).unwrap()[0].clone(), sys.coordinates(jx).unwrap()[0].clone()];
    // Chosen automatically, the loop solves.
    sys.build().unwrap();
    sys.dependent_coordinates(&chosen);
    let e = sys.build().unwrap_err();
    assert!(matches!(&e, Error::DependentBlockSingular { what: "coordinates", names } if names == "q_j1, q_jx"), "{e}");
}

#[test]
fn a_potential_that_depends_on_a_speed() {
    let n = symdyn::kinematics::Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let x = Symbol::coordinate("x");
    let p = o.locate("P", n.x() * x.expr());
    let e = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(std::slice::from_ref(&x))
        .body(symdyn::dynamics::Body::particle("P", &p, c("m").expr()))
        .conservative(x.dt_n(1), Vec::new())
        .build()
        .unwrap_err();
    assert_eq!(e, Error::InvalidPotential { leaf: "x'".into() });
}

#[test]
fn non_finite_axes_are_refused_and_non_finite_offsets_fail_at_evaluation() {
    for bad in [f64::NAN, f64::INFINITY] {
        let mut sys = System::new();
        let a = sys.particle("a", c("m")).unwrap();
        // An axis with a non-finite measure number is refused.
        let e = sys.join(Joint::pin("j", sys.ground(), a).axis(xyz(bad, 0, 1))).unwrap_err();
        assert!(matches!(e, Error::NonFiniteValue { what: "axis measure numbers", index: 0, .. }), "{e}");
        // A non-finite offset builds (it is a number like any other) and evaluation refuses it.
        let mut sys = System::new();
        let a = sys.particle("a", c("m")).unwrap();
        sys.join(Joint::pin("j", sys.ground(), a).axis(xyz(0, 0, 1)).child_point(xyz(bad, 0, 0))).unwrap();
        sys.gravity(-(sys.newtonian().y() * &c("g")));
        let eom = symdyn::dynamics::kane(&sys.build().unwrap()).unwrap();
        let rhs = symdyn::numeric::StateDerivative::new(&eom).unwrap();
        let p = rhs.layout().bind().set("m", 1.0).set("g", 9.81).finish().unwrap();
        let mut dx = [0.0; 2];
        assert!(rhs.eval(&mut rhs.workspace(), 0.0, &[0.1, 0.0], &[], &p, &mut dx).is_err());
    }
}

#[test]
fn names_that_would_print_ambiguously_are_refused_at_build() {
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    sys.join(Joint::pin("two words", sys.ground(), a)).unwrap();
    assert!(matches!(sys.build(), Err(Error::InvalidName { .. })));
    // Two joints naming their coordinates alike.
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    let b = sys.particle("b", c("m2")).unwrap();
    sys.join(Joint::pin("j", sys.ground(), a).coordinates(&[Symbol::coordinate("q")])).unwrap();
    sys.join(Joint::pin("k", a, b).coordinates(&[Symbol::coordinate("q")])).unwrap();
    assert!(matches!(sys.build(), Err(Error::AmbiguousName { .. })));
}
