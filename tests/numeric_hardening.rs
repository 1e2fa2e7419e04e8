//! Regression tests for the numeric layer's hardening findings, each named after what a user hit:
//! answers that were silently wrong, panics, and errors that named the wrong cause.

use symdyn::Error;
use symdyn::dynamics::{Body, ModelBuilder, kane};
use symdyn::kinematics::{Frame, Point};
use symdyn::numeric::{EmitOptions, Linearizer, StateDerivative, Tape, emit_rust};
use symdyn::symbolic::{Expr, Symbol};

/// A particle on a surface `y = x^k` in the plane (a configuration constraint with a power).
fn on_power_curve(k: i64) -> StateDerivative {
    let (x, y) = (Symbol::coordinate("x"), Symbol::coordinate("y"));
    let n = Frame::newtonian("N");
    let p = Point::fixed_in("O", &n).locate("P", &(n.x() * x.expr()) + &(n.y() * y.expr()));
    let model = ModelBuilder::new(&n)
        .coordinates(&[x.clone(), y.clone()])
        .body(Body::particle("P", &p, Symbol::constant("m").expr()))
        .configuration_constraints(&[y.expr() - x.expr().powi(k)])
        .dependent_coordinates(std::slice::from_ref(&y))
        .dependent_speeds(&[y.dt_n(1)])
        .build()
        .unwrap();
    StateDerivative::new(&kane(&model).unwrap()).unwrap()
}

#[test]
fn powers_beyond_i32_in_a_constrained_model_are_not_truncated() {
    // x^4294967298 at x = 0.5 underflows to 0; cast to i32 it was x^2 = 0.25.
    let rhs = on_power_curve(4_294_967_298);
    let p = rhs.layout().bind().set("m", 1.0).finish().unwrap();
    let r = rhs.residuals(0.0, &[0.5, 0.25, 0.0, 0.0], &p).unwrap();
    assert_eq!(r.configuration, 0.25);
    // x^2147483648 at x = 0.5 is 0, not 2^2147483648 (the i32 cast made the exponent negative).
    let rhs = on_power_curve(2_147_483_648);
    let p = rhs.layout().bind().set("m", 1.0).finish().unwrap();
    assert_eq!(rhs.residuals(0.0, &[0.5, 0.0, 0.0, 0.0], &p).unwrap().configuration, 0.0);
    // Odd exponents keep their sign: (-0.5)^(2^33 + 1) is -0 after underflow; (-1)^(2^62 + 1) = -1.
    let rhs = on_power_curve((1 << 62) + 1);
    let p = rhs.layout().bind().set("m", 1.0).finish().unwrap();
    assert_eq!(rhs.residuals(0.0, &[-1.0, -1.0, 0.0, 0.0], &p).unwrap().configuration, 0.0);
    assert_eq!(rhs.residuals(0.0, &[-1.0, 1.0, 0.0, 0.0], &p).unwrap().configuration, 2.0);
}

#[test]
fn the_most_negative_power_in_a_constrained_model_does_not_overflow() {
    let rhs = on_power_curve(i64::MIN);
    let p = rhs.layout().bind().set("m", 1.0).finish().unwrap();
    // 2^(i64::MIN) = 0, and (-1)^(even) = 1.
    assert_eq!(rhs.residuals(0.0, &[2.0, 0.0, 0.0, 0.0], &p).unwrap().configuration, 0.0);
    assert_eq!(rhs.residuals(0.0, &[-1.0, 1.0, 0.0, 0.0], &p).unwrap().configuration, 0.0);
    // And through the sharing pass of a plain tape.
    let x = Symbol::coordinate("x").expr();
    for k in [i64::MIN, i64::MAX, 1 << 40, -(1 << 40) - 1] {
        let t = Tape::compile(&[x.powi(k)], std::slice::from_ref(&x)).unwrap();
        let mut ws = t.workspace::<f64>();
        let mut out = [0.0];
        t.eval(&mut ws, &[-1.0], &mut out).unwrap();
        assert_eq!(out[0], if k % 2 == 0 { 1.0 } else { -1.0 }, "(-1)^{k}");
    }
}

#[test]
fn linearizing_at_a_non_finite_time_or_an_overflowing_state_is_refused() {
    let cp = symdyn::models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut lin = Linearizer::new(&rhs);
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(lin.linearize(t, &[0.0; 4], &[0.0], &p), Err(Error::NonFiniteValue { what: "t", .. })), "{t}");
    }
    // theta' = 1e200: the centripetal term overflows; eval refuses, and so must linearize.
    let x = [0.0, 0.3, 0.0, 1e200];
    let mut dx = [0.0; 4];
    assert!(rhs.eval(&mut rhs.workspace(), 0.0, &x, &[0.0], &p, &mut dx).is_err());
    assert!(matches!(lin.linearize(0.0, &x, &[0.0], &p), Err(Error::NonFinite { .. })));
    // A finite point still linearizes.
    assert!(lin.linearize(0.0, &[0.0; 4], &[0.0], &p).is_ok());
}

fn particle_with(names: [&str; 2]) -> Result<symdyn::dynamics::Model, Error> {
    let (x, y) = (Symbol::coordinate(names[0]), Symbol::coordinate(names[1]));
    let n = Frame::newtonian("N");
    let p = Point::fixed_in("O", &n).locate("P", &(n.x() * x.expr()) + &(n.y() * y.expr()));
    ModelBuilder::new(&n).coordinates(&[x, y]).body(Body::particle("P", &p, Symbol::constant("m").expr())).build()
}

#[test]
fn state_names_that_clash_or_cannot_be_read_back_are_refused() {
    // Coordinates `x` and `x'` printed the states as x, x', x', x''.
    assert!(matches!(particle_with(["x", "x'"]), Err(Error::InvalidName { .. })));
    for bad in ["a\nb", "", "tab\there", "two words"] {
        assert!(matches!(particle_with(["x", bad]), Err(Error::InvalidName { .. })), "{bad:?}");
    }
    assert!(particle_with(["x", "y_2"]).is_ok());
}

#[test]
fn a_state_name_with_a_newline_reads_back_from_csv() {
    let mut tr = symdyn::integrate::Trajectory::new(vec!["a\nb".into(), "c".into()]);
    tr.push(0.0, &[1.0, 2.0]).unwrap();
    tr.push(0.5, &[3.0, 4.0]).unwrap();
    let mut buf = Vec::new();
    tr.write_csv(&mut buf).unwrap();
    let back = symdyn::integrate::Trajectory::read_csv(&buf[..], 2).unwrap();
    assert_eq!(back, tr);
}

#[test]
fn state_index_names_the_states_it_has() {
    let cp = symdyn::models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let e = rhs.layout().state_index("q1").unwrap_err();
    assert!(matches!(e, Error::UnknownName { what: "state", .. }), "{e}");
    assert!(e.to_string().contains("theta") && !e.to_string().contains("bind"), "{e}");
}

#[test]
fn a_configuration_constraint_without_its_dependent_coordinate_is_refused_at_build() {
    let (x, y, z) = (Symbol::coordinate("x"), Symbol::coordinate("y"), Symbol::coordinate("z"));
    let n = Frame::newtonian("N");
    let p = Point::fixed_in("O", &n).locate("P", &(&(n.x() * x.expr()) + &(n.y() * y.expr())) + &(n.z() * z.expr()));
    let e = ModelBuilder::new(&n)
        .coordinates(&[x.clone(), y.clone(), z.clone()])
        .body(Body::particle("P", &p, Symbol::constant("m").expr()))
        .configuration_constraints(&[x.expr() - y.expr()])
        .dependent_coordinates(std::slice::from_ref(&z))
        .dependent_speeds(&[z.dt_n(1)])
        .build()
        .unwrap_err();
    assert!(matches!(&e, Error::DependentBlockSingular { what: "coordinates", names } if names == "z"), "{e}");
}

/// Compiles Rust source as a library with the toolchain's `rustc`; the compiler's complaint if any.
fn rustc_accepts(src: &str, tag: &str) -> Result<(), String> {
    let dir = std::env::temp_dir().join(format!("symdyn-emit-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("lib.rs");
    std::fs::write(&file, src).unwrap();
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = std::process::Command::new(rustc)
        .args(["--edition", "2021", "--crate-type", "lib", "--emit", "metadata", "-o"])
        .arg(dir.join("lib.rmeta"))
        .arg(&file)
        .output()
        .expect("rustc runs");
    let _ = std::fs::remove_dir_all(&dir);
    if out.status.success() { Ok(()) } else { Err(String::from_utf8_lossy(&out.stderr).into_owned()) }
}

#[test]
fn emitted_rust_compiles_with_constant_operands_and_refuses_bad_names() {
    let x = Symbol::coordinate("x");
    // atan2 with a constant first argument printed `1.0.atan2(input[0])`, which does not compile.
    let roots = [Expr::int(1).atan2(&x.expr()), Expr::float(-2.5).atan2(&x.expr()), Expr::int(3).pow_expr(&x.expr())];
    let tape = Tape::compile(&roots, &[x.expr()]).unwrap();
    let opts = |name: &str| EmitOptions {
        name: name.into(),
        input_names: vec!["x\npub fn evil() {}".into()],
        output_names: vec![],
    };
    let src = emit_rust(&tape, &opts("f")).unwrap();
    assert!(!src.lines().any(|l| l.trim_start().starts_with("pub fn evil")), "{src}");
    rustc_accepts(&src, "tape").unwrap();
    for bad in ["my-rhs", "fn", "", "9lives", "_", "a b", "évite"] {
        assert!(matches!(emit_rust(&tape, &opts(bad)), Err(Error::InvalidName { .. })), "{bad:?}");
    }
    let cp = symdyn::models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    assert!(matches!(rhs.emit_rust("self"), Err(Error::InvalidName { .. })));
    rustc_accepts(&rhs.emit_rust("cart_pole_rhs").unwrap(), "rhs").unwrap();
}

#[test]
fn projection_with_a_nan_or_negative_tolerance_is_refused() {
    let fb = symdyn::models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut ws = rhs.workspace();
    for tol in [f64::NAN, -1.0, -0.0 - 1e-300] {
        // Infeasible: a crank angle the coupler cannot reach is still refused for its tolerance first.
        let mut x = vec![25.0; rhs.layout().n_states()];
        let e = rhs.project(&mut ws, 0.0, &mut x, &p, tol).unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{tol}: {e}");
    }
    // And through a simulation's drift control.
    let x0 = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    let mut sys = symdyn::numeric::MechanicalSystem::new(&rhs, &p)
        .with_drift_control(symdyn::numeric::DriftControl::Projection { tol: f64::NAN });
    let r = symdyn::integrate::ExplicitRk::rk4().integrate(
        &mut sys,
        0.0,
        &x0,
        symdyn::integrate::FixedSteps::new(1e-3, 10),
        &symdyn::integrate::Output::every(1),
        &mut [],
    );
    assert!(matches!(r.unwrap_err().error, Error::InvalidOption { .. }));
}

#[test]
fn constrained_evaluation_at_a_violating_state_has_a_checked_form() {
    let fb = symdyn::models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut ws = rhs.workspace();
    let mut dx = vec![0.0; rhs.layout().n_states()];
    let bad = vec![1.0; rhs.layout().n_states()];
    let res = rhs.residuals(0.0, &bad, &p).unwrap().max();
    assert!(res > 0.1);
    let e = rhs.eval_checked(&mut ws, 0.0, &bad, &[], &p, &mut dx, 1e-9).unwrap_err();
    assert!(matches!(e, Error::InconsistentConstraints { residual, .. } if residual == res), "{e}");
    assert!(matches!(
        rhs.eval_checked(&mut ws, 0.0, &bad, &[], &p, &mut dx, f64::NAN),
        Err(Error::InvalidOption { .. })
    ));
    let x = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    rhs.eval_checked(&mut ws, 0.0, &x, &[], &p, &mut dx, 1e-9).unwrap();
    let mut plain = vec![0.0; dx.len()];
    rhs.eval(&mut ws, 0.0, &x, &[], &p, &mut plain).unwrap();
    assert_eq!(dx, plain);
}

/// Regression: N outputs `k x + y` took 85 s at N = 100,000 (every output's contained-sum search
/// scanned every other's postings). Not a timing assertion: the work is bounded by the structure, and
/// 20,000 outputs compile to their 3 operations each, checked against direct evaluation.
#[test]
fn many_linear_outputs_compile_each_to_its_own_few_operations() {
    let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
    let n = 20_000;
    let roots: Vec<Expr> = (0..n).map(|k| Expr::int(k as i64 + 2) * &x + &y).collect();
    let t = Tape::compile(&roots, &[x, y]).unwrap();
    assert!(t.operation_count() <= 3 * n, "{}", t.operation_count());
    let mut ws = t.workspace::<f64>();
    let mut out = vec![0.0; n];
    t.eval(&mut ws, &[0.5, -1.0], &mut out).unwrap();
    assert!(out.iter().enumerate().all(|(k, v)| *v == (k as f64 + 2.0) * 0.5 - 1.0));
}

/// Regression: `e_k = (e_{k-1} + a)(e_{k-2} + b)` to depth 1,600 took 42 s and 11.5 GB in the
/// sharing pass (every node carried a 4,096-term expansion); past the pass's budget it lowers directly.
#[test]
fn a_deep_dag_of_products_of_sums_compiles_in_proportion() {
    let (a, b) = (Symbol::coordinate("a").expr(), Symbol::coordinate("b").expr());
    let mut e = vec![a.clone(), b.clone()];
    for k in 2..1600 {
        let v = (&e[k - 1] + &a) * (&e[k - 2] + &b);
        e.push(v);
    }
    let t = Tape::compile(&[e[1599].clone(), e[30].clone()], &[a.clone(), b.clone()]).unwrap();
    // Three operations a level: two additions and a product.
    assert!(t.operation_count() <= 3 * 1600, "{}", t.operation_count());
    let mut ws = t.workspace::<f64>();
    let mut out = [0.0; 2];
    // At a = -1, b = 0: e_k = (e_{k-1} - 1) e_{k-2}, from e_0 = -1, e_1 = 0: e_2 = 1, e_3 = 0, ...
    let (mut p, mut q) = (-1.0f64, 0.0f64);
    let mut want30 = 0.0;
    for k in 2..1600 {
        let next = (q - 1.0) * p;
        (p, q) = (q, next);
        if k == 30 {
            want30 = q;
        }
    }
    t.eval(&mut ws, &[-1.0, 0.0], &mut out).unwrap();
    assert_eq!(out, [q, want30]);
}

/// Regression: sin and cos of a sum of N symbols were split by the addition formulas down to single
/// terms (2N calls and 8x the operations; 24 s at N = 1,000 from trying every split): a lone sum's
/// sine stays one call.
#[test]
fn the_sine_of_a_long_sum_stays_one_call() {
    let syms: Vec<Expr> = (0..1000).map(|k| Symbol::coordinate(format!("q{k}")).expr()).collect();
    let s = Expr::sum(&syms);
    let t = Tape::compile(&[s.sin(), s.cos()], &syms).unwrap();
    assert_eq!(t.operation_count(), 999 + 2);
    let x: Vec<f64> = (0..1000).map(|k| 1e-3 * k as f64).collect();
    let mut ws = t.workspace::<f64>();
    let mut out = [0.0; 2];
    t.eval(&mut ws, &x, &mut out).unwrap();
    let total: f64 = x.iter().sum();
    assert!((out[0] - total.sin()).abs() < 1e-12 && (out[1] - total.cos()).abs() < 1e-12);
}

/// Regression (issue 16's finding): constants that cancel out of the equations (I_xx of a body that
/// only turns about z) were no parameters, so binding the model's own parameter set failed with
/// UnknownParameter. Every constant the model mentions is bindable; one it never mentions is an error
/// naming the known ones.
#[test]
fn constants_that_cancel_out_are_still_parameters() {
    let q = Symbol::coordinate("q");
    let (m, ixx, izz) = (Symbol::constant("m"), Symbol::constant("I_xx"), Symbol::constant("I_zz"));
    let n = Frame::newtonian("N");
    let b = n.orient_axis("B", &n.z(), &q.expr()).unwrap();
    let o = Point::fixed_in("O", &n);
    let inertia = symdyn::kinematics::Dyadic::inertia(
        &b,
        [ixx.expr(), ixx.expr(), izz.expr(), Expr::zero(), Expr::zero(), Expr::zero()],
    );
    let model = ModelBuilder::new(&n)
        .coordinates(std::slice::from_ref(&q))
        .body(Body::rigid("B", &b, &o, m.expr(), inertia))
        .load(symdyn::dynamics::Load::torque(&b, n.z() * Symbol::constant("T").expr()))
        .build()
        .unwrap();
    assert!(model.constants().contains(&ixx) && model.constants().contains(&m));
    for eom in [kane(&model).unwrap(), symdyn::dynamics::lagrange(&model, symdyn::dynamics::Gravity::Load).unwrap()] {
        let rhs = StateDerivative::new(&eom).unwrap();
        let p = rhs.layout().bind().set("m", 2.0).set("I_xx", 0.3).set("I_zz", 0.5).set("T", 1.0).finish().unwrap();
        let mut dx = [0.0; 2];
        rhs.eval(&mut rhs.workspace(), 0.0, &[0.0, 0.0], &[], &p, &mut dx).unwrap();
        assert!((dx[1] - 2.0).abs() < 1e-15, "q'' = T / I_zz: {dx:?}");
        let e = rhs.layout().bind().set("A_yy", 1.0).finish().unwrap_err();
        assert!(matches!(&e, Error::UnknownParameter { known, .. } if known.contains("I_xx")), "{e}");
    }
}

/// Regression (issue 16's finding): a load written with q' in a model with defined speeds left `q'`
/// in Kane's equations (`symbol q' has no value`), and one written with the speed broke Lagrange's.
/// Both are rewritten now, and the two methods agree with each other and with the closed form.
#[test]
fn loads_in_rates_or_in_speeds_work_for_kane_and_lagrange() {
    let (q, u) = (Symbol::coordinate("q"), Symbol::speed("u"));
    let (c, izz) = (Symbol::constant("c"), Symbol::constant("I_zz"));
    let n = Frame::newtonian("N");
    let b = n.orient_axis("B", &n.z(), &q.expr()).unwrap();
    let o = Point::fixed_in("O", &n);
    let inertia = symdyn::kinematics::Dyadic::inertia(
        &b,
        [Expr::zero(), Expr::zero(), izz.expr(), Expr::zero(), Expr::zero(), Expr::zero()],
    );
    // u = 2 q' (a scaled speed, so that writing the damper in q' or in u differs symbolically).
    for damper in [-(c.expr() * q.dt_n(1)), -(c.expr() * u.expr()) / 2] {
        let model = ModelBuilder::new(&n)
            .coordinates(std::slice::from_ref(&q))
            .speeds(&[(u.clone(), q.dt_n(1) * 2)])
            .body(Body::rigid("B", &b, &o, Expr::int(1), inertia.clone()))
            .load(symdyn::dynamics::Load::torque(&b, n.z() * damper.clone()))
            .build()
            .unwrap();
        let mut answers = Vec::new();
        for eom in [kane(&model).unwrap(), symdyn::dynamics::lagrange(&model, symdyn::dynamics::Gravity::Load).unwrap()]
        {
            let rhs = StateDerivative::new(&eom).unwrap();
            let p = rhs.layout().bind().set("c", 0.6).set("I_zz", 0.3).finish().unwrap();
            // q' = 0.5: in the speeds u = 1.
            let x = if eom.method() == symdyn::dynamics::Method::Kane { [0.2, 1.0] } else { [0.2, 0.5] };
            let mut dx = [0.0; 2];
            rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).unwrap();
            // q'' = -c q' / I = -1, so u' = -2.
            let qdd = if eom.method() == symdyn::dynamics::Method::Kane { dx[1] / 2.0 } else { dx[1] };
            answers.push(qdd);
        }
        for a in answers {
            assert!((a + 1.0).abs() < 1e-14, "{damper}: q'' = {a}");
        }
    }
}
