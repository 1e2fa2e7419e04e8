//! Where the bicycle's time goes, phase by phase, in a fresh process: model building, the kinematics
//! in the speeds, Kane's equations (with the constraints derived), compilation, and one linearization.
//!
//! `cargo run --release --example bicycle_phases`

use std::time::Instant;
use symdyn::dynamics::kane;
use symdyn::models::bicycle;
use symdyn::numeric::StateDerivative;

fn main() -> Result<(), symdyn::Error> {
    let t = Instant::now();
    let bike = bicycle();
    let build = t.elapsed();
    let t = Instant::now();
    bike.model.kinematics()?;
    let kin = t.elapsed();
    let t = Instant::now();
    let eom = kane(&bike.model)?;
    let eq = t.elapsed();
    let t = Instant::now();
    let rhs = StateDerivative::new(&eom)?;
    let compile = t.elapsed();
    let p = rhs.layout().parameters_from(&bike.benchmark())?;
    let t = Instant::now();
    let lin = rhs.linearize(0.0, &bike.upright(1.0, &p)?, &[0.0, 0.0], &p)?;
    let linearize = t.elapsed();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let (ops_dyn, ops_con) = (rhs.tape().operation_count(), rhs.constraint_tape().map_or(0, |c| c.operation_count()));
    println!(
        "bicycle phases: model {:.1} ms, kinematics {:.1} ms, kane + constraints {:.1} ms, compile {:.1} ms ({ops_dyn} + {ops_con} ops), linearize {:.2} ms ({} states)",
        ms(build),
        ms(kin),
        ms(eq),
        ms(compile),
        ms(linearize),
        lin.states.len()
    );
    Ok(())
}
