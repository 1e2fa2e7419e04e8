//! Bad numeric input gives a typed error that names what is wrong: bindings, lengths, values, layouts,
//! and singular or badly conditioned mass matrices.

use symdyn::Error;
use symdyn::dynamics::{Body, Gravity, ModelBuilder, kane, lagrange};
use symdyn::kinematics::{Frame, Point};
use symdyn::models::{cart_pole, double_pendulum, spinning_top};
use symdyn::numeric::{Layout, StateDerivative, Tape};
use symdyn::symbolic::Symbol;

fn cart_pole_rhs() -> (symdyn::models::CartPole, StateDerivative) {
    let cp = cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    (cp, rhs)
}

#[test]
fn a_double_pendulum_without_declared_constants_binds_by_name() {
    // The report: built without `.constants(...)`, positional values used to land on the wrong
    // symbols (M[0,0] = 41.2 instead of 3). By name they cannot.
    let (q1, q2) = (Symbol::coordinate("q1"), Symbol::coordinate("q2"));
    let (m1, m2, l1, l2, g) = (
        Symbol::constant("m1"),
        Symbol::constant("m2"),
        Symbol::constant("l1"),
        Symbol::constant("l2"),
        Symbol::constant("g"),
    );
    let n = Frame::newtonian("N");
    let a = n.orient_axis("A", &n.z(), &q1.expr()).unwrap();
    let b = a.orient_axis("B", &a.z(), &q2.expr()).unwrap();
    let o = Point::fixed_in("O", &n);
    let p1 = o.locate("P1", a.y() * -l1.expr());
    let p2 = p1.locate("P2", b.y() * -l2.expr());
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&[q1, q2])
        .body(Body::particle("P1", &p1, m1.expr()))
        .body(Body::particle("P2", &p2, m2.expr()))
        .gravity(n.y() * -g.expr())
        .build()
        .unwrap();
    let rhs = StateDerivative::new(&lagrange(&model, Gravity::Potential).unwrap()).unwrap();
    let p = rhs
        .layout()
        .bind()
        .set("m1", 2.0)
        .set("m2", 1.0)
        .set("l1", 1.0)
        .set("l2", 1.0)
        .set("g", 9.81)
        .finish()
        .unwrap();
    let (m, _, _) = rhs.mass_matrix_and_forcing(0.0, &[0.0; 4], &[], &p).unwrap();
    // M[0,0] = (m1 + m2) l1^2 + m2 l2^2 + 2 m2 l1 l2 cos q2 = 3 + 1 + 2 = 6 at q2 = 0 (hand derivation).
    assert_eq!(m[0], 6.0);
    assert_eq!(m[3], 1.0); // m2 l2^2
}

#[test]
fn unknown_missing_and_ambiguous_parameters() {
    let (cp, rhs) = cart_pole_rhs();
    let l = rhs.layout();
    assert!(matches!(l.bind().set("mass", 1.0).finish(), Err(Error::UnknownParameter { name, .. }) if name == "mass"));
    assert_eq!(
        l.bind().set("m_A", 10.0).finish().unwrap_err(),
        Error::MissingParameter { names: ["m_B", "L", "I_zz", "g"].map(String::from).to_vec() }
    );
    assert!(
        matches!(l.bind().set(&cp.g, f64::NAN).finish(), Err(Error::NonFiniteParameter { name, .. }) if name == "g")
    );
    // Two different symbols that print alike are refused when the model is built
    // (tests/dynamics_errors.rs), so binding by name is never ambiguous.
}

#[test]
fn parameters_of_another_layout_are_refused() {
    let (cp, rhs) = cart_pole_rhs();
    let top = spinning_top();
    let top_rhs = StateDerivative::new(&kane(&top.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut dx = [0.0; 6];
    assert_eq!(
        top_rhs.eval(&mut top_rhs.workspace(), 0.0, &[0.1, 0.5, 0.2, 0.0, 0.0, 1.0], &[], &p, &mut dx).unwrap_err(),
        Error::LayoutMismatch
    );
    // Kane and Lagrange of one model share a layout's parameters.
    let lag = StateDerivative::new(&lagrange(&cp.model, Gravity::Potential).unwrap()).unwrap();
    let mut dx = [0.0; 4];
    assert!(lag.eval(&mut lag.workspace(), 0.0, &[0.0, 0.1, 0.0, 0.0], &[0.0], &p, &mut dx).is_ok());
}

#[test]
fn wrong_lengths_and_non_finite_values() {
    let (cp, rhs) = cart_pole_rhs();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut ws = rhs.workspace();
    let mut dx = [0.0; 4];
    assert_eq!(
        rhs.eval(&mut ws, 0.0, &[0.0; 3], &[0.0], &p, &mut dx).unwrap_err(),
        Error::LengthMismatch { what: "state", expected: 4, got: 3 }
    );
    assert_eq!(
        rhs.eval(&mut ws, 0.0, &[0.0; 4], &[], &p, &mut dx).unwrap_err(),
        Error::LengthMismatch { what: "inputs", expected: 1, got: 0 }
    );
    assert_eq!(
        rhs.eval(&mut ws, 0.0, &[0.0; 4], &[0.0], &p, &mut [0.0; 5]).unwrap_err(),
        Error::LengthMismatch { what: "state derivative", expected: 4, got: 5 }
    );
    assert!(matches!(
        rhs.eval(&mut ws, 0.0, &[0.0, f64::NAN, 0.0, 0.0], &[0.0], &p, &mut dx),
        Err(Error::NonFiniteState { name, .. }) if name == "theta"
    ));
    assert!(matches!(
        rhs.eval(&mut ws, 0.0, &[0.0, 0.0, 0.0, f64::INFINITY], &[0.0], &p, &mut dx),
        Err(Error::NonFiniteState { name, .. }) if name == "theta'"
    ));
    assert!(matches!(
        rhs.eval(&mut ws, 0.0, &[0.0; 4], &[f64::NAN], &p, &mut dx),
        Err(Error::NonFiniteValue { what: "inputs", index: 0, .. })
    ));
    assert!(matches!(
        rhs.eval(&mut ws, f64::INFINITY, &[0.0; 4], &[0.0], &p, &mut dx),
        Err(Error::NonFiniteValue { what: "t", .. })
    ));
    // A result that overflows names the state.
    let huge = [0.0, 0.1, 0.0, 1e300];
    assert!(matches!(rhs.eval(&mut ws, 0.0, &huge, &[0.0], &p, &mut dx), Err(Error::NonFinite { .. })));
}

#[test]
fn a_singular_mass_matrix_names_the_state() {
    let n = Frame::newtonian("N");
    let (x, m) = (Symbol::coordinate("x"), Symbol::constant("m"));
    let p = Point::fixed_in("O", &n).locate("P", n.x() * x.expr());
    let model = ModelBuilder::new(&n).coordinates(&[x]).body(Body::particle("P", &p, m.expr())).build().unwrap();
    let rhs = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    let params = rhs.layout().bind().set("m", 0.0).finish().unwrap();
    let err = rhs.eval(&mut rhs.workspace(), 0.0, &[0.25, 0.0], &[], &params, &mut [0.0; 2]).unwrap_err();
    assert_eq!(err, Error::SingularMassMatrix { state: "[x=0.25, x'=0]".into() });
}

#[test]
fn a_badly_conditioned_mass_matrix_is_flagged_and_the_limit_can_be_moved() {
    // Lagrange's equations of the 3-1-3 top use Euler-angle rates, singular at theta = 0: M loses rank
    // like sin(theta)^2, so at theta = 1e-7 the condition is about 1e14.
    let top = spinning_top();
    let rhs = StateDerivative::new(&lagrange(&top.model, Gravity::Potential).unwrap()).unwrap();
    let mut b = rhs.layout().bind();
    for s in rhs.layout().parameter_symbols() {
        let v = if matches!(s.name(), "I_xy" | "I_yz" | "I_zx") { 0.0 } else { 1.0 };
        b = b.set(s, v);
    }
    let p = b.finish().unwrap();
    let theta = rhs.layout().state_index("theta").unwrap();
    let mut x = vec![0.1, 0.5, 0.2, 0.3, -0.2, 1.0];
    x[theta] = 1e-7;
    let mut dx = vec![0.0; 6];
    let mut ws = rhs.workspace();
    match rhs.eval(&mut ws, 0.0, &x, &[], &p, &mut dx).unwrap_err() {
        Error::IllConditioned { estimate, limit, state } => {
            assert!(estimate > limit && limit == symdyn::numeric::DEFAULT_CONDITION_LIMIT);
            assert!(state.contains("theta=0.0000001"), "{state}");
        }
        e => panic!("unexpected {e}"),
    }
    let loose = rhs.clone().with_condition_limit(f64::INFINITY);
    loose.eval(&mut ws, 0.0, &x, &[], &p, &mut dx).unwrap();
    assert!(ws.last_solve().unwrap().condition > 1e12);
    // Away from the singular angle the same matrix is well conditioned.
    x[theta] = 1.0;
    rhs.eval(&mut ws, 0.0, &x, &[], &p, &mut dx).unwrap();
    assert!(ws.last_solve().unwrap().condition < 1e3);
}

#[test]
fn an_indefinite_mass_matrix_falls_back_to_lu() {
    // A negative mass gives M = [-1]: not positive definite, not singular; LU solves it.
    let n = Frame::newtonian("N");
    let (x, m, f) = (Symbol::coordinate("x"), Symbol::constant("m"), Symbol::input("F"));
    let p = Point::fixed_in("O", &n).locate("P", n.x() * x.expr());
    let model = ModelBuilder::new(&n)
        .coordinates(&[x])
        .body(Body::particle("P", &p, m.expr()))
        .load(symdyn::dynamics::Load::force(&p, n.x() * f.expr()))
        .build()
        .unwrap();
    let rhs = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    let params = rhs.layout().bind().set("m", -2.0).finish().unwrap();
    let mut ws = rhs.workspace();
    let mut dx = [0.0; 2];
    rhs.eval(&mut ws, 0.0, &[0.0, 1.5], &[3.0], &params, &mut dx).unwrap();
    assert_eq!(dx, [1.5, -1.5]);
    assert_eq!(ws.last_solve().unwrap().factorization, symdyn::numeric::Factorization::Lu);
}

#[test]
fn compiling_with_a_leaf_outside_the_layout() {
    let (x, y) = (Symbol::coordinate("x"), Symbol::coordinate("y"));
    assert_eq!(
        Tape::compile(&[x.expr() * y.expr()], &[x.expr()]).unwrap_err(),
        Error::UnboundSymbol { name: "y".into() }
    );
    assert_eq!(
        Tape::compile(&[x.dt_n(2)], &[x.expr(), x.dt_n(1)]).unwrap_err(),
        Error::UnboundSymbol { name: "x''".into() }
    );
    assert!(matches!(Tape::compile(&[x.expr()], &[x.expr() * 2]), Err(Error::NotASymbol { .. })));
    let tape = Tape::compile(&[x.expr()], &[x.expr()]).unwrap();
    let mut ws = tape.workspace::<f64>();
    assert_eq!(
        tape.eval(&mut ws, &[1.0, 2.0], &mut [0.0]).unwrap_err(),
        Error::LengthMismatch { what: "tape inputs", expected: 1, got: 2 }
    );
    assert_eq!(
        tape.eval(&mut ws, &[1.0], &mut [0.0, 0.0]).unwrap_err(),
        Error::LengthMismatch { what: "tape outputs", expected: 1, got: 2 }
    );
    let other = Tape::compile(&[x.expr().sin() + 1], &[x.expr()]).unwrap();
    assert!(matches!(
        other.eval(&mut ws, &[1.0], &mut [0.0]),
        Err(Error::ForeignWorkspace { what: "tape", maker: "workspace" })
    ));
}

#[test]
fn layout_orders_are_chosen_explicitly() {
    let dp = double_pendulum();
    let eom = lagrange(&dp.model, Gravity::Potential).unwrap();
    let layout = Layout::of(&eom);
    assert_eq!(layout.parameter_names(), ["m1", "m2", "l1", "l2", "g"]);
    let re = layout
        .clone()
        .with_parameter_order(&[dp.g.clone(), dp.l2.clone(), dp.l1.clone(), dp.m2.clone(), dp.m1.clone()])
        .unwrap();
    assert_eq!(re.parameter_names(), ["g", "l2", "l1", "m2", "m1"]);
    assert_eq!(
        layout.clone().with_parameter_order(std::slice::from_ref(&dp.g)).unwrap_err(),
        Error::MissingParameter { names: layout.parameter_names().into_iter().filter(|n| n != "g").collect() }
    );
    assert!(matches!(
        layout.clone().with_parameter_order(&[Symbol::constant("zeta")]),
        Err(Error::UnknownParameter { name, .. }) if name == "zeta"
    ));
    // The same values, bound by name, give the same numbers in either order.
    let a = StateDerivative::with_layout(&eom, layout.clone()).unwrap();
    let b = StateDerivative::with_layout(&eom, re.clone()).unwrap();
    let bind = |l: &Layout| {
        l.bind().set("m1", 1.0).set("m2", 2.0).set("l1", 0.5).set("l2", 1.5).set("g", 9.81).finish().unwrap()
    };
    let x = [0.3, -0.2, 0.1, 0.4];
    let (mut da, mut db) = ([0.0; 4], [0.0; 4]);
    a.eval(&mut a.workspace(), 0.0, &x, &[], &bind(&layout), &mut da).unwrap();
    b.eval(&mut b.workspace(), 0.0, &x, &[], &bind(&re), &mut db).unwrap();
    assert_eq!(da, db);
    assert_eq!(layout.state_index("q2'").unwrap(), 3);
    assert!(matches!(layout.state_index("nope"), Err(Error::UnknownName { what: "state", .. })));
}

#[test]
fn a_workspace_of_another_function_is_refused() {
    let (cp, rhs) = cart_pole_rhs();
    let chain = symdyn::models::n_pendulum_cart(3);
    let other = StateDerivative::new(&kane(&chain.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut foreign = other.workspace();
    assert!(matches!(
        rhs.eval(&mut foreign, 0.0, &[0.0; 4], &[0.0], &p, &mut [0.0; 4]),
        Err(Error::ForeignWorkspace { what: "state derivative", maker: "workspace" })
    ));
}

/// Regression: `2x + 1` evaluated in the workspace of `3x + 5` (same size) gave 35, with the other
/// tape's constants; the same for state derivatives of one model compiled twice and for projection.
#[test]
fn a_workspace_of_the_same_size_from_another_function_is_refused() {
    let x = symdyn::symbolic::Symbol::coordinate("x").expr();
    let (a, b) = (
        Tape::compile(&[&x * 2 + 1], std::slice::from_ref(&x)).unwrap(),
        Tape::compile(&[&x * 3 + 5], std::slice::from_ref(&x)).unwrap(),
    );
    let mut wb = b.workspace::<f64>();
    let mut out = [0.0];
    assert_eq!(a.eval(&mut wb, &[10.0], &mut out), Err(Error::ForeignWorkspace { what: "tape", maker: "workspace" }));
    // A clone is the same program with the same constants: its workspaces serve both.
    let mut wa = a.clone().workspace::<f64>();
    a.eval(&mut wa, &[10.0], &mut out).unwrap();
    assert_eq!(out, [21.0]);
    let (cp, rhs) = cart_pole_rhs();
    let twin = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut w = twin.workspace();
    assert!(matches!(rhs.eval(&mut w, 0.0, &[0.0; 4], &[0.0], &p, &mut [0.0; 4]), Err(Error::ForeignWorkspace { .. })));
    let fb = symdyn::models::four_bar();
    let eom = kane(&fb.model).unwrap();
    let (c1, c2) =
        (symdyn::numeric::StateDerivative::new(&eom).unwrap(), symdyn::numeric::StateDerivative::new(&eom).unwrap());
    let pf = c1.layout().parameters_from(&fb.parameters()).unwrap();
    let mut x0 = fb.initial_guess();
    let mut w2 = c2.workspace();
    assert!(matches!(c1.project(&mut w2, 0.0, &mut x0, &pf, 1e-12), Err(Error::ForeignWorkspace { .. })));
    let mut dx = vec![0.0; x0.len()];
    assert!(matches!(c1.eval(&mut w2, 0.0, &x0, &[], &pf, &mut dx), Err(Error::ForeignWorkspace { .. })));
}

#[test]
fn link_lengths_that_make_the_mass_matrix_hopeless_are_flagged_by_both_methods() {
    // Lengths alternating 1e-4 and 1e3: Kane and Lagrange used to answer 86 % apart with no signal.
    let chain = symdyn::models::n_pendulum_cart(4);
    let mut b = chain.parameters();
    for (i, l) in chain.l.iter().enumerate() {
        b.set(l, if i % 2 == 0 { 1e-4 } else { 1e3 });
    }
    let x = [0.0, 0.3, -0.2, 0.4, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
    for eom in [kane(&chain.model).unwrap(), lagrange(&chain.model, Gravity::Potential).unwrap()] {
        let rhs = StateDerivative::new(&eom).unwrap();
        let p = rhs.layout().parameters_from(&b).unwrap();
        let err = rhs.eval(&mut rhs.workspace(), 0.0, &x, &[0.0], &p, &mut [0.0; 10]).unwrap_err();
        assert!(matches!(err, Error::IllConditioned { .. } | Error::SingularMassMatrix { .. }), "{err}");
    }
}

#[test]
fn a_simulation_refuses_and_solves_what_the_state_derivative_does() {
    // A MechanicalSystem runs the fused tape (M's L D Lᵀ unrolled); where that cannot answer it
    // falls back to the checked evaluation, so its errors and results are the state derivative's.
    use symdyn::integrate::OdeSystem;
    use symdyn::numeric::MechanicalSystem;
    let (cp, rhs) = cart_pole_rhs();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let mut dx = [0.0; 4];
    // The cart's position appears nowhere in x' (the fused tape's x' would be finite): refused.
    let e = sys.rhs(0.0, &[f64::INFINITY, 0.1, 0.0, 0.0], &mut dx).unwrap_err();
    assert!(matches!(e, Error::NonFiniteState { ref name, .. } if name == "x"), "{e}");
    // A fine state: the interpreter's x' to rounding.
    let x = [0.3, -1.1, 0.4, 2.0];
    let mut want = [0.0; 4];
    rhs.eval(&mut rhs.workspace(), 0.0, &x, &[1.5], &p, &mut want).unwrap();
    let mut driven = MechanicalSystem::new(&rhs, &p).with_inputs(|_t, _x, r| r[0] = 1.5);
    driven.rhs(0.0, &x, &mut dx).unwrap();
    for (a, b) in dx.iter().zip(want) {
        assert!((a - b).abs() <= 1e-14 * b.abs().max(1.0), "{dx:?} against {want:?}");
    }
    // A negative mass (M = [-2], indefinite): the fused tape's pivot check fails, the pivoted LU
    // solves it.
    let n = Frame::newtonian("N");
    let (q, m, f) = (Symbol::coordinate("x"), Symbol::constant("m"), Symbol::input("F"));
    let pt = Point::fixed_in("O", &n).locate("P", n.x() * q.expr());
    let model = ModelBuilder::new(&n)
        .coordinates(&[q])
        .body(Body::particle("P", &pt, m.expr()))
        .load(symdyn::dynamics::Load::force(&pt, n.x() * f.expr()))
        .build()
        .unwrap();
    let rhs = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    let params = rhs.layout().bind().set("m", -2.0).finish().unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &params).with_inputs(|_t, _x, r| r[0] = 3.0);
    let mut dx = [0.0; 2];
    sys.rhs(0.0, &[0.0, 1.5], &mut dx).unwrap();
    assert_eq!(dx, [1.5, -1.5]);
    // A zero mass: the state derivative's error, naming the state.
    let params = rhs.layout().bind().set("m", 0.0).finish().unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &params);
    let e = sys.rhs(0.0, &[0.25, 0.0], &mut dx).unwrap_err();
    assert_eq!(e, Error::SingularMassMatrix { state: "[x=0.25, x'=0]".into() });
}
