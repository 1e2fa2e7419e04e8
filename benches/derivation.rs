//! Derivation time, model building included (the anchors' "total"): the cart-pole and the n-link
//! pendulum on a cart by Kane's and Lagrange's methods. Every iteration makes fresh symbols, so nothing
//! is reused from an earlier iteration through the interning table.
//!
//! `cargo bench --bench derivation`; figures recorded in BENCHMARKS.md beside sympy's, measured in the
//! same session with the anchor scripts; `compare/sympy_nlink.py` is the repository's own equivalent.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use symdyn::dynamics::{Gravity, kane, kane_by_bodies, lagrange};
use symdyn::models::{cart_pole, n_pendulum_cart};

fn bench_cart_pole(c: &mut Criterion) {
    let mut g = c.benchmark_group("cart_pole");
    g.bench_function("kane", |b| b.iter(|| kane(&black_box(cart_pole()).model).expect("derives")));
    g.bench_function("lagrange", |b| {
        b.iter(|| lagrange(&black_box(cart_pole()).model, Gravity::Potential).expect("derives"))
    });
    g.finish();
}

fn bench_n_pendulum(c: &mut Criterion) {
    let mut g = c.benchmark_group("n_pendulum_cart");
    // n = 10 and 20 are issue 17's figures (derivation at scale): regressions there show here.
    for n in [1usize, 2, 4, 6, 8, 10, 20] {
        if n >= 8 {
            g.sample_size(if n >= 20 { 10 } else { 20 });
        }
        g.bench_with_input(BenchmarkId::new("kane", n), &n, |b, &n| {
            b.iter(|| kane(&n_pendulum_cart(black_box(n)).model).expect("derives"))
        });
        g.bench_with_input(BenchmarkId::new("lagrange", n), &n, |b, &n| {
            b.iter(|| lagrange(&n_pendulum_cart(black_box(n)).model, Gravity::Potential).expect("derives"))
        });
        if n >= 10 {
            // The flat form, body by body: what `kane` gave before it accumulated over the tree.
            g.bench_with_input(BenchmarkId::new("kane_by_bodies", n), &n, |b, &n| {
                b.iter(|| kane_by_bodies(&n_pendulum_cart(black_box(n)).model).expect("derives"))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_cart_pole, bench_n_pendulum);
criterion_main!(benches);
