//! Writing the animation page of the cart-pole's 10 s run at 1 kHz (10,001 states): the scene's poses
//! compiled once, evaluated at the displayed samples, and the HTML written (in memory).
//!
//! `cargo bench --features viz --bench viz`

use criterion::{Criterion, criterion_group, criterion_main};
use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::models::cart_pole;
use symdyn::numeric::{MechanicalSystem, StateDerivative};
use symdyn::viz::{Page, Scene, page};

fn bench(c: &mut Criterion) {
    let cp = cart_pole();
    let eom = kane(&cp.model).expect("derives");
    let sd = StateDerivative::new(&eom).expect("compiles");
    let p = sd.layout().parameters_from(&cp.parameters()).expect("binds");
    let traj = ExplicitRk::rk4()
        .integrate(
            &mut MechanicalSystem::new(&sd, &p),
            0.0,
            &[0.0, 0.1, 0.0, 0.0],
            FixedSteps::new(1e-3, 10_000),
            &Output::every(1),
            &mut [],
        )
        .map_err(|f| f.error)
        .expect("simulates");
    let scene = Scene::from_model(&cp.model).expect("a scene");
    let options = Page::default();
    let size = page(&eom, &scene, &traj, &p, &|_, _| vec![0.0], &options).expect("a page").html.len();
    println!("cart-pole page: {size} bytes for {} states", traj.len());
    c.bench_function("viz/cart_pole_page_10001_states", |b| {
        b.iter(|| page(&eom, &scene, &traj, &p, &|_, _| vec![0.0], &options).expect("a page"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
