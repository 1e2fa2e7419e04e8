//! Stiff problems against their references, by the implicit Radau IIA (order 5) and variable-order
//! BDF (orders 1 to 5) and the explicit Dormand-Prince 5(4), printing one line per problem and method:
//!
//! `stiff problem=<vdp1000|chain20|robertson> method=<radau|bdf|dopri|diffsol_bdf> rtol=<> steps=<> ms=<> err=<>`
//!
//! - `vdp1000`: van der Pol, `y'' = 1000 (1 - y^2) y' - y`, from `(2, 0)` over `[0, 3000]` (about
//!   two relaxation periods of 1,614 s);
//! - `robertson`: Robertson's chemical kinetics from `(1, 0, 0)` to `t = 1e11`;
//! - `chain20`: twenty unit masses in a line from a wall, joined by springs from 1 to 1e6 N/m (each
//!   critically damped), built as a symdyn model and compiled, its Jacobian exact from the tape; from
//!   every mass displaced 0.1 m times its place, over 10 s.
//!
//! `steps` are the accepted steps; `ms` the wall time of the run (best of 3); `err` the largest
//! relative error at the final time, `max_i |y_i - ref_i| / (|ref_i| + atol)`, against: the exact
//! solution `exp(A t) x0` of the chain (nalgebra's matrix exponential of the matrix written here by
//! hand); for van der Pol scipy's Radau and LSODA at `rtol = 1e-12`, for Robertson the published
//! test-set value, which scipy's three stiff codes confirm (`compare/stiff_references.py`).
//! Dormand-Prince does not attempt Robertson's 1e11 s.
//!
//! `cargo run --release --example stiff [-- --rtol 1e-6]`

use std::time::Instant;
use symdyn::dynamics::{Body, Load, ModelBuilder, kane};
use symdyn::integrate::{Bdf, DormandPrince, FnSystem, ImplicitStats, OdeSystem, Output, Radau5, Tolerance};
use symdyn::kinematics::{Frame, Point};
use symdyn::numeric::{MechanicalSystem, StateDerivative};
use symdyn::symbolic::{Expr, Symbol};

const MU: f64 = 1000.0;
/// van der Pol at t = 3000: the mean of scipy's Radau and LSODA at rtol = 1e-12, which agree to 3e-10
/// (y) and 6e-10 (y') relative (`compare/stiff_references.py`; scipy's BDF fails at that tolerance).
const VDP_REF: [f64; 2] = [-1.510606936566, 0.001178380001087];
/// Robertson at t = 1e11: Hairer and Wanner's test-set value, which scipy's Radau, LSODA and BDF at
/// rtol = 1e-12 confirm to 1e-10 relative (`compare/stiff_references.py`).
const ROB_REF: [f64; 3] = [2.083340149701255e-08, 8.333360770334713e-14, 0.999999979166505];

/// A right-hand side as a closure.
trait Rhs: FnMut(f64, &[f64], &mut [f64]) -> Result<(), symdyn::Error> {}
impl<F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), symdyn::Error>> Rhs for F {}

fn vdp() -> FnSystem<impl Rhs> {
    FnSystem::new(2, |_t, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[1];
        dy[1] = MU * (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    })
    .with_names(&["y", "y'"])
    .with_jacobian(|_t, y: &[f64], j: &mut [f64]| {
        j.copy_from_slice(&[0.0, 1.0, -2.0 * MU * y[0] * y[1] - 1.0, MU * (1.0 - y[0] * y[0])]);
        Ok(())
    })
}

fn robertson() -> FnSystem<impl Rhs> {
    FnSystem::new(3, |_t, y: &[f64], dy: &mut [f64]| {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        dy[2] = 3e7 * y[1] * y[1];
        Ok(())
    })
    .with_names(&["y1", "y2", "y3"])
    .with_jacobian(|_t, y: &[f64], j: &mut [f64]| {
        j.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        Ok(())
    })
}

const CHAIN: usize = 20;

fn stiffness(i: usize) -> f64 {
    10f64.powf(6.0 * i as f64 / (CHAIN - 1) as f64)
}

/// The chain as a symdyn model: particle i at q_i along n_x, spring and damper i between particle
/// i - 1 (the wall for i = 0) and particle i.
fn chain_model() -> Result<symdyn::dynamics::Model, symdyn::Error> {
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let q: Vec<Symbol> = (0..CHAIN).map(|i| Symbol::coordinate(format!("q{i}"))).collect();
    let points: Vec<Point> = q.iter().enumerate().map(|(i, qi)| o.locate(format!("P{i}"), n.x() * qi.expr())).collect();
    let mut mb = ModelBuilder::new(&n).origin(&o).coordinates(&q);
    for (i, p) in points.iter().enumerate() {
        mb = mb.body(Body::particle(format!("m{i}"), p, Expr::float(1.0)));
        let k = stiffness(i);
        let c = 2.0 * k.sqrt();
        let (stretch, rate) = if i == 0 {
            (q[0].expr(), q[0].expr().dt())
        } else {
            (q[i].expr() - q[i - 1].expr(), q[i].expr().dt() - q[i - 1].expr().dt())
        };
        let f = -(Expr::float(k) * stretch) - Expr::float(c) * rate;
        mb = mb.load(Load::force(p, n.x() * f.clone()));
        if i > 0 {
            mb = mb.load(Load::force(&points[i - 1], n.x() * (-f)));
        }
    }
    mb.build()
}

/// The chain's exact state at `t`: `exp(A t) x0`, `A` written from the equations by hand.
fn chain_reference(x0: &[f64], t: f64) -> Vec<f64> {
    let n = CHAIN;
    let mut a = nalgebra::DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        // Spring i (to the left) and spring i + 1 (to the right) act on mass i.
        let (k, c) = (stiffness(i), 2.0 * stiffness(i).sqrt());
        a[(n + i, i)] -= k;
        a[(n + i, n + i)] -= c;
        if i > 0 {
            a[(n + i, i - 1)] += k;
            a[(n + i, n + i - 1)] += c;
        }
        if i + 1 < n {
            let (k, c) = (stiffness(i + 1), 2.0 * stiffness(i + 1).sqrt());
            a[(n + i, i)] -= k;
            a[(n + i, n + i)] -= c;
            a[(n + i, i + 1)] += k;
            a[(n + i, n + i + 1)] += c;
        }
    }
    let e = (a * t).exp();
    (e * nalgebra::DVector::from_column_slice(x0)).iter().copied().collect()
}

fn relative_error(y: &[f64], reference: &[f64], atol: &[f64]) -> f64 {
    y.iter().zip(reference).zip(atol).map(|((a, b), t)| (a - b).abs() / (b.abs() + t)).fold(0.0, f64::max)
}

struct Outcome {
    steps: usize,
    ms: f64,
    last: Vec<f64>,
}

fn best_of_3(mut run: impl FnMut() -> Result<(usize, Vec<f64>), symdyn::Error>) -> Result<Outcome, symdyn::Error> {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..3 {
        let t0 = Instant::now();
        let o = run()?;
        best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        out = Some(o);
    }
    let (steps, last) = out.expect("three runs");
    Ok(Outcome { steps, ms: best, last })
}

fn line(problem: &str, method: &str, rtol: f64, o: &Outcome, reference: &[f64], atol: &[f64]) {
    println!(
        "stiff problem={problem} method={method} rtol={rtol:e} steps={} ms={:.3} err={:.3e}",
        o.steps,
        o.ms,
        relative_error(&o.last, reference, atol)
    );
}

fn solve<S: OdeSystem>(
    method: &str,
    sys: &mut S,
    x0: &[f64],
    t1: f64,
    rtol: f64,
    atol: &[f64],
) -> Result<(usize, Vec<f64>), symdyn::Error> {
    if method == "diffsol_bdf" {
        return diffsol_bdf(sys, x0, t1, rtol, atol);
    }
    let (r, a) = (Tolerance::All(rtol), Tolerance::Each(atol.to_vec()));
    let out = Output::at(&[t1]);
    let stats = |st: &ImplicitStats| {
        if std::env::var_os("STIFF_STATS").is_some() {
            eprintln!("# {method} {st:?}");
        }
    };
    let run = match method {
        "radau" => Radau5::new(rtol, 0.0).with_tolerances(r, a).integrate_with_stats(sys, 0.0, x0, t1, &out, &mut []),
        "bdf" => Bdf::new(rtol, 0.0).with_tolerances(r, a).integrate_with_stats(sys, 0.0, x0, t1, &out, &mut []),
        _ => DormandPrince::new(rtol, 0.0)
            .with_tolerances(r, a)
            .with_max_steps(20_000_000)
            .integrate(sys, 0.0, x0, t1, &out, &mut [])
            .map(|t| (t, ImplicitStats::default())),
    };
    let (traj, st) = run.map_err(|f| f.error)?;
    stats(&st);
    let (_, last) = traj.last().expect("a finished run has samples");
    Ok((traj.step_stats().0, last.to_vec()))
}

/// The same system through diffsol's BDF (dense nalgebra LU), with the same right-hand side and the
/// same Jacobian: diffsol asks for Jacobian-vector products and builds the matrix from `n` of them
/// at one state, so the system's Jacobian is computed once per state and the products read from it.
fn diffsol_bdf<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    t1: f64,
    rtol: f64,
    atol: &[f64],
) -> Result<(usize, Vec<f64>), symdyn::Error> {
    use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector};
    use std::cell::RefCell;
    let n = x0.len();
    let sys = RefCell::new(sys);
    let error: RefCell<Option<symdyn::Error>> = RefCell::new(None);
    // The Jacobian held, and the state and time it is for.
    let held = RefCell::new((f64::NAN, vec![f64::NAN; n], vec![0.0; n * n]));
    let keep = |r: Result<(), symdyn::Error>| {
        if let Err(e) = r {
            error.borrow_mut().get_or_insert(e);
        }
    };
    let problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol(atol.iter().copied())
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, dx: &mut [f64]| keep(sys.borrow_mut().rhs(t, x, dx)),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], out: &mut [f64]| {
                let mut h = held.borrow_mut();
                if h.0 != t || h.1 != x {
                    let mut s = sys.borrow_mut();
                    let exact = s.jacobian(t, x, &mut h.2);
                    if !matches!(exact, Ok(true)) {
                        // No exact Jacobian: central differences, as diffsol would take them itself.
                        let mut xp = x.to_vec();
                        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
                        for j in 0..n {
                            let d = f64::EPSILON.cbrt() * x[j].abs().max(1e-8);
                            xp[j] = x[j] + d;
                            keep(s.rhs(t, &xp, &mut fp));
                            xp[j] = x[j] - d;
                            keep(s.rhs(t, &xp, &mut fm));
                            xp[j] = x[j];
                            for i in 0..n {
                                h.2[i * n + j] = (fp[i] - fm[i]) / (2.0 * d);
                            }
                        }
                    }
                    h.0 = t;
                    h.1.copy_from_slice(x);
                }
                for i in 0..n {
                    out[i] = (0..n).map(|j| h.2[i * n + j] * v[j]).sum();
                }
            },
        )
        .init(|_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(x0), n)
        .build()
        .map_err(|e| symdyn::Error::InvalidOption { what: format!("diffsol: {e}") })?;
    let mut solver =
        problem.bdf::<NalgebraLU<f64>>().map_err(|e| symdyn::Error::InvalidOption { what: format!("diffsol: {e}") })?;
    solver.set_stop_time(t1).map_err(|e| symdyn::Error::InvalidOption { what: format!("diffsol: {e}") })?;
    loop {
        match solver.step() {
            Ok(OdeSolverStopReason::TstopReached) => break,
            Ok(_) => {}
            Err(e) => return Err(symdyn::Error::InvalidOption { what: format!("diffsol: {e}") }),
        }
        if let Some(e) = error.borrow_mut().take() {
            return Err(e);
        }
    }
    let steps = solver.get_statistics().number_of_steps;
    let last = solver.state().y.clone_as_vec();
    Ok((steps, last))
}

fn main() -> Result<(), symdyn::Error> {
    let args: Vec<String> = std::env::args().collect();
    let rtol = args.windows(2).find(|w| w[0] == "--rtol").and_then(|w| w[1].parse::<f64>().ok()).unwrap_or(1e-6);

    let vdp_atol = [rtol, rtol];
    for method in ["radau", "bdf", "diffsol_bdf", "dopri"] {
        let o = best_of_3(|| solve(method, &mut vdp(), &[2.0, 0.0], 3000.0, rtol, &vdp_atol))?;
        line("vdp1000", method, rtol, &o, &VDP_REF, &vdp_atol);
    }

    let model = chain_model()?;
    let rhs = StateDerivative::new(&kane(&model)?)?;
    let p = rhs.layout().bind().finish()?;
    let x0: Vec<f64> = (0..2 * CHAIN).map(|i| if i < CHAIN { 0.1 * (i + 1) as f64 } else { 0.0 }).collect();
    let reference = chain_reference(&x0, 10.0);
    let chain_atol = vec![rtol * 1e-2; 2 * CHAIN];
    for method in ["radau", "bdf", "diffsol_bdf", "dopri"] {
        let o = best_of_3(|| solve(method, &mut MechanicalSystem::new(&rhs, &p), &x0, 10.0, rtol, &chain_atol))?;
        line("chain20", method, rtol, &o, &reference, &chain_atol);
    }

    let rob_atol = [1e-6 * rtol, 1e-10 * rtol, 1e-6 * rtol];
    for method in ["radau", "bdf", "diffsol_bdf"] {
        let o = best_of_3(|| solve(method, &mut robertson(), &[1.0, 0.0, 0.0], 1e11, rtol, &rob_atol))?;
        line("robertson", method, rtol, &o, &ROB_REF, &rob_atol);
    }
    Ok(())
}
