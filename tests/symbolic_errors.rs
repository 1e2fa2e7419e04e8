//! Bad input to the scalar layer gives a typed error, never a panic.

use symdyn::Error;
use symdyn::symbolic::{Bindings, Evaluator, Expr, Limits, Number, Symbol};

#[test]
fn unbound_symbol_is_named() {
    let (a, x) = (Symbol::constant("m_A"), Symbol::coordinate("x"));
    let e = a.expr() * x.dt_n(1);
    let mut b = Bindings::new();
    b.set(&a, 1.0).set(&x, 2.0); // x bound, x' not
    assert_eq!(e.eval(&b), Err(Error::UnboundSymbol { name: "x'".into() }));
    let msg = e.eval(&b).unwrap_err().to_string();
    assert!(msg.contains("x'"), "{msg}");
}

#[test]
fn division_by_exact_zero() {
    let x = Symbol::constant("x").expr();
    assert!(matches!(x.checked_div(&Expr::zero()), Err(Error::DivisionByZero { .. })));
    let u = &x / Expr::zero();
    assert!(u.is_undefined());
    assert!(matches!(u.eval(&Bindings::new()), Err(Error::Undefined { .. })));
    assert!(matches!(Expr::zero().powi(-1).eval(&Bindings::new()), Err(Error::Undefined { .. })));
}

#[test]
fn non_finite_result() {
    let s = Symbol::constant("x");
    let e = Expr::one() / s.expr();
    let mut b = Bindings::new();
    b.set(&s, 0.0);
    assert!(matches!(e.eval(&b), Err(Error::NonFinite { .. })));
    b.set(&s, f64::NAN);
    assert!(matches!(s.expr().eval(&b), Err(Error::NonFinite { .. })));
}

#[test]
fn overflowing_coefficients_stay_exact() {
    let x = Symbol::constant("x").expr();
    let big = &x * i64::MAX + &x * i64::MAX;
    assert_eq!(big.to_string(), "18446744073709551614*x");
    let back = &big - &x * i64::MAX;
    assert_eq!(back, &x * i64::MAX);
    let p = (Expr::int(3) * &x).powi(45);
    assert_eq!(p.to_string(), "2954312706550833698643*x^45");
    // Coefficients that overflow and come back cancel exactly.
    let c = Expr::number(Number::int(2).powi(100).unwrap());
    assert_eq!((&c * &x - &c * &x), Expr::zero());
}

#[test]
fn derivative_with_respect_to_a_non_symbol() {
    let x = Symbol::constant("x").expr();
    assert!(matches!(x.diff(&(&x * 2)), Err(Error::NotASymbol { .. })));
    assert!(matches!(Bindings::new().set_leaf(&(&x + 1), 1.0), Err(Error::NotASymbol { .. })));
}

#[test]
fn nonlinear_coefficient_extraction() {
    let u = Symbol::speed("u");
    let e = u.dt_n(1).powi(2);
    assert_eq!(e.linear_coefficients(&u.dt_n(1)), Err(Error::NotLinear { var: "u'".into() }));
}

#[test]
fn expansion_limit() {
    let syms: Vec<Expr> = (0..6).map(|i| Symbol::constant(format!("a_{i}")).expr()).collect();
    let s: Expr = syms.iter().sum();
    let e = s.powi(8);
    assert_eq!(e.expand_with(&Limits { max_terms: 100 }), Err(Error::LimitExceeded { pass: "expand", limit: 100 }));
}

#[test]
fn wrong_lengths() {
    let x = Symbol::constant("x");
    let ev = Evaluator::new(&[x.expr()]);
    let mut out = [0.0; 1];
    assert!(matches!(ev.eval_leaves(&[], &mut out), Err(Error::LengthMismatch { .. })));
    assert!(matches!(ev.eval_leaves(&[1.0], &mut []), Err(Error::LengthMismatch { .. })));
}
