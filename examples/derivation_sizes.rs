//! Sizes of the derived equations of the n-link pendulum on a cart: distinct operations in M and f
//! (the shared DAG, i.e. what compiled evaluation would execute) for Kane and Lagrange, and one
//! derivation time each. `cargo run --release --example derivation_sizes`

use std::collections::HashSet;
use symdyn::dynamics::{Eom, Gravity, kane, lagrange};
use symdyn::models::n_pendulum_cart;
use symdyn::symbolic::{Evaluator, Expr, Node};

fn ops(e: &Eom) -> usize {
    let mut roots: Vec<_> = e.mass_matrix().iter().cloned().collect();
    roots.extend(e.forcing().iter().cloned());
    Evaluator::new(&roots).len()
}

/// Arithmetic operations to evaluate M and f once, every shared node once: an n-term sum is n - 1
/// additions plus a multiplication per coefficient other than 1; an n-factor product n - 1
/// multiplications plus one for a coefficient; each power or function counts one.
fn arithmetic(e: &Eom) -> usize {
    let mut roots: Vec<Expr> = e.mass_matrix().iter().cloned().collect();
    roots.extend(e.forcing().iter().cloned());
    let mut seen = HashSet::new();
    let mut stack = roots;
    let mut count = 0;
    while let Some(x) = stack.pop() {
        if !seen.insert(x.id()) {
            continue;
        }
        match x.node() {
            Node::Add(c, ts) => {
                count += ts.len() - 1 + usize::from(!c.is_zero());
                count += ts.iter().filter(|(_, k)| !k.is_one() && !k.is_minus_one()).count();
                stack.extend(ts.iter().map(|(t, _)| t.clone()));
            }
            Node::Mul(c, fs) => {
                count += fs.len() - 1 + usize::from(!c.is_one() && !c.is_minus_one());
                count += fs.iter().filter(|(_, k)| !k.is_one()).count();
                stack.extend(fs.iter().map(|(b, _)| b.clone()));
            }
            Node::Fun(_, args) => {
                count += 1;
                stack.extend(args.iter().cloned());
            }
            _ => {}
        }
    }
    count
}

fn main() {
    println!(
        "| n | Kane ms | Kane distinct nodes | Kane operations | Lagrange ms | Lagrange distinct nodes | Lagrange operations |"
    );
    println!("|---|---|---|---|---|---|---|");
    for n in [1, 2, 4, 6, 8, 10, 12, 15, 20] {
        let t = std::time::Instant::now();
        let k = kane(&n_pendulum_cart(n).model).expect("derives");
        let tk = t.elapsed().as_secs_f64() * 1e3;
        let t = std::time::Instant::now();
        let l = lagrange(&n_pendulum_cart(n).model, Gravity::Potential).expect("derives");
        let tl = t.elapsed().as_secs_f64() * 1e3;
        println!("| {n} | {tk:.2} | {} | {} | {tl:.2} | {} | {} |", ops(&k), arithmetic(&k), ops(&l), arithmetic(&l));
    }
}
