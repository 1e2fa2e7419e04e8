//! Sizes of the derived equations of the n-link pendulum on a cart: distinct operations in M and f
//! (the shared DAG, i.e. what compiled evaluation would execute) for Kane and Lagrange, and one
//! derivation time each. `cargo run --release --example derivation_sizes`

use symdyn::dynamics::{Eom, Gravity, kane, lagrange};
use symdyn::models::n_pendulum_cart;
use symdyn::symbolic::Evaluator;

fn ops(e: &Eom) -> usize {
    let mut roots: Vec<_> = e.mass_matrix().iter().cloned().collect();
    roots.extend(e.forcing().iter().cloned());
    Evaluator::new(&roots).len()
}

fn main() {
    println!("| n | Kane ms | Kane distinct nodes | Lagrange ms | Lagrange distinct nodes |");
    println!("|---|---|---|---|---|");
    for n in [1, 2, 4, 6, 8, 10, 12, 15, 20] {
        let t = std::time::Instant::now();
        let k = kane(&n_pendulum_cart(n).model).expect("derives");
        let tk = t.elapsed().as_secs_f64() * 1e3;
        let t = std::time::Instant::now();
        let l = lagrange(&n_pendulum_cart(n).model, Gravity::Potential).expect("derives");
        let tl = t.elapsed().as_secs_f64() * 1e3;
        println!("| {n} | {tk:.2} | {} | {tl:.2} | {} |", ops(&k), ops(&l));
    }
}
