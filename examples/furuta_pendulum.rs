//! A Furuta (rotary inverted) pendulum built from joints: an arm turned about the vertical by a motor,
//! held by a spring, and a pendulum on a damped hinge along the arm. Kane's equations, their
//! linearization upright, an LQR gain, then the nonlinear model balanced from 0.2 rad for 10 s.
//!
//! `cargo run --release --example furuta_pendulum`
//!
//! The model is the lines between the two `// model:` markers (counted by CI: at most 20; sympy's
//! joints-and-System version of the same mechanism takes 27).

use nalgebra::DMatrix;
use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::numeric::{Linearizer, MechanicalSystem, StateDerivative, lqr};
use symdyn::symbolic::Symbol;
use symdyn::system::{Actuator, Inertia, Joint, LinearDamper, LinearSpring, System, xyz};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    // model: begin
    let [m1, m2, l1, l2, j1, j2, k, c, g] = ["m1", "m2", "l1", "l2", "J1", "J2", "k", "c", "g"].map(Symbol::constant);
    let tau = Symbol::input("tau");
    let mut sys = System::new();
    let arm = sys.rigid_body("arm", &m1, Inertia::principal(0, &j1, &j1))?;
    let pendulum = sys.rigid_body("pendulum", &m2, Inertia::principal(&j2, &j2, 0))?;
    let base = sys.join(Joint::pin("base", sys.ground(), arm).axis(xyz(0, 0, 1)).child_point(xyz(-&l1 / 2, 0, 0)))?;
    let hinge = Joint::pin("hinge", arm, pendulum).axis(xyz(1, 0, 0)).parent_point(xyz(&l1 / 2, 0, 0));
    let hinge = sys.join(hinge.child_point(xyz(0, 0, -&l2 / 2)))?;
    sys.add(&Actuator::new(&tau, base))?.add(&LinearSpring::new(&k, 0, base))?.add(&LinearDamper::new(&c, hinge))?;
    sys.gravity(-(sys.newtonian().z() * &g));
    let model = sys.build()?;
    // model: end
    let eom = kane(&model)?;
    let rhs = StateDerivative::new(&eom)?;
    println!(
        "derived and compiled in {:.2} ms ({} operations)",
        t0.elapsed().as_secs_f64() * 1e3,
        rhs.tape().operation_count()
    );
    println!("states: {:?}, input: {:?}", rhs.layout().state_names(), rhs.layout().input_names());
    let (ma, mp, la, lp) = (0.3, 0.1, 0.3, 0.25);
    let p = rhs
        .layout()
        .bind()
        .set("m1", ma)
        .set("m2", mp)
        .set("l1", la)
        .set("l2", lp)
        .set("J1", ma * la * la / 12.0)
        .set("J2", mp * lp * lp / 12.0)
        .set("k", 0.05)
        .set("c", 1e-3)
        .set("g", 9.81)
        .finish()?;
    let lin = Linearizer::new(&rhs).linearize(0.0, &[0.0; 4], &[0.0], &p)?;
    let design = lqr(&lin.a, &lin.b, &DMatrix::identity(4, 4), &DMatrix::from_element(1, 1, 1.0))?;
    let gain: Vec<f64> = (0..4).map(|j| design.k[(0, j)]).collect();
    println!("K = [{}]", gain.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", "));
    let slowest = design.closed_loop.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    println!("closed-loop eigenvalues: all with real part at most {slowest:.4}");
    let kk = gain.clone();
    let mut sim =
        MechanicalSystem::new(&rhs, &p).with_inputs(move |_t, x, r| r[0] = -(0..4).map(|i| kk[i] * x[i]).sum::<f64>());
    let traj = ExplicitRk::rk4().integrate(
        &mut sim,
        0.0,
        &[0.0, 0.2, 0.0, 0.0],
        FixedSteps::new(1e-3, 10_000),
        &Output::every(10),
        &mut [],
    )?;
    let hinge_angle = traj.column(sys.coordinates(hinge)?[0].name())?;
    let worst =
        traj.times().iter().zip(&hinge_angle).filter(|(t, _)| **t >= 9.0).map(|(_, v)| v.abs()).fold(0.0, f64::max);
    println!("balanced from 0.2 rad: max |q_hinge| over the last second {worst:.3e} rad");
    #[cfg(feature = "viz")]
    {
        // The model's own drawing: the arm and the pendulum as links between their joint points.
        let out = std::path::Path::new("target/furuta_pendulum");
        std::fs::create_dir_all(out)?;
        let path = out.join("furuta_pendulum.html");
        let page = symdyn::viz::Page { title: "Furuta pendulum balanced by LQR".into(), ..Default::default() };
        let scene = symdyn::viz::Scene::from_model(&model)?;
        let feedback = |_t: f64, x: &[f64]| vec![-(0..4).map(|i| gain[i] * x[i]).sum::<f64>()];
        symdyn::viz::write_html(&path, &eom, &scene, &traj, &p, &feedback, &page)?;
        println!("animation: {}", path.display());
    }
    Ok(())
}
