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

#[test]
fn powers_at_the_edges_of_i64_and_of_size() {
    use symdyn::symbolic::Expr;
    assert_eq!(Expr::int(1).powi(i64::MIN), Expr::one());
    assert_eq!(Expr::int(-1).powi(i64::MIN), Expr::one());
    assert_eq!(Expr::int(-1).powi(i64::MAX), Expr::int(-1));
    assert_eq!(Expr::int(0).powi(0), Expr::one());
    assert!(Expr::int(0).powi(-3).is_undefined());
    // 2^(i64::MIN) is no division by zero: it is too large an exact number, said so, and returned at once.
    let t = std::time::Instant::now();
    for e in [Expr::int(2).powi(i64::MIN), Expr::int(3).powi(1_000_000), Expr::int(3).powi(100_000_000)] {
        match e.eval(&symdyn::symbolic::Bindings::new()) {
            Err(symdyn::Error::Undefined { reason }) => assert!(reason.contains("65,536 bits"), "{reason}"),
            other => panic!("{other:?}"),
        }
    }
    assert!(t.elapsed().as_secs_f64() < 1.0);
    // Within the limit, exact.
    assert_eq!(Expr::int(3).powi(40).to_string(), "12157665459056928801");
    assert_eq!(Expr::rational(2, 3).powi(-3).to_string(), "27/8");
}

#[test]
fn zero_and_one_are_one_shared_node() {
    use symdyn::symbolic::Expr;
    assert_eq!(Expr::zero().id(), Expr::zero().id());
    assert_eq!(Expr::one().id(), Expr::int(1).id());
}

#[test]
fn expanding_a_huge_power_is_a_limit_error_not_an_abort() {
    use symdyn::symbolic::{Limits, Symbol};
    let (a, b) = (Symbol::constant("a").expr(), Symbol::constant("b").expr());
    let lim = Limits { max_terms: 1000 };
    for k in [1i64 << 40, 1 << 61, i64::MAX] {
        let e = (&a + &b).powi(k);
        assert!(matches!(e.expand_with(&lim), Err(symdyn::Error::LimitExceeded { pass: "expand", .. })), "{k}");
        let s = a.sin().powi(k);
        assert!(matches!(s.trig_reduce_with(&lim), Err(symdyn::Error::LimitExceeded { .. })), "trig {k}");
    }
    // Within the limit it still expands.
    assert_eq!((&a + &b).powi(2).expand_with(&lim).unwrap().to_string(), "a^2 + 2*a*b + b^2");
}

#[test]
fn printing_a_very_deep_expression_does_not_overflow_the_stack() {
    use symdyn::symbolic::Symbol;
    let handle = std::thread::Builder::new()
        .stack_size(2 << 20) // 2 MiB, the default for spawned threads
        .spawn(|| {
            let x = Symbol::coordinate("x");
            let mut e = x.expr();
            for _ in 0..30_000 {
                e = e.sin();
            }
            let plain = e.to_string();
            let latex = e.latex();
            assert!(plain.starts_with("sin(sin(") && plain.contains('…'), "{}", &plain[..40]);
            assert!(latex.contains('…'));
            // An error that prints the expression is bounded too.
            let err = x.expr().diff(&e).unwrap_err();
            assert!(matches!(err, symdyn::Error::NotASymbol { ref expr } if expr.chars().count() <= 80));
            drop(e);
        })
        .unwrap();
    handle.join().expect("no stack overflow");
}

#[test]
fn error_messages_about_huge_shared_expressions_return_at_once() {
    use symdyn::symbolic::Symbol;
    let x = Symbol::constant("x").expr();
    let mut e = x.clone();
    for _ in 0..123 {
        e = (&e + &x) * (&e - &x);
    }
    let t = std::time::Instant::now();
    let err = x.diff(&e).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 1.0);
    match err {
        symdyn::Error::NotASymbol { expr } => assert!(expr.chars().count() <= 80 && expr.ends_with("...")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn dropping_a_large_expression_gives_the_interning_table_back() {
    use symdyn::symbolic::{Expr, Symbol, interned_slots};
    let x = Symbol::constant("x_big").expr();
    let before = interned_slots();
    {
        let mut terms = Vec::with_capacity(200_000);
        for k in 0..200_000i64 {
            terms.push(x.powi(k + 2) * Expr::int(k + 1));
        }
        let e = Expr::sum(&terms);
        assert!(interned_slots() > before + 200_000);
        drop(e);
    }
    // Touch the table once more so any shard busy during the drop is swept too.
    let _ = Symbol::constant("y_big").expr() + Expr::int(1);
    let after = interned_slots();
    assert!(after < before + 150_000, "{before} -> {after} table entries after the drop");
}

#[test]
fn derivatives_of_deep_chains_are_right_and_do_not_stall() {
    use symdyn::symbolic::{Bindings, Symbol};
    // Past 16 factors the chain rule's product takes the binary-insertion path of the canonical product.
    let x = Symbol::coordinate("x");
    let mut e = x.expr();
    for _ in 0..60 {
        e = (e * 0.9).sin();
    }
    let d = e.diff(&x.expr()).unwrap();
    let at = |v: f64| {
        let mut b = Bindings::new();
        b.set(&x, v);
        b
    };
    let h = 1e-6;
    let fd = (e.eval(&at(0.3 + h)).unwrap() - e.eval(&at(0.3 - h)).unwrap()) / (2.0 * h);
    let exact = d.eval(&at(0.3)).unwrap();
    assert!((fd - exact).abs() < 1e-6 * (1.0 + exact.abs()), "{exact} vs {fd}");
    // 3,000 deep: quadratic in the depth by representation (each level's derivative is a product of
    // that many cosines), but no longer with deep comparisons at every step (0.24 s at 1,000 before).
    let mut c = x.expr();
    for _ in 0..3000 {
        c = c.sin();
    }
    assert!(c.diff(&x.expr()).is_ok());
}
