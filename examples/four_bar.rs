//! A four-bar linkage (one degree of freedom, a closed loop): Kane's and Lagrange's equations with two
//! configuration constraints, a consistent initial state by Newton's method, then 10 s by RK4 at
//! h = 1 ms with projection onto the loop after every step (and, for comparison, without it).
//!
//! `cargo run --release --example four_bar`

use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::models::four_bar;
use symdyn::numeric::{DriftControl, Energy, MechanicalSystem, StateDerivative};

fn main() -> Result<(), symdyn::Error> {
    let t0 = std::time::Instant::now();
    let fb = four_bar();
    let k = kane(&fb.model)?;
    let l = lagrange(&fb.model, Gravity::Potential)?;
    let kn = StateDerivative::new(&k)?;
    let ln = StateDerivative::new(&l)?;
    println!("derived and compiled in {:.1} ms", t0.elapsed().as_secs_f64() * 1e3);
    let p = kn.layout().parameters_from(&fb.parameters())?;
    let pl = ln.layout().parameters_from(&fb.parameters())?;
    let x0 = kn.make_consistent(0.0, &fb.initial_guess(), &p)?;
    println!("consistent initial state: {:?}", x0);
    let (mut dk, mut dl) = (vec![0.0; 6], vec![0.0; 6]);
    kn.eval(&mut kn.workspace(), 0.0, &x0, &[], &p, &mut dk)?;
    ln.eval(&mut ln.workspace(), 0.0, &x0, &[], &pl, &mut dl)?;
    let gap = dk.iter().zip(&dl).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("Kane vs Lagrange (with multipliers) at x0: max |dx| difference {gap:.3e}");

    let energy = Energy::new(&fb.model, kn.layout())?;
    let e0 = energy.at(0.0, &x0, &[], &p)?;
    let (h, steps) = (1e-3, 10_000);
    let t = std::time::Instant::now();
    let mut sys = MechanicalSystem::new(&kn, &p);
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &x0, FixedSteps::new(h, steps), &Output::every(10), &mut [])
        .map_err(|f| f.error)?;
    let run = t.elapsed();
    let worst = sys.residuals_along(&traj)?.iter().map(|r| r.max()).fold(0.0, f64::max);
    let last = traj.state(traj.len() - 1).unwrap();
    let mut free = MechanicalSystem::new(&kn, &p).with_drift_control(DriftControl::None);
    let drift = ExplicitRk::rk4()
        .integrate(&mut free, 0.0, &x0, FixedSteps::new(h, steps), &Output::every(10), &mut [])
        .map_err(|f| f.error)?;
    let drifted = free.residuals_along(&drift)?.iter().map(|r| r.max()).fold(0.0, f64::max);
    let e1 = energy.at(10.0, last, &[], &p)?;
    println!("simulated 10 s (RK4, h = 1 ms, projection) in {:.2} ms", run.as_secs_f64() * 1e3);
    println!("final state: {:?}", last);
    println!("max loop residual along the run: {} (without projection: {})", c_exp3(worst), c_exp3(drifted));
    println!("energy drift: {} J", c_exp3(e1 - e0));
    let end = kn.residuals(10.0, last, &p)?;
    println!("loop residual: {} m", c_exp3(end.configuration));
    Ok(())
}

/// `v` as C's `%.3e` writes it (`1.409e-11`, `4.388e-03`): the fixed output lines are read by machine.
fn c_exp3(v: f64) -> String {
    let s = format!("{v:.3e}");
    let (m, e) = s.split_once('e').expect("exponent form");
    let e: i32 = e.parse().expect("integer exponent");
    format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}
