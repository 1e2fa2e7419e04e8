//! Mechanisms described with joints and force elements: from the definition (bodies, joints, the
//! elements, gravity) through Kane's equations to a compiled state derivative, with fresh symbols every
//! iteration. The three-link spatial arm is issue 16's benchmark against sympy's `System.form_eoms()`
//! (`python3 compare/sympy_system.py` times sympy's side); the Furuta pendulum is `examples/furuta_pendulum`.
//!
//! `cargo bench --bench system`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models::spatial_arm;
use symdyn::numeric::StateDerivative;

fn bench_spatial_arm(c: &mut Criterion) {
    let mut g = c.benchmark_group("spatial_arm");
    g.sample_size(50);
    g.bench_function("definition_to_compiled_kane", |b| {
        b.iter(|| {
            let arm = spatial_arm().expect("builds");
            black_box(StateDerivative::new(&kane(&arm.model).expect("derives")).expect("compiles"))
        })
    });
    g.bench_function("definition_to_kane", |b| {
        b.iter(|| black_box(kane(&spatial_arm().expect("builds").model).expect("derives")))
    });
    g.bench_function("definition_to_lagrange", |b| {
        b.iter(|| black_box(lagrange(&spatial_arm().expect("builds").model, Gravity::Potential).expect("derives")))
    });
    g.bench_function("definition", |b| b.iter(|| black_box(spatial_arm().expect("builds"))));
    g.finish();
}

/// `n` independent pendulums on the ground: `System::build` was cubic in the speeds (n = 2,000: 44 s).
fn bench_independent_pendulums(c: &mut Criterion) {
    use symdyn::symbolic::Symbol;
    use symdyn::system::{Joint, System, xyz};
    let mut g = c.benchmark_group("independent_pendulums_build");
    g.sample_size(10);
    for n in [250usize, 2000] {
        let (m, l, gr) = (Symbol::constant("m"), Symbol::constant("l"), Symbol::constant("g"));
        let mut sys = System::new();
        for k in 0..n {
            let b = sys.particle(&format!("b{k}"), &m).expect("a new name");
            let pin = Joint::pin(format!("j{k}"), sys.ground(), b).axis(xyz(0, 0, 1)).child_point(xyz(0, &l, 0));
            sys.join(pin).expect("joins");
        }
        sys.gravity(-(sys.newtonian().y() * &gr));
        g.bench_function(format!("n={n}"), |b| b.iter(|| black_box(sys.build().expect("builds"))));
    }
    g.finish();
}

/// Kane's method on `n` bodies, each on a free joint in the one before (three failed at the expansion
/// limit after 4-10 s).
fn bench_nested_free_joints(c: &mut Criterion) {
    use symdyn::symbolic::Symbol;
    use symdyn::system::{Inertia, Joint, System, xyz};
    let mut g = c.benchmark_group("nested_free_joints_kane");
    g.sample_size(10);
    for n in [2usize, 3] {
        let (m, a, l, gr) = ["m", "A", "l", "g"].map(Symbol::constant).into();
        let mut sys = System::new();
        let mut parent = sys.ground();
        for k in 0..n {
            let b = sys.rigid_body(&format!("b{k}"), &m, Inertia::principal(&a, &a, &a)).expect("a new name");
            let j = Joint::free(format!("f{k}"), parent, b);
            sys.join(if k > 0 { j.parent_point(xyz(0, &l, 0)) } else { j }).expect("joins");
            parent = b;
        }
        sys.gravity(-(sys.newtonian().y() * &gr));
        let model = sys.build().expect("builds");
        g.bench_function(format!("n={n}"), |b| b.iter(|| black_box(kane(&model).expect("derives"))));
    }
    g.finish();
}

criterion_group!(benches, bench_spatial_arm, bench_independent_pendulums, bench_nested_free_joints);
criterion_main!(benches);
