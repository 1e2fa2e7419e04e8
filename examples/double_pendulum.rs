//! The double pendulum by Lagrange's method, simulated for 20 s by Dormand-Prince 5(4) at rtol 1e-10
//! from a large swing; prints the largest energy error (the motion is chaotic, the energy is not) and,
//! with the `plot` feature, plots the angles and the energy error.
//!
//! `cargo run --release --features plot --example double_pendulum`

use symdyn::dynamics::{Gravity, lagrange};
use symdyn::integrate::{DormandPrince, Output};
use symdyn::models::double_pendulum;
use symdyn::numeric::{Energy, MechanicalSystem, StateDerivative};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dp = double_pendulum();
    let rhs = StateDerivative::new(&lagrange(&dp.model, Gravity::Potential)?)?;
    let p = rhs.layout().bind().set("m1", 1.0).set("m2", 1.0).set("l1", 1.0).set("l2", 1.0).set("g", 9.81).finish()?;
    let x0 = [2.0, -1.0, 0.0, 0.0];
    let times: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.01).collect();
    let t = std::time::Instant::now();
    let mut traj = DormandPrince::new(1e-10, 1e-12).integrate(
        &mut MechanicalSystem::new(&rhs, &p),
        0.0,
        &x0,
        20.0,
        &Output::at(&times),
        &mut [],
    )?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let e = Energy::new(&dp.model, rhs.layout())?.along(&traj, &p, |_, _| vec![])?;
    let worst = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max);
    let (steps, rejected, evals) = traj.step_stats();
    println!("states: {:?}", traj.state_names());
    let (_, x) = traj.last().expect("samples");
    println!("final state at t = 20: q1={:.9} q2={:.9} q1'={:.9} q2'={:.9}", x[0], x[1], x[2], x[3]);
    println!("energy error: {worst:.3e} J (of {:.6} J)", e[0]);
    println!("{steps} steps, {rejected} rejected, {evals} evaluations, {ms:.1} ms");
    traj.add_column("E - E(0) [J]", e.iter().map(|v| v - e[0]).collect())?;
    let out = std::path::Path::new("target/double_pendulum");
    std::fs::create_dir_all(out)?;
    traj.write_csv(&mut std::io::BufWriter::new(std::fs::File::create(out.join("double_pendulum.csv"))?))?;
    println!("wrote {}", out.join("double_pendulum.csv").display());
    #[cfg(feature = "plot")]
    {
        let path = out.join("double_pendulum.svg");
        symdyn::plot::plot_columns(
            &traj,
            &["q1", "q2", "E - E(0) [J]"],
            &path,
            "double pendulum, Dormand-Prince rtol 1e-10",
        )?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
