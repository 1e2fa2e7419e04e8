//! Compile and solve times of the inputs that used to hang or blow up (issue 15), one line each:
//! `stress case=<case> n=<size> ms=<wall time> ops=<operations, or - >`.
//!
//! `cargo run --release --features jit --example stress_compile` (add `-- --chain60` for the
//! n_pendulum_cart(60) state derivative, about 11 s; the JIT line needs `--features jit`).

use std::time::Instant;
use symdyn::nalgebra::DMatrix;
use symdyn::numeric::Tape;
use symdyn::symbolic::{Expr, Symbol};

fn line(case: &str, n: usize, t: Instant, ops: Option<usize>) {
    let ops = ops.map_or("-".to_string(), |o| o.to_string());
    println!("stress case={case} n={n} ms={:.1} ops={ops}", t.elapsed().as_secs_f64() * 1e3);
}

fn main() -> Result<(), symdyn::Error> {
    let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
    // N outputs k x + y (85 s at 100,000 before the postings were grouped by size).
    let n = 100_000;
    let roots: Vec<Expr> = (0..n).map(|k| Expr::int(k as i64 + 2) * &x + &y).collect();
    let t = Instant::now();
    let tape = Tape::compile(&roots, &[x.clone(), y.clone()])?;
    line("linear_outputs", n, t, Some(tape.operation_count()));
    // e_k = (e_{k-1} + a)(e_{k-2} + b) (42 s and 11.5 GB at depth 1,600 before the expansion budget).
    let (a, b) = (Symbol::coordinate("a").expr(), Symbol::coordinate("b").expr());
    let depth = 1600;
    let mut e = vec![a.clone(), b.clone()];
    for k in 2..depth {
        let v = (&e[k - 1] + &a) * (&e[k - 2] + &b);
        e.push(v);
    }
    let t = Instant::now();
    let tape = Tape::compile(&[e[depth - 1].clone()], &[a, b])?;
    line("product_dag", depth, t, Some(tape.operation_count()));
    // sin and cos of a sum of N symbols (24 s at 1,000 before splits were limited to shared ones).
    let n = 1000;
    let syms: Vec<Expr> = (0..n).map(|k| Symbol::coordinate(format!("q{k}")).expr()).collect();
    let s = Expr::sum(&syms);
    let t = Instant::now();
    let tape = Tape::compile(&[s.sin(), s.cos()], &syms)?;
    line("trig_of_sum", n, t, Some(tape.operation_count()));
    // The JIT with 40,000 live outputs (56 s before outputs were stored as computed).
    #[cfg(feature = "jit")]
    {
        let n = 40_000;
        let roots: Vec<Expr> = (0..n).map(|k| Expr::int(k as i64 + 2) * &x + &y).collect();
        let tape = Tape::compile(&roots, &[x.clone(), y.clone()])?;
        let t = Instant::now();
        let _f = symdyn::numeric::JitFunction::compile(&tape)?;
        line("jit_outputs", n, t, Some(tape.operation_count()));
    }
    // LQR on a lattice of coupled unstable oscillators driven at three places (37 s at 60 and over
    // 120 s at 100 with the Kronecker-form Lyapunov solve).
    for n in [60, 100] {
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n {
            a[(i, i)] = 0.05;
            if i + 1 < n {
                a[(i, i + 1)] = 1.0;
                a[(i + 1, i)] = -1.0;
            }
        }
        let mut b = DMatrix::zeros(n, 3);
        for (j, i) in [0, n / 2, n - 1].into_iter().enumerate() {
            b[(i, j)] = 1.0;
        }
        let t = Instant::now();
        symdyn::numeric::lqr(&a, &b, &DMatrix::identity(n, n), &DMatrix::identity(3, 3))?;
        line("lqr_lattice", n, t, None);
    }
    // A chain of integrators, the hardest LQR here (30 is solved; 40 is refused, see BENCHMARKS.md).
    let n = 30;
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let t = Instant::now();
    symdyn::numeric::lqr(&a, &b, &DMatrix::identity(n, n), &DMatrix::identity(1, 1))?;
    line("lqr_integrators", n, t, None);
    if std::env::args().any(|a| a == "--chain60") {
        let t = Instant::now();
        let m = symdyn::models::n_pendulum_cart(60);
        let eom = symdyn::dynamics::kane(&m.model)?;
        line("chain_kane", 60, t, None);
        let rhs = symdyn::numeric::StateDerivative::new(&eom)?;
        line("chain_state_derivative", 60, t, Some(rhs.tape().operation_count()));
    }
    Ok(())
}
