//! The compiled tape, the fused state derivative (unrolled L D Lᵀ) and dual-number evaluation agree with
//! symbolic evaluation (an independent, unshared evaluator) at 1,000 random states and parameter sets per
//! model, and the state derivative's `u'` solves `M u' = f` as nalgebra's LU solves it.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::sync::LazyLock;
use symdyn::dynamics::{Eom, Gravity, Model, kane, kane_by_bodies, lagrange};
use symdyn::models;
use symdyn::numeric::{Dual, StateDerivative};
use symdyn::symbolic::{Bindings, Evaluator, Expr};

struct Case {
    eom: Eom,
    rhs: StateDerivative,
    fused: symdyn::numeric::Tape,
    reference: Evaluator,
}

fn case(eom: Eom) -> Case {
    let rhs = StateDerivative::new(&eom).unwrap();
    let fused = rhs.fused_tape();
    let reference = Evaluator::new(&rhs.expressions());
    Case { eom, rhs, fused, reference }
}

fn both(model: &Model) -> Vec<Case> {
    vec![case(kane(model).unwrap()), case(lagrange(model, Gravity::Potential).unwrap())]
}

static CASES: LazyLock<Vec<(&'static str, Case)>> = LazyLock::new(|| {
    let mut v = Vec::new();
    for c in both(&models::cart_pole().model) {
        v.push(("cart_pole", c));
    }
    for n in [1, 2, 3, 5, 10] {
        for c in both(&models::n_pendulum_cart(n).model) {
            v.push(("n_pendulum_cart", c));
        }
    }
    for c in both(&models::double_pendulum().model) {
        v.push(("double_pendulum", c));
    }
    v.push(("spinning_top", case(kane(&models::spinning_top().model).unwrap())));
    v.push(("free_body", case(kane(&models::free_body().model).unwrap())));
    v
});

/// Compiled inputs `[x; r; p; t]` and the same values as bindings.
fn draw(c: &Case, u: &[f64]) -> (Vec<f64>, Bindings) {
    let l = c.rhs.layout();
    let mut it = u.iter().cycle();
    let mut next = |a: f64, b: f64| a + (b - a) * it.next().unwrap();
    let mut input = Vec::new();
    let mut b = Bindings::new();
    let leaves: Vec<Expr> = l.coordinates().iter().chain(l.speeds()).cloned().collect();
    for (i, leaf) in leaves.iter().enumerate() {
        let v = if i < l.dof() { next(-3.0, 3.0) } else { next(-2.0, 2.0) };
        b.set_leaf(leaf, v).unwrap();
        input.push(v);
    }
    for s in l.inputs() {
        let v = next(-5.0, 5.0);
        b.set(s, v);
        input.push(v);
    }
    for s in l.parameter_symbols() {
        // Masses, lengths, inertias and gravity positive; products of inertia small.
        let v = if s.name().starts_with("I_") && s.name().len() == 4 && s.name()[2..3] != s.name()[3..4] {
            next(-0.1, 0.1)
        } else {
            next(0.5, 2.0)
        };
        b.set(s, v);
        input.push(v);
    }
    input.push(0.0);
    (input, b)
}

fn check(c: &Case, u: &[f64]) -> Result<(), TestCaseError> {
    let (input, b) = draw(c, u);
    let want = c.reference.eval(&b).unwrap();
    let tape = c.rhs.tape();
    let mut ws = tape.workspace::<f64>();
    let mut got = vec![0.0; tape.n_outputs()];
    tape.eval(&mut ws, &input, &mut got).unwrap();
    let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        prop_assert!((g - w).abs() <= 1e-12 * scale, "output {k}: tape {g} vs symbolic {w}");
    }
    // u' from the state derivative against an independent solve of the symbolic M and f.
    let n = c.rhs.dof();
    let m = nalgebra::DMatrix::from_row_slice(n, n, &want[..n * n]);
    let f = nalgebra::DVector::from_column_slice(&want[n * n..n * n + n]);
    let Some(ud) = m.clone().lu().solve(&f) else { return Ok(()) };
    let mut dx = vec![0.0; 2 * n];
    let mut rws = c.rhs.workspace();
    if c.rhs.eval_inputs(&mut rws, &input, &mut dx).is_err() {
        // Only an honestly ill-conditioned M may be refused.
        let sv = m.clone().svd(false, false).singular_values;
        prop_assert!(sv.max() / sv.min() > 1e9, "refused a matrix of condition {}", sv.max() / sv.min());
        return Ok(());
    }
    let cond = rws.last_solve().unwrap().condition;
    let uscale = 1.0 + ud.iter().fold(0.0f64, |m, v| m.abs().max(v.abs()));
    let tol = 1e-12 * cond.max(1.0) * uscale * 10.0;
    for k in 0..n {
        prop_assert!((dx[k] - want[n * n + n + k]).abs() <= 1e-12 * scale, "q'[{k}]");
        prop_assert!((dx[n + k] - ud[k]).abs() <= tol, "u'[{k}]: {} vs {}", dx[n + k], ud[k]);
    }
    // The fused tape (unrolled L D Lᵀ) gives the same x' and positive pivots.
    let mut fws = c.fused.workspace::<f64>();
    let mut fo = vec![0.0; c.fused.n_outputs()];
    c.fused.eval(&mut fws, &input, &mut fo).unwrap();
    for k in 0..2 * n {
        prop_assert!((fo[k] - dx[k]).abs() <= tol, "fused x'[{k}]: {} vs {}", fo[k], dx[k]);
    }
    let x: Vec<f64> = input[..2 * n].to_vec();
    prop_assert!(c.rhs.check_pivots(&fo[2 * n..], &x).is_ok());
    // Dual numbers through the state derivative: d x' / d x_0 against central differences.
    let dinput: Vec<Dual> =
        input.iter().enumerate().map(|(i, v)| Dual { re: *v, du: if i == 0 { 1.0 } else { 0.0 } }).collect();
    let mut dws = c.rhs.workspace_for::<Dual>();
    let mut ddx = vec![Dual::default(); 2 * n];
    c.rhs.eval_inputs(&mut dws, &dinput, &mut ddx).unwrap();
    let h = 1e-6;
    let (mut plus, mut minus) = (input.clone(), input.clone());
    plus[0] += h;
    minus[0] -= h;
    let (mut dp, mut dm) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    c.rhs.eval_inputs(&mut rws, &plus, &mut dp).unwrap();
    c.rhs.eval_inputs(&mut rws, &minus, &mut dm).unwrap();
    for k in 0..2 * n {
        prop_assert!((ddx[k].re - dx[k]).abs() <= tol, "dual value {k}");
        let fd = (dp[k] - dm[k]) / (2.0 * h);
        prop_assert!(
            (ddx[k].du - fd).abs() <= 1e-5 * (1.0 + fd.abs()) * cond.max(1.0).sqrt(),
            "d x'[{k}]/d x0: dual {} vs fd {fd}",
            ddx[k].du
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 1000, rng_seed: RngSeed::Fixed(0x7a9e), failure_persistence: None, ..Config::default() })]

    #[test]
    fn compiled_evaluation_agrees_with_symbolic(u in proptest::collection::vec(0.0f64..1.0, 97)) {
        for (name, c) in CASES.iter() {
            check(c, &u).map_err(|e| TestCaseError::fail(format!("{name} ({:?}): {e}", c.eom.method())))?;
        }
    }
}

#[test]
fn op_counts_of_n_pendulum_cart_mass_matrix_and_forcing() {
    let calls_in = |rhs: &StateDerivative| {
        rhs.tape().instructions().iter().filter(|i| matches!(i, symdyn::numeric::Instr::Call(..))).count()
    };
    let model = models::n_pendulum_cart(10).model;
    // Body by body (the flat form): M and f (and q') of the ten-link chain in at most 1,400 operations,
    // each function call one (sympy's cse: 2,835), with the trigonometric calls on angle sums kept as
    // calls; the default lowering expands sin/cos of sums by the addition formulas: 2 n = 20 calls
    // instead of 110, for more (cheaper) operations.
    let flat = kane_by_bodies(&model).unwrap();
    let keep = symdyn::numeric::TapeOptions { expand_trig_sums: false };
    let kept = StateDerivative::with_options(&flat, symdyn::numeric::Layout::of(&flat), &keep).unwrap();
    assert!(kept.tape().operation_count() <= 1400, "{} operations", kept.tape().operation_count());
    assert!(calls_in(&kept) > 100, "{} calls", calls_in(&kept));
    let fast = StateDerivative::new(&flat).unwrap();
    assert_eq!(calls_in(&fast), 20);
    let flat_ops = fast.tape().operation_count();
    assert!(flat_ops < 1600, "{flat_ops}");
    // Over the tree (what `kane` gives): sines and cosines of single angles only, and no more operations
    // than the flat form's default.
    let nested = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    assert_eq!(calls_in(&nested), 20);
    assert!(nested.tape().operation_count() <= flat_ops, "{} > {flat_ops}", nested.tape().operation_count());
}

#[test]
fn compiling_is_deterministic() {
    // Hash maps are seeded per instance: a tape that depended on their order would differ here.
    for n in [3, 5, 10] {
        let eom = kane(&models::n_pendulum_cart(n).model).unwrap();
        let a = StateDerivative::new(&eom).unwrap();
        let b = StateDerivative::new(&eom).unwrap();
        assert_eq!(a.tape().instructions(), b.tape().instructions(), "n = {n}");
        assert_eq!(a.emit_rust("f").unwrap(), b.emit_rust("f").unwrap(), "n = {n}");
    }
}
