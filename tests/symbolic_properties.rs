//! Property tests of the scalar layer against an independent naive tree evaluator.
//!
//! Random expression trees are generated as a plain recursive type (`Raw`), evaluated naively in `f64`
//! (with a running round-off bound), and also built as canonical `Expr`s through the public operators.
//! Canonical construction, expansion and trig reduction must not change the value; derivatives must match
//! finite differences; commuted and re-associated operations must be the very same node.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use symdyn::symbolic::{Bindings, Expr, Symbol};

const NVARS: usize = 3;

#[derive(Clone, Debug)]
enum Raw {
    Int(i64),
    Rat(i64, i64),
    Var(usize),
    Add(Box<Raw>, Box<Raw>),
    Sub(Box<Raw>, Box<Raw>),
    Mul(Box<Raw>, Box<Raw>),
    Div(Box<Raw>, Box<Raw>),
    Pow(Box<Raw>, i64),
    Sin(Box<Raw>),
    Cos(Box<Raw>),
    Exp(Box<Raw>),
    /// sqrt(a^2 + 1): defined everywhere.
    SqrtSq1(Box<Raw>),
}

fn raw() -> impl Strategy<Value = Raw> {
    let leaf = prop_oneof![
        (-3i64..=3).prop_map(Raw::Int),
        ((-5i64..=5), (1i64..=4)).prop_map(|(a, b)| Raw::Rat(a, b)),
        (0..NVARS).prop_map(Raw::Var),
        (0..NVARS).prop_map(Raw::Var),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Sub(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Div(Box::new(a), Box::new(b))),
            (inner.clone(), -2i64..=3).prop_map(|(a, k)| Raw::Pow(Box::new(a), k)),
            inner.clone().prop_map(|a| Raw::Sin(Box::new(a))),
            inner.clone().prop_map(|a| Raw::Cos(Box::new(a))),
            inner.clone().prop_map(|a| Raw::Exp(Box::new(a))),
            inner.prop_map(|a| Raw::SqrtSq1(Box::new(a))),
        ]
    })
}

/// Value, a bound on its accumulated round-off, and the smallest |divisor| met (to stay off poles).
#[derive(Clone, Copy, Debug)]
struct Naive {
    v: f64,
    err: f64,
    min_div: f64,
}

const EPS: f64 = 1.2e-16;

fn naive(r: &Raw, x: &[f64]) -> Naive {
    let n = |v: f64, err: f64, min_div: f64| Naive { v, err: err + EPS * v.abs(), min_div };
    match r {
        Raw::Int(k) => n(*k as f64, 0.0, f64::INFINITY),
        Raw::Rat(a, b) => n(*a as f64 / *b as f64, 0.0, f64::INFINITY),
        Raw::Var(i) => n(x[*i], 0.0, f64::INFINITY),
        Raw::Add(a, b) | Raw::Sub(a, b) => {
            let (a, b) = (naive(a, x), naive(b, x));
            let v = if matches!(r, Raw::Add(..)) { a.v + b.v } else { a.v - b.v };
            n(v, a.err + b.err + EPS * (a.v.abs() + b.v.abs()), a.min_div.min(b.min_div))
        }
        Raw::Mul(a, b) => {
            let (a, b) = (naive(a, x), naive(b, x));
            n(a.v * b.v, a.v.abs() * b.err + b.v.abs() * a.err, a.min_div.min(b.min_div))
        }
        Raw::Div(a, b) => {
            let (a, b) = (naive(a, x), naive(b, x));
            let err = a.err / b.v.abs() + a.v.abs() * b.err / (b.v * b.v);
            n(a.v / b.v, err, a.min_div.min(b.min_div).min(b.v.abs()))
        }
        Raw::Pow(a, k) => {
            let a = naive(a, x);
            let md = if *k < 0 { a.min_div.min(a.v.abs()) } else { a.min_div };
            let d = (*k as f64) * a.v.powi((*k - 1) as i32);
            n(a.v.powi(*k as i32), d.abs() * a.err, md)
        }
        Raw::Sin(a) => {
            let a = naive(a, x);
            n(a.v.sin(), a.err, a.min_div)
        }
        Raw::Cos(a) => {
            let a = naive(a, x);
            n(a.v.cos(), a.err, a.min_div)
        }
        Raw::Exp(a) => {
            let a = naive(a, x);
            n(a.v.exp(), a.v.exp() * a.err, a.min_div)
        }
        Raw::SqrtSq1(a) => {
            let a = naive(a, x);
            n((a.v * a.v + 1.0).sqrt(), a.err, a.min_div)
        }
    }
}

fn build(r: &Raw, vars: &[Expr]) -> Expr {
    match r {
        Raw::Int(k) => Expr::int(*k),
        Raw::Rat(a, b) => Expr::rational(*a, *b),
        Raw::Var(i) => vars[*i].clone(),
        Raw::Add(a, b) => build(a, vars) + build(b, vars),
        Raw::Sub(a, b) => build(a, vars) - build(b, vars),
        Raw::Mul(a, b) => build(a, vars) * build(b, vars),
        Raw::Div(a, b) => build(a, vars) / build(b, vars),
        Raw::Pow(a, k) => build(a, vars).powi(*k),
        Raw::Sin(a) => build(a, vars).sin(),
        Raw::Cos(a) => build(a, vars).cos(),
        Raw::Exp(a) => build(a, vars).exp(),
        Raw::SqrtSq1(a) => (build(a, vars).powi(2) + 1).sqrt(),
    }
}

struct Vars {
    syms: Vec<Symbol>,
    exprs: Vec<Expr>,
}

fn vars() -> Vars {
    let syms: Vec<Symbol> = ["a", "b", "c"].iter().map(|n| Symbol::constant(*n)).collect();
    let exprs = syms.iter().map(Symbol::expr).collect();
    Vars { syms, exprs }
}

fn bind(v: &Vars, x: &[f64]) -> Bindings {
    let mut b = Bindings::new();
    for (s, val) in v.syms.iter().zip(x) {
        b.set(s, *val);
    }
    b
}

/// A naive value that is safe to compare: finite, moderate, and away from poles.
fn usable(nv: &Naive) -> bool {
    nv.v.is_finite() && nv.v.abs() < 1e8 && nv.err < 1e-6 && nv.min_div > 1e-3
}

fn close(got: f64, want: &Naive) -> bool {
    (got - want.v).abs() <= 1e-9 * want.v.abs() + 1e3 * want.err + 1e-12
}

fn config(cases: u32, seed: u64) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(seed), failure_persistence: None, ..Config::default() }
}

fn point() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(-2.0f64..2.0, NVARS)
}

proptest! {
    #![proptest_config(config(2000, 0x5eed_0001))]

    #[test]
    fn canonical_construction_preserves_value(r in raw(), x in point()) {
        let nv = naive(&r, &x);
        prop_assume!(usable(&nv));
        let v = vars();
        let e = build(&r, &v.exprs);
        let got = e.eval(&bind(&v, &x)).unwrap();
        prop_assert!(close(got, &nv), "{e}: got {got}, want {nv:?}");
    }

    #[test]
    fn expansion_preserves_value(r in raw(), x in point()) {
        let nv = naive(&r, &x);
        prop_assume!(usable(&nv));
        let v = vars();
        let e = build(&r, &v.exprs).expand().unwrap();
        let got = e.eval(&bind(&v, &x)).unwrap();
        // Expansion changes the rounding order (a product of sums becomes a sum of products); allow for
        // the cancellation that brings.
        let tol = Naive { err: nv.err * 1e3 + 1e-12 * (1.0 + nv.v.abs()), ..nv };
        prop_assert!(close(got, &tol), "{e}: got {got}, want {nv:?}");
    }

    #[test]
    fn trig_reduction_preserves_value(r in raw(), x in point()) {
        let nv = naive(&r, &x);
        prop_assume!(usable(&nv));
        let v = vars();
        let e = build(&r, &v.exprs).trig_reduce().unwrap();
        let got = e.eval(&bind(&v, &x)).unwrap();
        let tol = Naive { err: nv.err * 1e3 + 1e-12 * (1.0 + nv.v.abs()), ..nv };
        prop_assert!(close(got, &tol), "{e}: got {got}, want {nv:?}");
    }

    #[test]
    fn trigsimp_preserves_value(r in raw(), x in point()) {
        let nv = naive(&r, &x);
        prop_assume!(usable(&nv));
        let v = vars();
        let Ok(e) = build(&r, &v.exprs).trigsimp() else {
            prop_assume!(false);
            unreachable!()
        };
        let got = e.eval(&bind(&v, &x));
        prop_assume!(got.is_ok());
        let got = got.unwrap();
        let tol = Naive { err: nv.err * 1e3 + 1e-9 * (1.0 + nv.v.abs()), ..nv };
        prop_assert!(close(got, &tol), "{e}: got {got}, want {nv:?}");
    }

    #[test]
    fn derivative_matches_finite_difference(r in raw(), x in point(), i in 0..NVARS) {
        let v = vars();
        let at = |d: f64| {
            let mut y = x.clone();
            y[i] += d;
            naive(&r, &y)
        };
        // Five-point central differences at h and h/2; their difference bounds the truncation error.
        let fd = |h: f64| {
            let s = [at(-2.0 * h), at(-h), at(h), at(2.0 * h)];
            let ok = s.iter().all(|s| usable(s) && s.v.abs() < 1e3 && s.min_div > 0.05);
            (ok, (s[0].v - 8.0 * s[1].v + 8.0 * s[2].v - s[3].v) / (12.0 * h))
        };
        let ((ok1, fd1), (ok2, fd2)) = (fd(1e-3), fd(5e-4));
        prop_assume!(ok1 && ok2 && usable(&at(0.0)));
        let d = build(&r, &v.exprs).diff(&v.exprs[i]).unwrap();
        let got = d.eval(&bind(&v, &x)).unwrap();
        let (fd, trunc) = (fd2, (fd1 - fd2).abs());
        prop_assert!((got - fd).abs() <= 2.0 * trunc + 1e-7 * (1.0 + fd.abs()), "d/d{i} {d}: got {got}, fd {fd}");
    }

    #[test]
    fn reverse_mode_gradient_matches_forward_derivatives(r in raw(), x in point()) {
        // One reverse pass (`gradient`) against one forward pass per variable (`diff`): equal values
        // wherever both are finite.
        let v = vars();
        let e = build(&r, &v.exprs);
        let Some(g) = symdyn::symbolic::gradient(&e, &v.exprs) else {
            prop_assume!(false);
            unreachable!()
        };
        let b = bind(&v, &x);
        for (i, gi) in g.iter().enumerate() {
            let (got, want) = (gi.eval(&b), e.diff(&v.exprs[i]).unwrap().eval(&b));
            if let (Ok(got), Ok(want)) = (got, want) {
                prop_assume!(got.is_finite() && want.is_finite() && want.abs() < 1e6);
                prop_assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()), "d/d{i} of {e}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn commuted_and_reassociated_operations_are_one_node(a in raw(), b in raw(), c in raw()) {
        let v = vars();
        let (a, b, c) = (build(&a, &v.exprs), build(&b, &v.exprs), build(&c, &v.exprs));
        prop_assert_eq!(&a + &b, &b + &a);
        prop_assert_eq!((&a + &b) + &c, &a + (&b + &c));
        prop_assert_eq!(&a * &b, &b * &a);
        prop_assert_eq!(&a * (&b * &c), (&a * &b) * &c);
    }

    #[test]
    fn pythagorean_identity_reduces_to_one(r in raw()) {
        let v = vars();
        let e = build(&r, &v.exprs);
        prop_assume!(!e.is_undefined());
        let s = e.sin().powi(2) + e.cos().powi(2);
        prop_assert_eq!(s.trig_reduce().unwrap(), Expr::one());
    }
}

/// A chain's coupling entries come back as sympy's trigsimp gives them: the cart and link 2 of a
/// two-link chain on a cart couple through `m_2 (l_2 / 2) cos(q_1 + q_2)` (link 2's absolute angle is
/// `q_1 + q_2`), which simplification expands into `cos q_1 cos q_2 - sin q_1 sin q_2` products.
#[test]
fn trigsimp_recombines_a_chains_coupling_term() {
    let chain = symdyn::models::n_pendulum_cart(2);
    let eom = symdyn::dynamics::kane(&chain.model).unwrap();
    let e = &eom.mass_matrix()[(0, 2)];
    assert!(e.simplify().unwrap().to_string().contains("sin(q_1)*sin(q_2)"));
    assert_eq!(e.trigsimp().unwrap().to_string(), "l_2*m_2*cos(q_1 + q_2)/2");
    let e = &eom.mass_matrix()[(0, 1)];
    assert_eq!(e.trigsimp().unwrap().to_string(), "l_2*m_2*cos(q_1 + q_2)/2 + l_1*m_1*cos(q_1)/2 + l_1*m_2*cos(q_1)");
}
