//! The numeric layer: compiling (lowering to a tape, JIT) and evaluating the state derivative of the
//! cart-pole and the n-link chain, per back-end. The fixed-format figures of issue 7 come from
//! `cargo run --release --example rhs_speed`; this bench tracks the same quantities under criterion.
//!
//! `cargo bench --bench numeric` (add `--features jit` for the JIT rows).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use symdyn::dynamics::kane;
use symdyn::models::{cart_pole, n_pendulum_cart};
use symdyn::numeric::StateDerivative;

#[allow(dead_code)]
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/cart_pole.rs"]
mod cart_pole_rs;
#[allow(dead_code)]
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_10.rs"]
mod npc10;

fn bench_eval(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs_eval");
    let cp = cart_pole();
    let chain = n_pendulum_cart(10);
    for (name, model, params) in [("cart_pole", &cp.model, cp.parameters()), ("n10", &chain.model, chain.parameters())]
    {
        let rhs = StateDerivative::new(&kane(model).expect("derives")).expect("compiles");
        let p = rhs.layout().parameters_from(&params).expect("binds");
        let x = vec![0.3; rhs.layout().n_states()];
        let r = vec![0.1; rhs.layout().n_inputs()];
        let mut dx = vec![0.0; x.len()];
        let mut ws = rhs.workspace();
        g.bench_function(BenchmarkId::new("tape", name), |b| {
            b.iter(|| rhs.eval(&mut ws, 0.0, black_box(&x), &r, &p, &mut dx).expect("evaluates"))
        });
        #[cfg(feature = "jit")]
        {
            let jit = rhs.clone().with_jit().expect("compiles");
            let mut wj = jit.workspace();
            g.bench_function(BenchmarkId::new("jit", name), |b| {
                b.iter(|| jit.eval(&mut wj, 0.0, black_box(&x), &r, &p, &mut dx).expect("evaluates"))
            });
        }
        let pv = p.values().to_vec();
        if name == "cart_pole" {
            let (x4, p5): ([f64; 4], [f64; 5]) = (x.clone().try_into().expect("4"), pv.try_into().expect("5"));
            let mut d4 = [0.0; 4];
            g.bench_function(BenchmarkId::new("rust", name), |b| {
                b.iter(|| cart_pole_rs::rhs(0.0, black_box(&x4), &[0.1], &p5, &mut d4))
            });
        } else {
            let (x22, p22): ([f64; 22], [f64; 22]) = (x.clone().try_into().expect("22"), pv.try_into().expect("22"));
            let mut d22 = [0.0; 22];
            g.bench_function(BenchmarkId::new("rust", name), |b| {
                b.iter(|| npc10::rhs(0.0, black_box(&x22), &[0.1], &p22, &mut d22))
            });
        }
    }
    g.finish();
}

fn bench_compile(c: &mut Criterion) {
    let mut g = c.benchmark_group("compile");
    g.sample_size(10);
    for n in [1usize, 5, 10] {
        let eom = kane(&n_pendulum_cart(n).model).expect("derives");
        g.bench_with_input(BenchmarkId::new("tape", n), &eom, |b, eom| {
            b.iter(|| StateDerivative::new(black_box(eom)).expect("compiles"))
        });
        #[cfg(feature = "jit")]
        {
            let rhs = StateDerivative::new(&eom).expect("compiles");
            g.bench_with_input(BenchmarkId::new("jit", n), &rhs, |b, rhs| {
                b.iter(|| black_box(rhs).clone().with_jit().expect("compiles"))
            });
        }
    }
    // The six-axis arm with its constants as parameters and as the UR5's decimals.
    let arm = symdyn::models::six_axis_arm().expect("builds");
    let symbolic = kane(&arm.model).expect("derives");
    let decimal = arm.ur5_decimal_equations().expect("derives");
    for (form, eom) in [("six_axis_arm_symbolic", &symbolic), ("six_axis_arm_decimal", &decimal)] {
        g.bench_with_input(BenchmarkId::new("tape", form), eom, |b, eom| {
            b.iter(|| StateDerivative::new(black_box(eom)).expect("compiles"))
        });
    }
    g.finish();
}

fn bench_linearize(c: &mut Criterion) {
    let mut g = c.benchmark_group("linearize");
    let cp = cart_pole();
    let chain = n_pendulum_cart(10);
    for (name, model, params) in [("cart_pole", &cp.model, cp.parameters()), ("n10", &chain.model, chain.parameters())]
    {
        let rhs = StateDerivative::new(&kane(model).expect("derives")).expect("compiles");
        let p = rhs.layout().parameters_from(&params).expect("binds");
        let x0 = vec![0.0; rhs.layout().n_states()];
        let r0 = vec![0.0; rhs.layout().n_inputs()];
        let mut lin = symdyn::numeric::Linearizer::new(&rhs);
        g.bench_function(BenchmarkId::new("dual", name), |b| {
            b.iter(|| lin.linearize(0.0, black_box(&x0), &r0, &p).expect("linearizes"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_eval, bench_compile, bench_linearize);
criterion_main!(benches);
