//! Compiling a model whose constants are decimals (as a URDF's are) against the same model with its
//! constants as parameters: the six-axis arm with the UR5's values.
//!
//! `cargo run --release --example decimal_compile` prints, for each form, the Kane derivation time,
//! the compile time (`StateDerivative::new`, best of 5) and the operation count.

use std::time::Instant;
use symdyn::dynamics::kane;
use symdyn::numeric::StateDerivative;

fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let t0 = Instant::now();
        let v = f();
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(v);
    }
    (best, out.expect("n > 0"))
}

fn main() -> Result<(), symdyn::Error> {
    let arm = symdyn::models::six_axis_arm()?;
    let (t_sym, eom) = best_of(5, || kane(&arm.model));
    let eom = eom?;
    let (t_dec, dec) = best_of(5, || arm.ur5_decimal_equations());
    let dec = dec?;
    for (form, e, t_kane) in [("symbolic", &eom, t_sym), ("decimal", &dec, t_dec)] {
        let (t, rhs) = best_of(5, || StateDerivative::new(e));
        let rhs = rhs?;
        println!(
            "decimal_compile form={form} kane_ms={:.2} compile_ms={:.2} ops={}",
            t_kane * 1e3,
            t * 1e3,
            rhs.tape().operation_count()
        );
    }
    Ok(())
}
