//! Bad model input gives a typed error that names the offending item, never a panic.

use symdyn::Error;
use symdyn::dynamics::{Body, Gravity, Load, ModelBuilder, lagrange};
use symdyn::kinematics::{Dyadic, Frame, Point};
use symdyn::models::cart_pole;
use symdyn::symbolic::{Expr, Symbol};

fn setup() -> (Frame, Point, Symbol, Symbol) {
    let n = Frame::newtonian("N");
    (n.clone(), Point::fixed_in("O", &n), Symbol::coordinate("x"), Symbol::constant("m"))
}

#[test]
fn a_coordinate_that_is_not_one() {
    let (n, o, _, m) = setup();
    let c = Symbol::constant("c");
    let p = o.locate("P", n.x() * c.expr());
    let err = ModelBuilder::new(&n).coordinates(&[c]).body(Body::particle("P", &p, m.expr())).build().unwrap_err();
    assert_eq!(err, Error::NotACoordinate { name: "c".into() });
}

#[test]
fn a_speed_that_is_not_one() {
    let (n, _, x, _) = setup();
    let c = Symbol::constant("c");
    let err = ModelBuilder::new(&n).coordinates(std::slice::from_ref(&x)).speeds(&[(c, x.dt_n(1))]).build();
    assert_eq!(err.unwrap_err(), Error::NotASpeed { name: "c".into() });
}

#[test]
fn things_defined_twice() {
    let (n, o, x, m) = setup();
    let p = o.locate("P", n.x() * x.expr());
    let twice = ModelBuilder::new(&n).coordinates(&[x.clone(), x.clone()]).build().unwrap_err();
    assert_eq!(twice, Error::DefinedTwice { what: "coordinate", name: "x".into() });
    let bodies = ModelBuilder::new(&n)
        .coordinates(std::slice::from_ref(&x))
        .body(Body::particle("P", &p, m.expr()))
        .body(Body::particle("P", &p, m.expr()))
        .build()
        .unwrap_err();
    assert_eq!(bodies, Error::DefinedTwice { what: "body", name: "P".into() });
    let u = Symbol::speed("u");
    let speeds = ModelBuilder::new(&n)
        .coordinates(std::slice::from_ref(&x))
        .speeds(&[(u.clone(), x.dt_n(1)), (u, x.dt_n(1))])
        .build();
    assert_eq!(speeds.unwrap_err(), Error::SpeedCountMismatch { speeds: 2, coordinates: 1 });
}

#[test]
fn a_coordinate_without_a_kinematic_equation() {
    let (n, _, x, _) = setup();
    let y = Symbol::coordinate("y");
    let u = [Symbol::speed("u1"), Symbol::speed("u2")];
    let err = ModelBuilder::new(&n)
        .coordinates(&[x.clone(), y])
        .speeds(&[(u[0].clone(), x.dt_n(1)), (u[1].clone(), 2 * x.dt_n(1))])
        .build()
        .unwrap_err();
    assert_eq!(err, Error::MissingKinematicEquation { coordinate: "y".into() });
}

#[test]
fn speed_definitions_that_are_not_linear_or_not_solvable() {
    let (n, _, x, _) = setup();
    let y = Symbol::coordinate("y");
    let u = [Symbol::speed("u1"), Symbol::speed("u2")];
    let nonlinear = ModelBuilder::new(&n)
        .coordinates(std::slice::from_ref(&x))
        .speeds(&[(u[0].clone(), x.dt_n(1).powi(2))])
        .build();
    assert_eq!(nonlinear.unwrap_err(), Error::NotLinear { var: "x'".into() });
    // u1 = x' + y', u2 = 2x' + 2y': singular.
    let singular = ModelBuilder::new(&n)
        .coordinates(&[x.clone(), y.clone()])
        .speeds(&[(u[0].clone(), x.dt_n(1) + y.dt_n(1)), (u[1].clone(), 2 * x.dt_n(1) + 2 * y.dt_n(1))])
        .build();
    assert_eq!(singular.unwrap_err(), Error::KinematicEquationsSingular { coordinate: "y".into() });
}

#[test]
fn a_body_whose_velocity_cannot_be_found() {
    let (n, _, x, m) = setup();
    let loose = Point::new("Q").locate("P", n.x() * x.expr());
    let err = ModelBuilder::new(&n).coordinates(&[x]).body(Body::particle("P", &loose, m.expr())).build().unwrap_err();
    assert_eq!(err, Error::VelocityUnknown { point: "P".into(), frame: "N".into() });
}

#[test]
fn a_body_frame_not_connected_to_n() {
    let (n, o, x, m) = setup();
    let other = Frame::newtonian("M");
    let p = o.locate("P", n.x() * x.expr());
    let err = ModelBuilder::new(&n)
        .coordinates(&[x])
        .body(Body::rigid("B", &other, &p, m.expr(), Dyadic::unit(&other)))
        .build()
        .unwrap_err();
    assert_eq!(err, Error::FramesNotConnected { a: "M".into(), b: "N".into() });
}

#[test]
fn potential_energy_without_an_origin() {
    let (n, o, x, m) = setup();
    let p = o.locate("P", n.y() * x.expr());
    let model = ModelBuilder::new(&n)
        .coordinates(&[x])
        .body(Body::particle("P", &p, m.expr()))
        .gravity(n.y() * Expr::int(-10))
        .build()
        .unwrap();
    assert_eq!(model.potential_energy().unwrap_err(), Error::NoOrigin);
    assert_eq!(lagrange(&model, Gravity::Potential).unwrap_err(), Error::NoOrigin);
    assert!(lagrange(&model, Gravity::Load).is_ok());
}

#[test]
fn newton_euler_loads_on_no_body() {
    let cp = cart_pole();
    let stray = Point::new("S");
    let ne = cp.newton_euler();
    assert_eq!(
        ne.clone().load_on("Z", Load::force(&stray, cp.n.x())).unwrap_err(),
        Error::UnknownBody { name: "Z".into() }
    );
    // A model load at a point that is no body's mass center cannot be assigned automatically.
    let (n, o, x, m) = setup();
    let p = o.locate("P", n.x() * x.expr());
    let q = p.locate("Q", n.y() * Expr::one());
    let model = ModelBuilder::new(&n)
        .coordinates(&[x])
        .body(Body::particle("P", &p, m.expr()))
        .load(Load::force(&q, n.x()))
        .build()
        .unwrap();
    let err = symdyn::dynamics::NewtonEuler::new(&model).equations().unwrap_err();
    assert_eq!(err, Error::UnassignedLoad { point: "Q".into() });
    // Too few unknowns: the system is not square.
    let bad = symdyn::dynamics::NewtonEuler::new(&cp.model);
    assert!(matches!(bad.prepare(), Err(Error::NotSquare { .. })));
}

#[test]
fn speed_definitions_with_second_derivatives_coordinates_or_inputs_are_refused() {
    let (n, o, x, m) = setup();
    let p = o.locate("P", n.x() * x.expr());
    let u = Symbol::speed("u");
    let base = || ModelBuilder::new(&n).coordinates(std::slice::from_ref(&x)).body(Body::particle("P", &p, m.expr()));
    assert_eq!(
        base().speeds(&[(u.clone(), x.dt_n(1) + x.dt_n(2))]).build().unwrap_err(),
        Error::InvalidSpeedDefinition { speed: "u".into(), leaf: "x''".into() }
    );
    let r = Symbol::input("r");
    assert_eq!(
        base().speeds(&[(u.clone(), x.dt_n(1) + r.expr())]).build().unwrap_err(),
        Error::InvalidSpeedDefinition { speed: "u".into(), leaf: "r".into() }
    );
    let y = Symbol::coordinate("y");
    assert_eq!(base().speeds(&[(y.clone(), x.dt_n(1))]).build().unwrap_err(), Error::NotASpeed { name: "y".into() });
    assert_eq!(base().speeds(&[(r, x.dt_n(1))]).build().unwrap_err(), Error::NotASpeed { name: "r".into() });
    assert!(base().speeds(&[(u, x.dt_n(1) * 2)]).build().is_ok());
}

#[test]
fn a_body_on_an_undeclared_function_of_time_is_refused() {
    let (n, o, x, m) = setup();
    let z = Symbol::coordinate("z"); // a coordinate, but not one of the model's
    let p = o.locate("P", n.x() * x.expr() + n.y() * z.expr());
    let err =
        ModelBuilder::new(&n).coordinates(std::slice::from_ref(&x)).body(Body::particle("P", &p, m.expr())).build();
    // Named as the position uses it (the check reads the definitions, not the velocity formed from them).
    assert_eq!(err.unwrap_err(), Error::UndeclaredTimeFunction { name: "z".into(), body: "P".into() });
}

#[test]
fn two_symbols_that_print_alike_are_refused() {
    let (n, o, x, m) = setup();
    let other_m = Symbol::constant("m");
    let p = o.locate("P", n.x() * x.expr());
    let q = p.locate("Q", n.y() * Expr::int(1));
    let err = ModelBuilder::new(&n)
        .coordinates(std::slice::from_ref(&x))
        .body(Body::particle("P", &p, m.expr()))
        .body(Body::particle("Q", &q, other_m.expr()))
        .build();
    assert_eq!(err.unwrap_err(), Error::AmbiguousName { name: "m".into() });
}

/// The speed definitions are solved block by block over the rates each holds (building n independent
/// joints was cubic in n): coupled and uncoupled blocks side by side give q' = W^-1 (u - g).
#[test]
fn speed_definitions_in_independent_blocks_are_solved_each_on_its_own() {
    let (n, _, x, _) = setup();
    let [y, z, w] = ["y", "z", "w"].map(Symbol::coordinate);
    let u = ["u1", "u2", "u3", "u4"].map(Symbol::speed);
    let k = Symbol::constant("k");
    let model = ModelBuilder::new(&n)
        .coordinates(&[x.clone(), y.clone(), z.clone(), w.clone()])
        .speeds(&[
            (u[0].clone(), x.dt_n(1) + y.expr().cos() * y.dt_n(1)),
            (u[1].clone(), y.dt_n(1)),
            (u[2].clone(), 2 * z.dt_n(1) + k.expr()),
            (u[3].clone(), z.dt_n(1) + w.dt_n(1)),
        ])
        .build()
        .unwrap();
    let kin = model.kinematic_equations();
    let want = [
        u[0].expr() - y.expr().cos() * u[1].expr(),
        u[1].expr(),
        (u[2].expr() - k.expr()) / 2,
        u[3].expr() - (u[2].expr() - k.expr()) / 2,
    ];
    for (i, (got, want)) in kin.iter().zip(&want).enumerate() {
        assert!(got.is_equivalent(want).unwrap(), "q'[{i}] = {got}, want {want}");
    }
    // A block with more rates than definitions (z' and w' in one, nothing else) is singular.
    let singular = ModelBuilder::new(&n)
        .coordinates(&[x.clone(), z.clone(), w.clone()])
        .speeds(&[(u[0].clone(), x.dt_n(1)), (u[1].clone(), z.dt_n(1) + w.dt_n(1)), (u[2].clone(), x.expr())])
        .build();
    assert!(matches!(
        singular.unwrap_err(),
        Error::KinematicEquationsSingular { .. } | Error::InvalidSpeedDefinition { .. }
    ));
}
