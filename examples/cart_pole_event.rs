//! An event: the chapter's cart-pole released from theta = 0.1 rad, stopped when the pole reaches
//! horizontal (theta = pi/2), located to 1e-12 s; by RK4 at h = 1 ms and by Dormand-Prince.
//!
//! `cargo run --release --example cart_pole_event`

use symdyn::dynamics::kane;
use symdyn::integrate::{DormandPrince, Event, ExplicitRk, FixedSteps, Output, Stop};
use symdyn::models::cart_pole;
use symdyn::numeric::{MechanicalSystem, StateDerivative};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cp = cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    let p = rhs.layout().parameters_from(&cp.parameters())?;
    let theta = rhs.layout().state_index("theta")?;
    let horizontal = |_t: f64, x: &[f64]| x[theta] - std::f64::consts::FRAC_PI_2;
    let x0 = [0.0, 0.1, 0.0, 0.0];
    let mut events = [Event::stop_when(horizontal)];
    let rk = ExplicitRk::rk4().integrate(
        &mut MechanicalSystem::new(&rhs, &p),
        0.0,
        &x0,
        FixedSteps::new(1e-3, 10_000),
        &Output::every(100),
        &mut events,
    )?;
    let mut events = [Event::stop_when(horizontal)];
    let dp = DormandPrince::new(1e-12, 1e-14).integrate(
        &mut MechanicalSystem::new(&rhs, &p),
        0.0,
        &x0,
        10.0,
        &Output::every(1),
        &mut events,
    )?;
    for (name, tr) in [("RK4 h = 1 ms", &rk), ("Dormand-Prince rtol 1e-12", &dp)] {
        match tr.stop() {
            Some(Stop::Event { t, .. }) => {
                let (_, x) = tr.last().expect("samples");
                println!("{name}: theta reaches pi/2 at t = {t:.12} s (x = {:.9} m, theta' = {:.9} rad/s)", x[0], x[3]);
            }
            other => println!("{name}: no crossing ({other:?})"),
        }
    }
    Ok(())
}
