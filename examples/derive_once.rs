//! One derivation of the n-link pendulum on a cart, for instruction counting:
//! `valgrind --tool=callgrind target/release/examples/derive_once 10 kane` (or `lagrange`, or `model`).

use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models::n_pendulum_cart;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let method = args.next().unwrap_or_else(|| "kane".into());
    let p = n_pendulum_cart(n);
    match method.as_str() {
        "kane" => drop(std::hint::black_box(kane(&p.model).expect("derives"))),
        "lagrange" => drop(std::hint::black_box(lagrange(&p.model, Gravity::Potential).expect("derives"))),
        _ => {}
    }
}
