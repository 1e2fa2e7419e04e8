//! Scalar-layer costs: building, differentiating and evaluating a 10^5-node expression (ns per node), and
//! differentiating a product of 1,000 factors against building it.
//!
//! `cargo bench --bench symbolic`; figures recorded in BENCHMARKS.md.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use symdyn::symbolic::{Bindings, Evaluator, Expr, Symbol};

const STEPS: usize = 33_334; // three new nodes per step: sin(e), x*e, and their sum

/// e_{k+1} = sin(e_k) + x*e_k, a chain of 10^5 distinct nodes (deep: every node depends on the last).
fn chain(x: &Expr) -> Expr {
    let mut e = x.clone() + 1;
    for _ in 0..STEPS {
        e = e.sin() + x * &e;
    }
    e
}

fn bench_large(c: &mut Criterion) {
    let x = Symbol::coordinate("x");
    let e = chain(&x.expr());
    let nodes = Evaluator::new(std::slice::from_ref(&e)).len();
    let d = e.diff(&x.expr()).expect("x is a symbol");
    let dnodes = Evaluator::new(std::slice::from_ref(&d)).len();
    eprintln!("chain: {nodes} distinct nodes; its derivative: {dnodes} distinct nodes");
    let mut g = c.benchmark_group("chain_1e5");
    g.sample_size(10);
    g.bench_function("build", |b| {
        b.iter_batched(|| Symbol::coordinate("x").expr(), |x| chain(&x), BatchSize::PerIteration)
    });
    g.bench_function("diff", |b| {
        b.iter_batched(
            || {
                let x = Symbol::coordinate("x");
                (chain(&x.expr()), x)
            },
            |(e, x)| e.diff(&x.expr()),
            BatchSize::PerIteration,
        )
    });
    let mut vals = Bindings::new();
    vals.set(&x, 0.1);
    g.bench_function("eval_once", |b| b.iter(|| black_box(&e).eval(&vals)));
    let ev = Evaluator::new(std::slice::from_ref(&e));
    g.bench_function("eval_prepared", |b| b.iter(|| ev.eval(black_box(&vals))));
    g.finish();
}

fn product_of_distinct(syms: &[Symbol]) -> Expr {
    let factors: Vec<Expr> = syms.iter().map(|s| s.expr().sin() + 1).collect();
    Expr::product(&factors)
}

fn bench_product(c: &mut Criterion) {
    let mut g = c.benchmark_group("product_1000");
    let fresh = || (0..1000).map(|i| Symbol::constant(format!("y_{i}"))).collect::<Vec<_>>();
    g.bench_function("build", |b| b.iter_batched(fresh, |s| product_of_distinct(&s), BatchSize::SmallInput));
    g.bench_function("diff_one_factor_variable", |b| {
        b.iter_batched(
            || {
                let s = fresh();
                (product_of_distinct(&s), s)
            },
            |(p, s)| p.diff_symbol(&s[500], 0),
            BatchSize::SmallInput,
        )
    });
    // Every factor depends on x: the derivative is a sum of 1,000 products of 999 factors.
    let build_all = |x: &Expr| {
        let factors: Vec<Expr> = (0..1000).map(|i| (x + i).sin()).collect();
        Expr::product(&factors)
    };
    g.bench_function("build_all_depend_on_x", |b| {
        b.iter_batched(|| Symbol::coordinate("x").expr(), |x| build_all(&x), BatchSize::SmallInput)
    });
    g.sample_size(10);
    g.bench_function("diff_all_depend_on_x", |b| {
        b.iter_batched(
            || {
                let x = Symbol::coordinate("x");
                (build_all(&x.expr()), x)
            },
            |(p, x)| p.diff_symbol(&x, 0),
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

/// The derivative of an n-deep chain `sin(sin(...sin(x)))`: a product of n cosines, built level by level.
fn bench_deep_chain(c: &mut Criterion) {
    let mut g = c.benchmark_group("deep_chain");
    g.sample_size(10);
    for n in [1000usize, 4000] {
        g.bench_function(format!("diff_sin_chain_{n}"), |b| {
            b.iter_batched(
                || {
                    let x = Symbol::coordinate("x");
                    let mut e = x.expr();
                    for _ in 0..n {
                        e = e.sin();
                    }
                    (e, x)
                },
                |(e, x)| e.diff(&x.expr()).expect("a symbol"),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench_large, bench_product, bench_deep_chain);
criterion_main!(benches);
