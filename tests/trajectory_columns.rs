//! What a run records beside its state: the inputs, one column each, and the units the model declares,
//! which label the columns; bad unit declarations are typed errors.

use symdyn::Error;
use symdyn::dynamics::{Body, ModelBuilder, kane};
use symdyn::integrate::{DormandPrince, ExplicitRk, FixedSteps, Output};
use symdyn::kinematics::{Frame, Point};
use symdyn::numeric::{MechanicalSystem, StateDerivative};
use symdyn::symbolic::Symbol;

#[test]
fn a_run_records_its_inputs_with_their_units() {
    let cp = symdyn::models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    // A force known in closed form at every sample: F_c = 3 sin(2t) - 5 x.
    let law = |t: f64, x: &[f64]| 3.0 * (2.0 * t).sin() - 5.0 * x[0];
    let mut sys = MechanicalSystem::new(&rhs, &p).with_inputs(move |t, x, r| r[0] = law(t, x));
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &[0.0, 0.1, 0.0, 0.0], FixedSteps::new(1e-3, 500), &Output::every(7), &mut [])
        .unwrap();
    assert_eq!(traj.column_names(), ["t", "x", "theta", "x'", "theta'", "F_c"]);
    let f = traj.column("F_c").unwrap();
    for (i, (t, x)) in traj.samples().enumerate() {
        assert_eq!(f[i], law(t, x), "sample {i}");
    }
    assert_eq!(traj.label("F_c"), "F_c [N]");
    assert_eq!(traj.label("x'"), "x' [m/s]");
    assert_eq!(traj.label("theta"), "theta [rad]");
    assert_eq!(traj.label("t"), "t [s]");
    let mut csv = Vec::new();
    traj.write_csv(&mut csv).unwrap();
    assert!(String::from_utf8(csv).unwrap().starts_with("t,x,theta,x',theta',F_c\n"));

    // The adaptive integrator records them too; without an input function they are zero.
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let traj = DormandPrince::new(1e-8, 1e-10)
        .integrate(&mut sys, 0.0, &[0.0, 0.1, 0.0, 0.0], 0.5, &Output::every(1), &mut [])
        .unwrap();
    assert!(traj.column("F_c").unwrap().iter().all(|v| *v == 0.0));
}

#[test]
fn a_failed_run_keeps_its_input_columns() {
    let cp = symdyn::models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    // A force that becomes NaN at t = 0.105 s (a mid-step stage) stops the run at 0.1 s.
    let mut sys = MechanicalSystem::new(&rhs, &p).with_inputs(|t, _x, r| r[0] = if t < 0.105 { 1.0 } else { f64::NAN });
    let failure = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &[0.0, 0.1, 0.0, 0.0], FixedSteps::new(1e-2, 100), &Output::every(1), &mut [])
        .unwrap_err();
    let tr = &failure.trajectory;
    assert!(tr.len() > 1 && tr.column("F_c").unwrap().iter().all(|v| *v == 1.0), "{failure}");
}

#[test]
fn units_are_optional_and_checked() {
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let (q, m, k) = (Symbol::coordinate("q"), Symbol::constant("m"), Symbol::constant("k"));
    let p = o.locate("P", n.x() * q.expr());
    let build = |units: &[(&Symbol, &str)]| {
        ModelBuilder::new(&n)
            .coordinates(std::slice::from_ref(&q))
            .body(Body::particle("P", &p, m.expr()))
            .units(units)
            .build()
    };
    // Undeclared: no unit, and the trajectory's time has none either.
    let model = build(&[]).unwrap();
    assert_eq!(model.unit_of(&q), None);
    let layout = symdyn::numeric::Layout::of(&kane(&model).unwrap());
    assert_eq!(layout.state_units(), [None, None]);
    // A rate of a compound unit is bracketed.
    let model = build(&[(&q, "kg m")]).unwrap();
    let layout = symdyn::numeric::Layout::of(&kane(&model).unwrap());
    assert_eq!(layout.state_units(), [Some("kg m".to_string()), Some("(kg m)/s".to_string())]);
    assert!(matches!(build(&[(&q, "m"), (&q, "mm")]), Err(Error::DefinedTwice { what: "unit", .. })));
    assert!(matches!(build(&[(&k, " ")]), Err(Error::InvalidOption { .. })));
    assert!(matches!(build(&[(&k, "m\nm")]), Err(Error::InvalidOption { .. })));

    let mut tr = symdyn::integrate::Trajectory::new(vec!["q".into()]);
    tr.push(0.0, &[1.0]).unwrap();
    assert_eq!(tr.unit("t"), None);
    assert!(matches!(tr.set_unit("nope", "m"), Err(Error::UnknownName { .. })));
    assert!(matches!(tr.set_unit("q", ""), Err(Error::InvalidOption { .. })));
    tr.set_unit("q", "m").unwrap();
    tr.set_unit("q", "mm").unwrap();
    assert_eq!(tr.label("q"), "q [mm]");
}

#[test]
fn a_systems_angles_are_in_radians_unless_declared_otherwise() {
    use symdyn::system::{Inertia, Joint, System, xyz};
    let mut sys = System::new();
    let m = Symbol::constant("m");
    let cart = sys.rigid_body("cart", &m, Inertia::principal(1, 1, 1)).unwrap();
    let arm = sys.rigid_body("arm", &m, Inertia::principal(1, 1, 1)).unwrap();
    let slide = sys.join(Joint::prismatic("slide", sys.ground(), cart).axis(xyz(1, 0, 0))).unwrap();
    let hinge = sys.join(Joint::pin("hinge", cart, arm).axis(xyz(0, 0, 1)).child_point(xyz(0, 1, 0))).unwrap();
    let x = sys.coordinates(slide).unwrap()[0].clone();
    let model = sys.build().unwrap();
    let layout = symdyn::numeric::Layout::of(&kane(&model).unwrap());
    // The slide's length has no unit the system could know; the hinge's angle is in radians.
    assert_eq!(layout.state_units(), [None, Some("rad".into()), None, Some("rad/s".into())]);
    let q = sys.coordinates(hinge).unwrap()[0].clone();
    sys.units(&[(&x, "m"), (&q, "deg")]);
    let layout = symdyn::numeric::Layout::of(&kane(&sys.build().unwrap()).unwrap());
    assert_eq!(layout.state_units(), [Some("m".into()), Some("deg".into()), Some("m/s".into()), Some("deg/s".into())]);
}
