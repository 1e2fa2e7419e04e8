//! The Carvallo-Whipple bicycle, built from its four rigid bodies and its rolling constraints with the
//! benchmark parameters of Meijaard, Papadopoulos, Ruina and Schwab (2007): Kane's equations with one
//! configuration constraint and four velocity constraints, linearized exactly about upright straight
//! running, the benchmark's M, C1, K0 and K2 read off and compared with the published values, then the
//! eigenvalues for v = 0..10 m/s and the weave and capsize speeds by bisection on them.
//!
//! `cargo run --release --example bicycle`

use nalgebra::{DMatrix, Matrix2};
use symdyn::dynamics::kane;
use symdyn::models::bicycle;
use symdyn::numeric::{ConstrainedStateDerivative, eigenvalues};

/// The published benchmark matrices (Meijaard et al. 2007, eq. 5.4).
const M: [f64; 4] = [80.81722, 2.31941332208709, 2.31941332208709, 0.29784188199686];
const C1: [f64; 4] = [0.0, 33.86641391492494, -0.85035641456978, 1.68540397397560];
const K0: [f64; 4] = [-80.95, -2.59951685249872, -2.59951685249872, -0.80329488458618];
const K2: [f64; 4] = [0.0, 76.59734589573222, 0.0, 2.65431523794604];

fn main() -> Result<(), symdyn::Error> {
    let t0 = std::time::Instant::now();
    let bike = bicycle();
    let eom = kane(&bike.model)?;
    let rhs = ConstrainedStateDerivative::new(&eom)?;
    let p = rhs.layout().parameters_from(&bike.benchmark())?;
    let g = p.get("g")?;
    let (m, c1, k0, k2) = symdyn_bicycle_matrices(&rhs, &p, &bike, g)?;
    let elapsed = t0.elapsed();
    println!("model, equations, compilation and the four matrices: {:.1} ms", elapsed.as_secs_f64() * 1e3);
    let mut worst: f64 = 0.0;
    for (name, got, want) in [("M", m, M), ("C1", c1, C1), ("K0", k0, K0), ("K2", k2, K2)] {
        let w = Matrix2::from_row_slice(&want);
        let err = (got - w).abs().max();
        worst = worst.max(err);
        println!(
            "{name:<2} = [{:.14}, {:.14}; {:.14}, {:.14}]  (max difference from published {err:.1e})",
            got[(0, 0)],
            got[(0, 1)],
            got[(1, 0)],
            got[(1, 1)]
        );
    }
    println!("largest difference from the published matrices: {worst:.1e}");

    let eig = |v: f64| -> Result<Vec<nalgebra::Complex<f64>>, symdyn::Error> {
        let minv = m.try_inverse().expect("the mass matrix is positive definite");
        let k = (k0 * g + k2 * (v * v)) * -1.0;
        let c = c1 * -v;
        let mut a = DMatrix::zeros(4, 4);
        a[(0, 2)] = 1.0;
        a[(1, 3)] = 1.0;
        let (mk, mc) = (minv * k, minv * c);
        for i in 0..2 {
            for j in 0..2 {
                a[(2 + i, j)] = mk[(i, j)];
                a[(2 + i, 2 + j)] = mc[(i, j)];
            }
        }
        eigenvalues(&a)
    };
    for v in 0..=10 {
        let ev = eig(v as f64)?;
        let parts: Vec<String> = ev.iter().map(|z| format!("{:.6}+{:.6}i", z.re, z.im)).collect();
        println!("v={v} eigenvalues=[{}]", parts.join(", "));
    }
    // Weave: the oscillatory pair's real part crosses zero; capsize: the real eigenvalue near zero does.
    let weave = |v: f64| -> Result<f64, symdyn::Error> {
        Ok(eig(v)?.iter().filter(|z| z.im.abs() > 1e-9).map(|z| z.re).fold(f64::MIN, f64::max))
    };
    let capsize = |v: f64| -> Result<f64, symdyn::Error> {
        Ok(eig(v)?.iter().filter(|z| z.im.abs() <= 1e-9).map(|z| z.re).fold(f64::MIN, f64::max))
    };
    println!("weave speed: {:.12} m/s", bisect(weave, 3.0, 5.0)?);
    println!("capsize speed: {:.12} m/s", bisect(capsize, 5.0, 8.0)?);
    Ok(())
}

/// The zero of `f` in `[lo, hi]` (a sign change), to the last bit.
fn bisect(f: impl Fn(f64) -> Result<f64, symdyn::Error>, mut lo: f64, mut hi: f64) -> Result<f64, symdyn::Error> {
    let flo = f(lo)?;
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return Ok(mid);
        }
        if (f(mid)? > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

/// M, C1, K0 and K2 of the benchmark from the constrained linearization in the independent states:
/// `K = -M A_{u',q}` and `C = -M A_{u',u}` for roll and steer, with `M` the reduced mass matrix at the
/// operating point; `K0 = K(0) / g`, `K2 = K(v) - g K0` and `C1 = C(v)` at `v = 1`.
fn symdyn_bicycle_matrices(
    rhs: &ConstrainedStateDerivative,
    p: &symdyn::numeric::Parameters,
    bike: &symdyn::models::Bicycle,
    g: f64,
) -> Result<(Matrix2<f64>, Matrix2<f64>, Matrix2<f64>, Matrix2<f64>), symdyn::Error> {
    let names = rhs.layout().state_names();
    let at = |v: f64| -> Result<(Matrix2<f64>, Matrix2<f64>, Matrix2<f64>), symdyn::Error> {
        let lin = rhs.linearize(0.0, &bike.upright(v), &[], p)?;
        let (mt, _) = rhs.reduced(0.0, &lin.x0, &[], p)?;
        let idx = |name: &str| lin.names.iter().position(|n| n == name).expect("an independent state");
        let (q, u) = ([idx("phi"), idx("delta")], [idx("phi'"), idx("delta'")]);
        let ui: Vec<usize> = rhs.independent_speeds().iter().map(|&s| idx(&names[rhs.layout().dof() + s])).collect();
        let pick = |cols: [usize; 2]| -> Matrix2<f64> {
            // -(M A) restricted to roll and steer rows; M is over every independent speed.
            Matrix2::from_fn(|i, j| -(0..ui.len()).map(|k| mt[(i, k)] * lin.a[(ui[k], cols[j])]).sum::<f64>())
        };
        let _ = u;
        Ok((Matrix2::from_fn(|i, j| mt[(i, j)]), pick(q), pick([idx("phi'"), idx("delta'")])))
    };
    let (m, k_0, _) = at(0.0)?;
    let (_, k_1, c_1) = at(1.0)?;
    let k0 = k_0 / g;
    Ok((m, c_1, k0, k_1 - k_0))
}
