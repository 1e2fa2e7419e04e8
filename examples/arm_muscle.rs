//! An elbow flexed by a muscle: the upper arm fixed and vertical, the forearm on a pin at the elbow
//! (horizontal at rest), a rigid-tendon musculotendon (De Groote et al. 2016 curves) from a point on
//! the upper arm to a point on the forearm, and first-order activation dynamics. The excitation steps
//! from 0 to 1 at t = 0.1 s; the activation is a state beside the elbow's angle and speed.
//!
//! `cargo run --release --example arm_muscle`

use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::numeric::{MechanicalSystem, StateDerivative};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    // De Groote's activation time constant (15 ms) and the default fibre damping.
    let arm = symdyn::models::arm_muscle(0.015, 0.1)?;
    let (sys, model, elbow) = (&arm.system, &arm.model, arm.elbow);
    let eom = kane(model)?;
    let rhs = StateDerivative::new(&eom)?;
    println!("derived and compiled in {:.2} ms", t0.elapsed().as_secs_f64() * 1e3);
    println!("states: {:?}, inputs: {:?}", rhs.layout().state_names(), rhs.layout().input_names());
    let p = rhs.layout().parameters_from(&arm.parameters())?;
    let mut sim = MechanicalSystem::new(&rhs, &p).with_inputs(|t, _x, r| r[0] = if t >= 0.1 { 1.0 } else { 0.0 });
    let mut traj = ExplicitRk::rk4().integrate(
        &mut sim,
        0.0,
        &[0.0, 0.0, 0.0],
        FixedSteps::new(1e-4, 10_000),
        &Output::every(10),
        &mut [],
    )?;
    let q_name = sys.coordinates(elbow)?[0].name().to_string();
    let (q, a) = (traj.column(&q_name)?, traj.column("a_biceps")?);
    // Every millisecond is kept (for the animation); every 0.1 s is printed.
    for (i, t) in traj.times().iter().enumerate().step_by(100) {
        println!("t={t:.1} s elbow={:+.4} rad activation={:.4}", q[i], a[i]);
    }
    // The biceps' tendon force along the run, the tension the page colours it by.
    let tension = sys.pathways()[0].2.clone();
    let force = symdyn::numeric::Outputs::new(&eom, &[("biceps tension", tension)])?.along(&traj, &p)?;
    traj.add_column("biceps tension", force[0].clone())?;
    traj.set_unit("biceps tension", "N")?;
    #[cfg(feature = "viz")]
    {
        // The forearm as a link from the elbow, and the muscle along its pathway, coloured by its
        // tension (the System knows both).
        let out = std::path::Path::new("target/arm_muscle");
        std::fs::create_dir_all(out)?;
        let path = out.join("arm_muscle.html");
        let mut scene = symdyn::viz::Scene::from_model(model)?;
        scene.add_pathways(sys)?;
        let excitation = |t: f64| if t >= 0.1 { 1.0 } else { 0.0 };
        let page = symdyn::viz::Page { title: "forearm lifted by a Hill-type biceps".into(), ..Default::default() };
        symdyn::viz::write_html(&path, &eom, &scene, &traj, &p, &|t, _| vec![excitation(t)], &page)?;
        println!("animation: {}", path.display());
    }
    Ok(())
}
