//! Every bad constrained input is a typed error naming what is wrong.

use symdyn::Error;
use symdyn::dynamics::{Body, ModelBuilder, kane, kane_reduced};
use symdyn::kinematics::{Frame, Point};
use symdyn::models::{four_bar, rolling_disc};
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::Symbol;

/// A particle in space, coordinates x, y, z (speeds the rates).
fn particle() -> (ModelBuilder, [Symbol; 3]) {
    let q = [Symbol::coordinate("x"), Symbol::coordinate("y"), Symbol::coordinate("z")];
    let n = Frame::newtonian("N");
    let p = Point::fixed_in("O", &n)
        .locate("P", &(&(n.x() * q[0].expr()) + &(n.y() * q[1].expr())) + &(n.z() * q[2].expr()));
    let b = ModelBuilder::new(&n).coordinates(&q).body(Body::particle("P", &p, Symbol::constant("m").expr()));
    (b, q)
}

#[test]
fn counts_must_match() {
    let (b, q) = particle();
    let e = b.configuration_constraints(&[q[0].expr() - q[1].expr()]).build().unwrap_err();
    assert!(
        matches!(e, Error::ConstraintCountMismatch { what: "configuration", constraints: 1, dependent: 0, .. }),
        "{e}"
    );
    let (b, q) = particle();
    let e = b.velocity_constraints(&[q[0].dt_n(1) + q[1].dt_n(1)]).build().unwrap_err();
    assert!(matches!(e, Error::ConstraintCountMismatch { constraints: 1, dependent: 0, .. }), "{e}");
    // A configuration constraint needs a dependent speed too (its derivative is a velocity constraint).
    let (b, q) = particle();
    let e = b
        .configuration_constraints(&[q[0].expr() - q[1].expr()])
        .dependent_coordinates(&[q[1].clone()])
        .build()
        .unwrap_err();
    assert!(matches!(e, Error::ConstraintCountMismatch { what2: "speeds", .. }), "{e}");
}

#[test]
fn constraints_may_use_only_what_they_may() {
    let (b, q) = particle();
    let e = b
        .configuration_constraints(&[q[0].dt_n(1) - q[1].expr()])
        .dependent_coordinates(&[q[1].clone()])
        .dependent_speeds(&[q[1].dt_n(1)])
        .build()
        .unwrap_err();
    assert!(matches!(&e, Error::InvalidConstraint { what: "configuration", leaf, .. } if leaf == "x'"), "{e}");
    let (b, q) = particle();
    let f = Symbol::input("F");
    let e = b.velocity_constraints(&[q[0].dt_n(1) + f.expr()]).dependent_speeds(&[q[0].dt_n(1)]).build().unwrap_err();
    assert!(matches!(&e, Error::InvalidConstraint { what: "velocity", leaf, .. } if leaf == "F"), "{e}");
    let (b, q) = particle();
    let e = b.velocity_constraints(&[q[0].dt_n(2)]).dependent_speeds(&[q[0].dt_n(1)]).build().unwrap_err();
    assert!(matches!(e, Error::InvalidConstraint { .. }), "{e}");
    let (b, q) = particle();
    let e = b
        .velocity_constraints(&[q[0].dt_n(1).powi(2) - q[1].dt_n(1)])
        .dependent_speeds(&[q[1].dt_n(1)])
        .build()
        .unwrap_err();
    assert!(matches!(e, Error::NotLinear { .. }), "{e}");
}

#[test]
fn dependent_quantities_must_be_the_models() {
    let (b, q) = particle();
    let e = b
        .configuration_constraints(&[q[0].expr() - q[1].expr()])
        .dependent_coordinates(&[Symbol::coordinate("w")])
        .dependent_speeds(&[q[1].dt_n(1)])
        .build()
        .unwrap_err();
    assert!(matches!(&e, Error::NotACoordinate { name } if name == "w"), "{e}");
    let (b, q) = particle();
    let e = b
        .velocity_constraints(&[q[0].dt_n(1) - q[1].dt_n(1)])
        .dependent_speeds(&[Symbol::speed("v").expr()])
        .build()
        .unwrap_err();
    assert!(matches!(&e, Error::NotASpeed { name } if name == "v"), "{e}");
    let (b, q) = particle();
    let e = b
        .velocity_constraints(&[q[0].dt_n(1) - q[1].dt_n(1), q[0].dt_n(1) - q[2].dt_n(1)])
        .dependent_speeds(&[q[1].dt_n(1), q[1].dt_n(1)])
        .build()
        .unwrap_err();
    assert!(matches!(e, Error::DefinedTwice { .. }), "{e}");
}

#[test]
fn a_split_that_cannot_be_solved_is_named() {
    // x' + y' = 0 says nothing of z': z' cannot be its dependent speed.
    let (b, q) = particle();
    let e =
        b.velocity_constraints(&[q[0].dt_n(1) + q[1].dt_n(1)]).dependent_speeds(&[q[2].dt_n(1)]).build().unwrap_err();
    assert!(matches!(&e, Error::DependentBlockSingular { what: "speeds", names } if names == "z'"), "{e}");
}

#[test]
fn singular_configurations_and_impossible_loops_are_errors_at_evaluation() {
    let fb = four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    // Coupler and rocker in line: their angles' rates are not determined by the crank's.
    let x = [1.0, 0.5, 0.5, 1.0, 0.0, 0.0];
    let mut dx = [0.0; 6];
    let e = rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).unwrap_err();
    assert!(matches!(&e, Error::ConstraintSingular { what: "speeds", state } if state == &x.to_vec()), "{e}");
    // A ground link longer than the other three together: the loop cannot close.
    let mut b = fb.parameters();
    b.set(&fb.lengths[0], 3.0);
    let p = rhs.layout().parameters_from(&b).unwrap();
    let e = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap_err();
    assert!(matches!(e, Error::InconsistentConstraints { .. } | Error::ConstraintSingular { .. }), "{e}");
}

#[test]
fn bad_states_and_lengths_are_refused() {
    let fb = four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut dx = [0.0; 6];
    let mut ws = rhs.workspace();
    let e = rhs.eval(&mut ws, 0.0, &[f64::NAN, 0.4, 1.2, 2.0, 0.0, 0.0], &[], &p, &mut dx).unwrap_err();
    assert!(matches!(&e, Error::NonFiniteState { name, .. } if name == "q1"), "{e}");
    let e = rhs.eval(&mut ws, 0.0, &[1.0; 5], &[], &p, &mut dx).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "state", .. }), "{e}");
    let e = rhs.eval(&mut ws, 0.0, &[1.0; 6], &[], &p, &mut [0.0; 4]).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "state derivative", .. }), "{e}");
    let e = rhs.eval(&mut ws, 0.0, &[1.0; 6], &[1.0], &p, &mut dx).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { what: "inputs", .. }), "{e}");
    let e = rhs.residuals(0.0, &[1.0; 2], &p).unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
    // A workspace of another function.
    let disc = rolling_disc();
    let other = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let e = rhs.eval(&mut other.workspace(), 0.0, &[1.0; 6], &[], &p, &mut dx).unwrap_err();
    assert!(matches!(e, Error::ForeignWorkspace { .. }), "{e}");
}

#[test]
fn one_evaluator_takes_constrained_equations_and_reduced_ones_alike() {
    let fb = StateDerivative::new(&kane(&four_bar().model).unwrap()).unwrap();
    assert!(fb.is_constrained());
    assert_eq!((fb.dependent_speeds().len(), fb.independent_speeds().len()), (2, 1));
    // The symbolic linearization needs an unconstrained system; it says which type linearizes this one.
    let e = symdyn::numeric::symbolic_linearization(&kane(&four_bar().model).unwrap()).unwrap_err();
    assert!(matches!(e, Error::ConstrainedEquations { instead: "numeric::Linearizer" }), "{e}");
    // Kane's equations in the independent speeds (five coordinates, three speeds) are an ODE of their
    // own: the state derivative of those (no constraints) agrees with that of the constrained ones.
    let disc = rolling_disc();
    let reduced = StateDerivative::new(&kane_reduced(&disc.model).unwrap()).unwrap();
    assert_eq!((reduced.layout().dof(), reduced.dof()), (5, 3));
    let full = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let pr = reduced.layout().parameters_from(&disc.parameters()).unwrap();
    let pf = full.layout().parameters_from(&disc.parameters()).unwrap();
    let x = full.make_consistent(0.0, &[0.0, 0.0, 0.3, 0.4, 0.5, 0.6, -0.2, 1.1, 0.0, 0.0], &pf).unwrap();
    let ind = full.independent_speeds().to_vec();
    let mut xr: Vec<f64> = x[..5].to_vec();
    xr.extend(ind.iter().map(|&i| x[5 + i]));
    let (mut dr, mut df) = (vec![0.0; 8], vec![0.0; 10]);
    reduced.eval(&mut reduced.workspace(), 0.0, &xr, &[], &pr, &mut dr).unwrap();
    full.eval(&mut full.workspace(), 0.0, &x, &[], &pf, &mut df).unwrap();
    for k in 0..5 {
        assert!((dr[k] - df[k]).abs() < 1e-10 * (1.0 + df[k].abs()), "q'_{k}: {dr:?} vs {df:?}");
    }
    for (j, &i) in ind.iter().enumerate() {
        assert!((dr[5 + j] - df[5 + i]).abs() < 1e-10 * (1.0 + df[5 + i].abs()), "u'_{i}: {dr:?} vs {df:?}");
    }
}
