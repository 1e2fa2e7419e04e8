//! Constrained systems: the Whipple bicycle from model definition to the benchmark's four matrices,
//! and its phases; the rolling disc's equations and linearization; one evaluation of each constrained
//! state derivative. Every iteration builds its model afresh (new symbols), so nothing is reused from
//! an earlier iteration through the interning table.
//!
//! `cargo bench --bench constraints` (`--features jit` adds the state derivative in machine code); figures in BENCHMARKS.md beside sympy's
//! (`python3 compare/sympy_constrained.py`, which runs sympy's own bicycle and rolling-disc tests).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use symdyn::dynamics::kane;
use symdyn::models::{bicycle, rolling_disc, rolling_disc_in_rates};
use symdyn::numeric::StateDerivative;

fn bench_bicycle(c: &mut Criterion) {
    let mut g = c.benchmark_group("bicycle");
    g.sample_size(30);
    g.bench_function("definition_to_benchmark_matrices", |b| {
        b.iter(|| {
            let bike = bicycle();
            let rhs = StateDerivative::new(&kane(&bike.model).expect("derives")).expect("compiles");
            let p = rhs.layout().parameters_from(&bike.benchmark()).expect("binds");
            black_box(bike.benchmark_matrices(&rhs, &p).expect("linearizes"))
        })
    });
    g.bench_function("model_and_kane", |b| b.iter(|| black_box(kane(&bicycle().model).expect("derives"))));
    let bike = bicycle();
    let eom = kane(&bike.model).expect("derives");
    g.bench_function("compile", |b| b.iter(|| black_box(StateDerivative::new(&eom).expect("compiles"))));
    let rhs = StateDerivative::new(&eom).expect("compiles");
    let p = rhs.layout().parameters_from(&bike.benchmark()).expect("binds");
    let x = rhs.make_consistent(0.0, &bike.upright(5.0, &p).expect("r_R"), &p).expect("consistent");
    let r = [0.0, 0.0];
    g.bench_function("linearize", |b| {
        b.iter(|| black_box(rhs.linearize(0.0, &x, &[0.0, 0.0], &p).expect("linearizes")))
    });
    let mut ws = rhs.workspace();
    let mut dx = vec![0.0; x.len()];
    g.bench_function("rhs_eval", |b| {
        b.iter(|| rhs.eval(&mut ws, 0.0, black_box(&x), &r, &p, &mut dx).expect("evaluates"))
    });
    #[cfg(feature = "jit")]
    {
        let jit = rhs.clone().with_jit().expect("compiles to machine code");
        let mut wj = jit.workspace();
        g.bench_function("rhs_eval_jit", |b| {
            b.iter(|| jit.eval(&mut wj, 0.0, black_box(&x), &r, &p, &mut dx).expect("evaluates"))
        });
    }
    let mut y = x.clone();
    g.bench_function("project", |b| {
        b.iter(|| {
            y[3] = 0.01;
            rhs.project(&mut ws, 0.0, black_box(&mut y), &p, 1e-12).expect("projects")
        })
    });
    g.finish();
}

fn bench_bicycle_simulation(c: &mut Criterion) {
    use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    use symdyn::numeric::MechanicalSystem;
    let mut g = c.benchmark_group("bicycle_simulation");
    g.sample_size(10);
    let bike = bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).expect("derives")).expect("compiles");
    let p = rhs.layout().parameters_from(&bike.benchmark()).expect("binds");
    let mut x = bike.upright(5.0, &p).expect("r_R");
    x[8 + 3] = 0.5;
    let x0 = rhs.make_consistent(0.0, &x, &p).expect("consistent");
    let run = |rhs: &StateDerivative| {
        let mut sys = MechanicalSystem::new(rhs, &p);
        ExplicitRk::rk4()
            .integrate(&mut sys, 0.0, &x0, FixedSteps::new(1e-3, 10_000), &Output::every(100), &mut [])
            .expect("runs")
    };
    g.bench_function("rk4_10s_projected", |b| b.iter(|| black_box(run(&rhs))));
    #[cfg(feature = "jit")]
    {
        let jit = rhs.clone().with_jit().expect("compiles to machine code");
        g.bench_function("rk4_10s_projected_jit", |b| b.iter(|| black_box(run(&jit))));
    }
    g.finish();
}

fn bench_rolling_disc(c: &mut Criterion) {
    let mut g = c.benchmark_group("rolling_disc");
    g.bench_function("equations_and_linearization", |b| {
        b.iter(|| {
            let disc = rolling_disc_in_rates();
            let rhs = StateDerivative::new(&kane(&disc.model).expect("derives")).expect("compiles");
            let p = rhs.layout().parameters_from(&disc.parameters()).expect("binds");
            black_box(rhs.linearize(0.0, &disc.upright(5.0), &[], &p).expect("linearizes"))
        })
    });
    let disc = rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model).expect("derives")).expect("compiles");
    let p = rhs.layout().parameters_from(&disc.parameters()).expect("binds");
    let x = rhs.make_consistent(0.0, &[0.1, 0.2, 0.3, 0.0, 0.0, 0.5, 5.0, 0.2, 0.0, 0.0], &p).expect("consistent");
    let mut ws = rhs.workspace();
    let mut dx = vec![0.0; x.len()];
    g.bench_function("rhs_eval", |b| {
        b.iter(|| rhs.eval(&mut ws, 0.0, black_box(&x), &[], &p, &mut dx).expect("evaluates"))
    });
    g.finish();
}

criterion_group!(benches, bench_bicycle, bench_bicycle_simulation, bench_rolling_disc);
criterion_main!(benches);
