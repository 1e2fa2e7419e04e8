//! The Python sweep's Monte Carlo on the Rust side: thousands of 10 s cart-pole simulations (RK4,
//! 1 ms steps) over parameters within 10 % of their defaults and initial angles within 0.3 rad, each
//! balanced by one LQR gain, run on one thread and (with `--features rayon`) across rayon's threads.
//!
//! `cargo run --release --features rayon --example sweep -- --sims 10000` prints, per backend,
//! `sweep backend=<serial|rayon> workers=<n> sims=<n> seconds=<s>`, then whether the backends agree.

use nalgebra::DMatrix;
use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::models::cart_pole;
use symdyn::numeric::{Linearizer, MechanicalSystem, Parameters, StateDerivative, lqr};

/// A small deterministic generator (xorshift64*), so that every backend draws the same cases.
struct Draws(u64);

impl Draws {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// One case's result: the largest |theta| and the final state.
fn run(rhs: &StateDerivative, p: &Parameters, gain: &[f64], theta0: f64) -> Result<[f64; 5], symdyn::Error> {
    let k = gain.to_vec();
    let mut sys =
        MechanicalSystem::new(rhs, p).with_inputs(move |_t, x, r| r[0] = -(0..4).map(|i| k[i] * x[i]).sum::<f64>());
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &[0.0, theta0, 0.0, 0.0], FixedSteps::new(1e-3, 10_000), &Output::every(100), &mut [])
        .map_err(|f| f.error)?;
    let worst = (0..traj.len()).map(|i| traj.state(i).expect("a sample")[1].abs()).fold(0.0, f64::max);
    let (_, last) = traj.last().expect("a final state");
    Ok([worst, last[0], last[1], last[2], last[3]])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let sims: usize = match args.iter().position(|a| a == "--sims") {
        Some(i) => args.get(i + 1).ok_or("--sims needs a number")?.parse()?,
        None => 10_000,
    };
    let cp = cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    let base = rhs.layout().parameters_from(&cp.parameters())?;
    let lin = Linearizer::new(&rhs).linearize(0.0, &[0.0; 4], &[0.0], &base)?;
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 10.0, 1.0, 1.0]));
    let design = lqr(&lin.a, &lin.b, &q, &DMatrix::identity(1, 1))?;
    let gain: Vec<f64> = (0..4).map(|j| design.k[(0, j)]).collect();
    let names = rhs.layout().parameter_names();
    let mut draws = Draws(2026);
    let cases: Vec<(Parameters, f64)> = (0..sims)
        .map(|_| {
            let mut p = base.clone();
            for (name, v) in names.iter().zip(base.values().to_vec()) {
                p.set(name.as_str(), v * draws.uniform(0.9, 1.1)).expect("a parameter of the layout");
            }
            (p, draws.uniform(-0.3, 0.3))
        })
        .collect();

    let t0 = std::time::Instant::now();
    let serial: Vec<[f64; 5]> = cases.iter().map(|(p, th)| run(&rhs, p, &gain, *th)).collect::<Result<_, _>>()?;
    println!("sweep backend=serial workers=1 sims={sims} seconds={:.3}", t0.elapsed().as_secs_f64());

    #[cfg(feature = "rayon")]
    {
        use rayon::prelude::*;
        let t0 = std::time::Instant::now();
        let parallel: Vec<[f64; 5]> =
            cases.par_iter().map(|(p, th)| run(&rhs, p, &gain, *th)).collect::<Result<_, _>>()?;
        println!(
            "sweep backend=rayon workers={} sims={sims} seconds={:.3}",
            rayon::current_num_threads(),
            t0.elapsed().as_secs_f64()
        );
        println!("# rayon results identical to serial: {}", parallel == serial);
        if parallel != serial {
            return Err("the backends disagree".into());
        }
    }
    let balanced = serial.iter().filter(|r| r[2].abs() < 0.05).count();
    let worst = serial.iter().map(|r| r[0]).fold(0.0, f64::max);
    println!("# balanced: {balanced} of {sims}; largest angle {worst:.3} rad");
    Ok(())
}
