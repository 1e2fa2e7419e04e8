//! The chapter's cart-pole balanced by LQR: linearized upright, gain from the Riccati equation, then the
//! nonlinear model simulated under F_c = -K x from theta = 0.3 rad for 10 s.
//!
//! `cargo run --release --example cart_pole_lqr -- --q 1,1,1,1 --r 1` (weights on [x, theta, x', theta']
//! and on F_c; these are the defaults). Add `--features plot` for the plot of x, theta and F_c.

use nalgebra::DMatrix;
use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::models::cart_pole;
use symdyn::numeric::{Linearizer, MechanicalSystem, StateDerivative, eigenvalues, lqr};

/// `v` with 17 significant digits, in plain decimal.
fn sig17(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v:.16}");
    }
    let digits = 16 - v.abs().log10().floor() as i32;
    format!("{v:.prec$}", prec = digits.max(0) as usize)
}

fn weights(args: &[String], flag: &str, default: &[f64]) -> Result<Vec<f64>, String> {
    match args.iter().position(|a| a == flag) {
        None => Ok(default.to_vec()),
        Some(i) => {
            let text = args.get(i + 1).ok_or(format!("{flag} needs a value"))?;
            text.split(',')
                .map(|s| s.trim().parse::<f64>().map_err(|_| format!("{flag}: `{s}` is not a number")))
                .collect()
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let qd = weights(&args, "--q", &[1.0, 1.0, 1.0, 1.0])?;
    let rd = weights(&args, "--r", &[1.0])?;
    if qd.len() != 4 || rd.len() != 1 {
        return Err("--q takes four weights (x, theta, x', theta') and --r one (F_c)".into());
    }
    let cp = cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    let p = rhs.layout().parameters_from(&cp.parameters())?;
    println!("states: {:?}, input: {:?}", rhs.layout().state_names(), rhs.layout().input_names());
    let lin = Linearizer::new(&rhs).linearize(0.0, &[0.0; 4], &[0.0], &p)?;
    println!("A = {:.6}", lin.a);
    println!("B = {:.6}", lin.b);
    let fmt = |z: &nalgebra::Complex<f64>| format!("{:.6}{:+.6}i", z.re, z.im);
    println!("open-loop eigenvalues: {}", eigenvalues(&lin.a)?.iter().map(fmt).collect::<Vec<_>>().join(", "));
    let design =
        lqr(&lin.a, &lin.b, &DMatrix::from_diagonal(&qd.clone().into()), &DMatrix::from_diagonal(&rd.clone().into()))?;
    let k: Vec<f64> = (0..4).map(|j| design.k[(0, j)]).collect();
    println!("K = [{}]", k.iter().map(|v| sig17(*v)).collect::<Vec<_>>().join(", "));
    println!("closed-loop eigenvalues: {}", design.closed_loop.iter().map(fmt).collect::<Vec<_>>().join(", "));
    println!("Riccati relative residual: {:.1e}", design.relative_residual);

    let gain = k.clone();
    let control = move |x: &[f64]| -(0..4).map(|i| gain[i] * x[i]).sum::<f64>();
    let mut sys = MechanicalSystem::new(&rhs, &p).with_inputs(move |_t, x, r| r[0] = control(x));
    let traj = ExplicitRk::rk4().integrate(
        &mut sys,
        0.0,
        &[0.0, 0.3, 0.0, 0.0],
        FixedSteps::new(1e-3, 10_000),
        &Output::every(10),
        &mut [],
    )?;
    let theta = traj.column("theta")?;
    let worst = traj.times().iter().zip(&theta).filter(|(t, _)| **t >= 9.0).map(|(_, v)| v.abs()).fold(0.0, f64::max);
    println!("max |theta| over the last second: {}", c_exp3(worst));
    // The run recorded the input beside the state: F_c [N] is a column of the CSV already.
    let out = std::path::Path::new("target/cart_pole_lqr");
    std::fs::create_dir_all(out)?;
    traj.write_csv(&mut std::io::BufWriter::new(std::fs::File::create(out.join("cart_pole_lqr.csv"))?))?;
    println!("wrote {}", out.join("cart_pole_lqr.csv").display());
    #[cfg(feature = "plot")]
    {
        let path = out.join("cart_pole_lqr.svg");
        symdyn::plot::plot_columns(&traj, &["x", "theta", "F_c"], &path, "cart-pole under LQR, F_c = -K x")?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// `v` as C's `%.3e` writes it (`1.409e-11`, `4.388e-03`): the fixed output lines are read by machine.
fn c_exp3(v: f64) -> String {
    let s = format!("{v:.3e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let (sign, digits) = if let Some(d) = e.strip_prefix('-') { ('-', d) } else { ('+', e) };
            format!("{m}e{sign}{digits:0>2}")
        }
        None => s,
    }
}
