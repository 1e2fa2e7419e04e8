//! Operations in the compiled tape of `M`, `f` and `q'` of the n-link pendulum on a cart, n = 1 to 20,
//! by Kane and by Lagrange, with the trigonometric calls on angle sums kept as calls (the count the
//! issue's target is stated in: every add, subtract, multiply, divide, negation and call once) and
//! with the default lowering (those calls by the addition formulas), and the time to compile.
//!
//! `cargo run --release --example tape_sizes`

use std::time::Instant;
use symdyn::dynamics::{Eom, Gravity, kane, lagrange};
use symdyn::models::n_pendulum_cart;
use symdyn::numeric::{Instr, Layout, StateDerivative, TapeOptions};

fn sizes(eom: &Eom) -> (usize, usize, usize, f64) {
    let keep = TapeOptions { expand_trig_sums: false };
    let kept = StateDerivative::with_options(eom, Layout::of(eom), &keep).expect("compiles");
    let t = Instant::now();
    let fast = StateDerivative::new(eom).expect("compiles");
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let calls = fast.tape().instructions().iter().filter(|i| matches!(i, Instr::Call(..))).count();
    (kept.tape().operation_count(), fast.tape().operation_count(), calls, ms)
}

fn main() {
    println!(
        "| n | Kane ops, calls kept | Kane ops, default | calls, default | compile ms | Lagrange ops, calls kept | Lagrange ops, default | compile ms |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for n in 1..=20 {
        let model = n_pendulum_cart(n).model;
        let (kk, kf, kc, kms) = sizes(&kane(&model).expect("derives"));
        let (lk, lf, _, lms) = sizes(&lagrange(&model, Gravity::Potential).expect("derives"));
        println!("| {n} | {kk} | {kf} | {kc} | {kms:.1} | {lk} | {lf} | {lms:.1} |");
    }
}
