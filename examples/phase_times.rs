//! Where Kane's derivation time goes for the n-link pendulum on a cart (n = 10):
//! model building (kinematics), F_r, F_r*, and the mass-matrix/forcing extraction.
//! `cargo run --release --example phase_times`

use std::time::Instant;
use symdyn::dynamics::{generalized_active_forces, generalized_effective_forces, kane};
use symdyn::models::n_pendulum_cart;

fn main() {
    let n = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let reps = 20;
    let (mut build, mut fr, mut frs, mut total) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..reps {
        let t = Instant::now();
        let p = n_pendulum_cart(n);
        build += t.elapsed().as_secs_f64();
        let t = Instant::now();
        std::hint::black_box(generalized_active_forces(&p.model).unwrap());
        fr += t.elapsed().as_secs_f64();
        let t = Instant::now();
        std::hint::black_box(generalized_effective_forces(&p.model).unwrap());
        frs += t.elapsed().as_secs_f64();
        let t = Instant::now();
        std::hint::black_box(kane(&p.model).unwrap());
        total += t.elapsed().as_secs_f64();
    }
    let ms = |s: f64| s / reps as f64 * 1e3;
    println!(
        "n = {n}: model {:.2} ms, F_r {:.2} ms, F_r* {:.2} ms, kane (F_r + F_r* + M, f) {:.2} ms",
        ms(build),
        ms(fr),
        ms(frs),
        ms(total)
    );
}
