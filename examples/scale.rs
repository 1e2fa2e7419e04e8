//! Derivation at scale: the n-link pendulum on a cart, for each n the model and Kane's equations
//! (`derive_ms`), a compiled state derivative (`compile_ms`, `ops` its operations), and the peak
//! resident memory of the process so far (`peak_mb`, the operating system's VmHWM); Lagrange's too up
//! to n = 20. One line each, read by machine:
//!
//! `scale method=<kane|lagrange> n=<n> derive_ms=<> compile_ms=<> ops=<> peak_mb=<>`
//!
//! `cargo run --release --example scale -- --n 10,20,40,60,100`

use std::time::Instant;
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models::n_pendulum_cart;
use symdyn::numeric::StateDerivative;

/// The peak resident set of this process in MB (Linux's `VmHWM`), or NaN where it cannot be read.
fn peak_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let ns: Vec<usize> = match args.iter().position(|a| a == "--n") {
        Some(i) => args
            .get(i + 1)
            .ok_or("--n needs a list such as 10,20,40")?
            .split(',')
            .map(|s| s.trim().parse::<usize>().map_err(|_| format!("--n: `{s}` is not a count")))
            .collect::<Result<_, _>>()?,
        None => vec![10, 20, 40],
    };
    for &n in &ns {
        for method in ["kane", "lagrange"] {
            if method == "lagrange" && n > 20 {
                continue;
            }
            let t = Instant::now();
            let p = n_pendulum_cart(n);
            let eom = if method == "kane" { kane(&p.model)? } else { lagrange(&p.model, Gravity::Potential)? };
            let derive = t.elapsed();
            let t = Instant::now();
            let rhs = StateDerivative::new(&eom)?;
            let compile = t.elapsed();
            println!(
                "scale method={method} n={n} derive_ms={:.1} compile_ms={:.1} ops={} peak_mb={:.0}",
                derive.as_secs_f64() * 1e3,
                compile.as_secs_f64() * 1e3,
                rhs.tape().operation_count(),
                peak_mb()
            );
        }
    }
    Ok(())
}
