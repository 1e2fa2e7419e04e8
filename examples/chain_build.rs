//! The scalar bench's 10^5-node chain, built, differentiated and evaluated once in a fresh process (no
//! earlier iterations' dead entries in the interning table). `cargo run --release --example chain_build`

use std::time::Instant;
use symdyn::symbolic::{Bindings, Evaluator, Symbol};

fn main() {
    let xs = Symbol::coordinate("x");
    let x = xs.expr();
    let t = Instant::now();
    let mut e = x.clone() + 1;
    for _ in 0..33_334 {
        e = e.sin() + &x * &e;
    }
    let build = t.elapsed();
    let nodes = Evaluator::new(std::slice::from_ref(&e)).len();
    let t = Instant::now();
    let d = e.diff(&x).expect("x is a symbol");
    let diff = t.elapsed();
    let dnodes = Evaluator::new(std::slice::from_ref(&d)).len();
    let mut b = Bindings::new();
    b.set(&xs, 0.1);
    let t = Instant::now();
    let v = e.eval(&b);
    let eval = t.elapsed();
    let ns = |d: std::time::Duration, n: usize| d.as_secs_f64() * 1e9 / n as f64;
    println!("{nodes} nodes: build {:.1} ms ({:.0} ns/node)", build.as_secs_f64() * 1e3, ns(build, nodes));
    println!(
        "derivative, {dnodes} nodes: {:.1} ms ({:.0} ns per derivative node)",
        diff.as_secs_f64() * 1e3,
        ns(diff, dnodes)
    );
    println!(
        "evaluate once: {:.1} ms ({:.0} ns/node), value {:?}",
        eval.as_secs_f64() * 1e3,
        ns(eval, nodes),
        v.map(|x| x.is_finite())
    );
}
