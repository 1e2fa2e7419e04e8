//! Models written with decimal numbers compile and evaluate exactly as those written with rationals
//! (regression: float constants made the sharing pass decompose a polynomial into itself, allocating
//! until the process died).

use symdyn::dynamics::{Eom, kane};
use symdyn::models;
use symdyn::numeric::{StateDerivative, Tape};
use symdyn::symbolic::{Bindings, Expr, Symbol};

fn eval_tape(t: &Tape, input: &[f64]) -> Vec<f64> {
    let mut ws = t.workspace::<f64>();
    let mut out = vec![0.0; t.n_outputs()];
    t.eval(&mut ws, input, &mut out).unwrap();
    out
}

/// The value an expression of `x` and `y` should have, written in plain `f64`.
type Reference = fn(f64, f64) -> f64;

#[test]
fn float_constants_compile_like_rationals() {
    let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
    let leaves = [x.clone(), y.clone()];
    let cases: [(Expr, Reference); 3] = [
        (Expr::float(0.1) * &x + Expr::float(0.1) * &y, |x: f64, y: f64| 0.1 * x + 0.1 * y),
        (Expr::float(0.5) * &x - Expr::float(0.5) * &x * &y, |x: f64, y: f64| 0.5 * x - 0.5 * x * y),
        (Expr::float(0.3) * &x * &x + Expr::float(0.3) * &y - Expr::float(0.7), |x: f64, y: f64| {
            0.3 * x * x + 0.3 * y - 0.7
        }),
    ];
    for (e, f) in cases {
        let t = Tape::compile(std::slice::from_ref(&e), &leaves).unwrap();
        for (a, b) in [(0.3, -1.7), (2.5, 0.25), (-4.0, 8.0)] {
            let got = eval_tape(&t, &[a, b])[0];
            let want = f(a, b);
            assert!((got - want).abs() <= 1e-15 * (1.0 + want.abs()), "{e}: {got} against {want}");
        }
    }
    // Exactly what a rational-coefficient expression compiles to when the float is dyadic.
    let half_f = Expr::float(0.5) * &x - Expr::float(0.5) * &x * &y;
    let half_q = Expr::rational(1, 2) * &x - Expr::rational(1, 2) * &x * &y;
    let (tf, tq) = (Tape::compile(&[half_f], &leaves).unwrap(), Tape::compile(&[half_q], &leaves).unwrap());
    assert_eq!(tf.operation_count(), tq.operation_count());
    assert_eq!(eval_tape(&tf, &[0.7, 0.9]), eval_tape(&tq, &[0.7, 0.9]));
}

#[test]
fn non_finite_constants_compile_without_looping() {
    let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
    for k in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = Expr::float(k) * &x + Expr::float(k) * &y;
        let t = Tape::compile(&[e], &[x.clone(), y.clone()]).unwrap();
        let v = eval_tape(&t, &[1.0, 1.0])[0];
        assert!(!v.is_finite());
    }
}

/// Each model with its constants bound as parameters, and with them substituted as float constants.
fn cases() -> Vec<(&'static str, Eom, Bindings)> {
    let mut out = Vec::new();
    let decimal = |eom: &Eom| {
        // Decimal values (never dyadic) spread over a model's plausible range.
        let mut b = Bindings::new();
        for (k, s) in eom.constants().iter().enumerate() {
            b.set(s, 0.3 + 0.7 * ((k as f64 * 0.618_033_988_749_895).fract()) + 0.01 * k as f64);
        }
        b
    };
    let cp = models::cart_pole();
    out.push(("cart_pole", kane(&cp.model).unwrap(), cp.parameters()));
    let chain = models::n_pendulum_cart(4);
    out.push(("n_pendulum_cart(4)", kane(&chain.model).unwrap(), chain.parameters()));
    for (name, eom) in [
        ("double_pendulum", kane(&models::double_pendulum().model).unwrap()),
        ("spinning_top", kane(&models::spinning_top().model).unwrap()),
        ("free_body", kane(&models::free_body().model).unwrap()),
    ] {
        let b = decimal(&eom);
        out.push((name, eom, b));
    }
    let fb = models::four_bar();
    out.push(("four_bar", kane(&fb.model).unwrap(), fb.parameters()));
    let disc = models::rolling_disc();
    out.push(("rolling_disc", kane(&disc.model).unwrap(), disc.parameters()));
    let bike = models::bicycle();
    out.push(("bicycle", kane(&bike.model).unwrap(), bike.benchmark()));
    let arm = models::six_axis_arm().unwrap();
    out.push(("six_axis_arm (UR5 values)", kane(&arm.model).unwrap(), arm.ur5()));
    out
}

/// Decimals reach the code as the user wrote them: `4.9e-12 x + x y` normalized by its first
/// coefficient had put `1/4.9e-12 = 204223803255.97333` into the tape, to be multiplied back.
#[test]
fn decimal_constants_reach_the_tape_as_written() {
    let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
    let e = Expr::float(4.9e-12) * &x + &x * &y * Expr::float(0.089159) + Expr::float(-0.39225) * &y;
    let t = Tape::compile(std::slice::from_ref(&e), &[x.clone(), y.clone()]).unwrap();
    for c in t.constants() {
        assert!(
            [4.9e-12, 0.089159, 0.39225, -0.39225, 0.0, 1.0, -1.0].contains(c),
            "constant {c:e} is not one the user wrote: {:?}",
            t.constants()
        );
    }
    for (a, b) in [(0.3, -1.7), (2.5, 0.25)] {
        let want = 4.9e-12 * a + a * b * 0.089159 - 0.39225 * b;
        let got = eval_tape(&t, &[a, b])[0];
        assert!((got - want).abs() <= 1e-15 * want.abs().max(1.0), "{got} against {want}");
    }
}

fn compile(eom: &Eom) -> StateDerivative {
    StateDerivative::new(eom).unwrap()
}

#[test]
fn every_model_with_float_parameters_matches_bound_parameters() {
    for (name, eom, bindings) in cases() {
        let pairs: Vec<(Expr, Expr)> = eom
            .constants()
            .iter()
            .map(|s| (s.expr(), Expr::float(bindings.get(s, 0).unwrap_or_else(|| panic!("{name}: {s} unbound")))))
            .collect();
        let floats = eom.subs(&pairs);
        assert!(floats.constants().is_empty(), "{name}: {:?} left", floats.constants());
        let (bound, fixed) = (compile(&eom), compile(&floats));
        let p = bound.layout().parameters_from(&bindings).unwrap();
        let none = fixed.layout().bind().finish().unwrap();
        let n = bound.layout().n_states();
        let r = vec![0.2; bound.layout().n_inputs()];
        let (mut wb, mut wf) = (bound.workspace(), fixed.workspace());
        let (mut db, mut df) = (vec![0.0; n], vec![0.0; n]);
        for k in 0..50 {
            // Away from the singular configurations (the top's nutation angle at 0), where x' itself
            // is as uncertain as M's condition number makes it.
            let x: Vec<f64> = (0..n).map(|i| 0.8 + 0.2 * ((k * n + i) as f64 * 0.754_877_666).sin()).collect();
            bound.eval(&mut wb, 0.1, &x, &r, &p, &mut db).unwrap();
            fixed.eval(&mut wf, 0.1, &x, &r, &none, &mut df).unwrap();
            let scale = db.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                // x' carries the solve's conditioning (2e-14 seen on the chain, 3e-14 on the bicycle).
                assert!((db[i] - df[i]).abs() <= 1e-13 * scale, "{name} x'[{i}] at {x:?}: {} against {}", df[i], db[i]);
            }
        }
        // Unconstrained: the compiled mass matrix, forcing and q' themselves agree to 1e-14, whatever
        // the conditioning of the solve that follows.
        if eom.constraints().is_none() {
            let (rb, rf) = (StateDerivative::new(&eom).unwrap(), StateDerivative::new(&floats).unwrap());
            for k in 0..50 {
                let x: Vec<f64> = (0..n).map(|i| 1.5 * ((k * n + i) as f64 * 0.569_840_29).sin()).collect();
                let b = rb.mass_matrix_and_forcing(0.1, &x, &r, &p).unwrap();
                let f = rf.mass_matrix_and_forcing(0.1, &x, &r, &none).unwrap();
                for (u, v) in [(&b.0, &f.0), (&b.1, &f.1), (&b.2, &f.2)] {
                    let scale = u.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                    for (a, c) in u.iter().zip(v) {
                        assert!((a - c).abs() <= 1e-14 * scale, "{name} at {x:?}: {c} against {a}");
                    }
                }
            }
        }
    }
}
