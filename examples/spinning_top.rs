//! The heavy symmetric top (3-1-3 Euler angles, Kane's method), spinning fast and precessing: simulated
//! for 10 s by Dormand-Prince 5(4) at rtol 1e-10; prints the energy error and, with the `plot` feature,
//! plots the angles.
//!
//! `cargo run --release --features plot --example spinning_top`

use symdyn::dynamics::kane;
use symdyn::integrate::{DormandPrince, Output};
use symdyn::models::spinning_top;
use symdyn::numeric::{Energy, MechanicalSystem, StateDerivative};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let top = spinning_top();
    let rhs = StateDerivative::new(&kane(&top.model)?)?;
    let mut b = rhs.layout().bind().set("m", 0.5).set("l", 0.05).set("g", 9.81);
    for (name, v) in [("I_xx", 2e-4), ("I_yy", 2e-4), ("I_zz", 1e-4), ("I_xy", 0.0), ("I_yz", 0.0), ("I_zx", 0.0)] {
        b = b.set(name, v);
    }
    let p = b.finish()?;
    println!("states: {:?}", rhs.layout().state_names());
    // Tilted 0.3 rad, spinning at 150 rad/s about its axis (the speeds are the model's: here the angle rates).
    let x0 = [0.0, 0.3, 0.0, 0.0, 0.0, 150.0];
    let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
    let t = std::time::Instant::now();
    let mut traj = DormandPrince::new(1e-10, 1e-12).integrate(
        &mut MechanicalSystem::new(&rhs, &p),
        0.0,
        &x0,
        10.0,
        &Output::at(&times),
        &mut [],
    )?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let e = Energy::new(&top.model, rhs.layout())?.along(&traj, &p, |_, _| vec![])?;
    let worst = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max);
    let (steps, rejected, evals) = traj.step_stats();
    println!("energy error: {worst:.3e} J (of {:.6} J)", e[0]);
    println!("{steps} steps, {rejected} rejected, {evals} evaluations, {ms:.1} ms");
    traj.add_column("E - E(0) [J]", e.iter().map(|v| v - e[0]).collect())?;
    let out = std::path::Path::new("target/spinning_top");
    std::fs::create_dir_all(out)?;
    traj.write_csv(&mut std::io::BufWriter::new(std::fs::File::create(out.join("spinning_top.csv"))?))?;
    println!("wrote {}", out.join("spinning_top.csv").display());
    #[cfg(feature = "plot")]
    {
        let path = out.join("spinning_top.svg");
        symdyn::plot::plot_columns(
            &traj,
            &["psi", "theta", "E - E(0) [J]"],
            &path,
            "spinning top, Dormand-Prince rtol 1e-10",
        )?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
