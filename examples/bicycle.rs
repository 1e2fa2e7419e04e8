//! The Carvallo-Whipple bicycle, built from its four rigid bodies and its rolling constraints with the
//! benchmark parameters of Meijaard, Papadopoulos, Ruina and Schwab (2007): Kane's equations with one
//! configuration constraint and four velocity constraints, linearized exactly about upright straight
//! running, the benchmark's M, C1, K0 and K2 read off and compared with the published values, then the
//! eigenvalues for v = 0..10 m/s and the weave and capsize speeds by bisection on them.
//!
//! `cargo run --release --example bicycle` (with `--features viz` it also simulates 5 s and writes the
//! run's animation, printing `animation: <path>`)

use nalgebra::Matrix2;
use symdyn::dynamics::kane;
use symdyn::models::bicycle;
use symdyn::numeric::StateDerivative;

/// The published benchmark matrices (Meijaard et al. 2007, eq. 5.4), for comparison only.
const PUBLISHED: [(&str, [f64; 4]); 4] = [
    ("M", [80.81722, 2.31941332208709, 2.31941332208709, 0.29784188199686]),
    ("C1", [0.0, 33.86641391492494, -0.85035641456978, 1.68540397397560]),
    ("K0", [-80.95, -2.59951685249872, -2.59951685249872, -0.80329488458618]),
    ("K2", [0.0, 76.59734589573222, 0.0, 2.65431523794604]),
];

fn main() -> Result<(), symdyn::Error> {
    let t0 = std::time::Instant::now();
    let bike = bicycle();
    let eom = kane(&bike.model)?;
    let rhs = StateDerivative::new(&eom)?;
    let p = rhs.layout().parameters_from(&bike.benchmark())?;
    let bm = bike.benchmark_matrices(&rhs, &p)?;
    let elapsed = t0.elapsed();
    println!("model, equations, compilation and the four matrices: {:.1} ms", elapsed.as_secs_f64() * 1e3);
    let mut worst: f64 = 0.0;
    for ((name, want), got) in PUBLISHED.iter().zip([bm.m, bm.c1, bm.k0, bm.k2]) {
        let err = (got - Matrix2::from_row_slice(want)).abs().max();
        worst = worst.max(err);
        println!(
            "{name:<2} = [{:.14}, {:.14}; {:.14}, {:.14}]  (differs from the published by at most {err:.1e})",
            got[(0, 0)],
            got[(0, 1)],
            got[(1, 0)],
            got[(1, 1)]
        );
    }
    println!("largest difference from the published matrices: {worst:.1e}");
    let g = p.get("g")?;
    for v in 0..=10 {
        let ev = bm.eigenvalues(v as f64, g)?;
        let parts: Vec<String> = ev.iter().map(|z| format!("{:.6}+{:.6}i", z.re, z.im)).collect();
        println!("v={v} eigenvalues=[{}]", parts.join(", "));
    }
    println!("weave speed: {:.12} m/s", bm.weave_speed(g, 3.0, 5.0)?);
    println!("capsize speed: {:.12} m/s", bm.capsize_speed(g, 5.0, 8.0)?);
    #[cfg(feature = "viz")]
    {
        use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
        use symdyn::numeric::MechanicalSystem;
        // A run to watch: 5 s at 5 m/s (inside the stable speed range) from upright with a roll rate of
        // 0.5 rad/s, the dependent speeds made consistent, RK4 at 1 ms with projection.
        let mut x0 = bike.upright(5.0, &p)?;
        x0[8 + 3] = 0.5;
        let x0 = rhs.make_consistent(0.0, &x0, &p)?;
        let traj = ExplicitRk::rk4()
            .integrate(
                &mut MechanicalSystem::new(&rhs, &p),
                0.0,
                &x0,
                FixedSteps::new(1e-3, 5_000),
                &Output::every(10),
                &mut [],
            )
            .map_err(|f| f.error)?;
        let out = std::path::Path::new("target/bicycle");
        std::fs::create_dir_all(out).map_err(|e| symdyn::Error::Io { reason: format!("{}: {e}", out.display()) })?;
        let path = out.join("bicycle.html");
        let mut scene = symdyn::viz::Scene::from_model(&bike.model)?;
        // The wheels as discs about their axles (each wheel's frame's y), of the benchmark's radii.
        for (name, radius) in [("R", p.get("r_R")?), ("F", p.get("r_F")?)] {
            if let Some(symdyn::dynamics::Body::Rigid(wheel)) = bike.model.body(name) {
                let disc = symdyn::viz::Geometry::Cylinder { radius, length: 0.04 };
                scene.add(
                    symdyn::viz::Shape::new(format!("wheel {name}"), &wheel.mass_center, &wheel.frame, disc)
                        .along([0.0, 1.0, 0.0])
                        .color(symdyn::viz::Color(0.25, 0.25, 0.28))
                        .opacity(0.85),
                );
            }
        }
        // The camera rides along with the rear frame: the run covers 25 m.
        let page = symdyn::viz::Page {
            title: "Whipple bicycle at 5 m/s, perturbed in roll".into(),
            follow: Some("B".into()),
            ..Default::default()
        };
        symdyn::viz::write_html(&path, &eom, &scene, &traj, &p, &|_, _| vec![0.0; 2], &page)?;
        println!("animation: {}", path.display());
    }
    #[cfg(not(feature = "viz"))]
    println!("no animation: run with --features viz to write target/bicycle/bicycle.html");
    Ok(())
}
