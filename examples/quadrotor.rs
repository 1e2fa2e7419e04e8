//! A quadrotor on a free joint (position and a unit quaternion, body-frame speeds): four rotor thrusts
//! along the body's z at the ends of its arms, each with a drag torque about z of alternating sense.
//! Hover trim, linearization, an LQR gain on the tangent space (the quaternion's vector part, since
//! its scalar part is fixed to first order by the unit norm), then the nonlinear model flown back to
//! hover from a 1 m offset and a 0.5 rad tilt for 10 s.
//!
//! `cargo run --release --example quadrotor`

use nalgebra::DMatrix;
use symdyn::dynamics::{Load, kane};
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::numeric::{MechanicalSystem, StateDerivative, lqr};
use symdyn::symbolic::Symbol;
use symdyn::system::{Inertia, Joint, System, TorqueActuator, xyz};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let [m, l, ixx, izz, kd, g] = ["m", "l", "Ixx", "Izz", "k_d", "g"].map(Symbol::constant);
    let thrust = ["f1", "f2", "f3", "f4"].map(Symbol::input);
    let mut sys = System::new();
    let body = sys.rigid_body("quad", &m, Inertia::principal(&ixx, &ixx, &izz))?;
    sys.join(Joint::free("fly", sys.ground(), body))?;
    let frame = sys.frame(body)?;
    for (k, (f, at)) in thrust.iter().zip([xyz(&l, 0, 0), xyz(0, &l, 0), xyz(-&l, 0, 0), xyz(0, -&l, 0)]).enumerate() {
        let rotor = sys.point(body, &format!("rotor{}", k + 1), at)?;
        sys.load(Load::force(&rotor, frame.z() * f));
        let sense = if k % 2 == 0 { 1 } else { -1 };
        sys.add(&TorqueActuator::new(&kd * f * sense, &frame.z(), &frame, None))?;
    }
    sys.gravity(-(sys.newtonian().z() * &g));
    sys.inputs(&thrust);
    let model = sys.build()?;
    let eom = kane(&model)?;
    let rhs = StateDerivative::new(&eom)?;
    println!("derived and compiled in {:.2} ms", t0.elapsed().as_secs_f64() * 1e3);
    println!("states: {:?}", rhs.layout().state_names());
    let (mass, gravity) = (1.2, 9.81);
    let p = rhs
        .layout()
        .bind()
        .set("m", mass)
        .set("l", 0.2)
        .set("Ixx", 0.012)
        .set("Izz", 0.022)
        .set("k_d", 0.016)
        .set("g", gravity)
        .finish()?;
    let hover = vec![mass * gravity / 4.0; 4];
    let mut x_hover = vec![0.0; 13];
    x_hover[3] = 1.0;
    let lin = rhs.linearize(0.0, &x_hover, &hover, &p)?;
    let residual = lin.xdot0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    println!("hover trim: {:.4} N per rotor, |x'| there {residual:.1e}", hover[0]);
    // The tangent space: every state but the quaternion's scalar part e0 (index 3).
    let keep: Vec<usize> = (0..13).filter(|&i| i != 3).collect();
    let a = DMatrix::from_fn(12, 12, |i, j| lin.a[(keep[i], keep[j])]);
    let b = DMatrix::from_fn(12, 4, |i, j| lin.b[(keep[i], j)]);
    let design = lqr(&a, &b, &DMatrix::identity(12, 12), &DMatrix::identity(4, 4))?;
    let slowest = design.closed_loop.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    println!(
        "LQR on 12 tangent states: closed-loop real parts at most {slowest:.4}, Riccati residual {:.1e}",
        design.relative_residual
    );
    let k = design.k.clone();
    let control = move |x: &[f64], r: &mut [f64]| {
        // The quaternion's sign is free: take the one with e0 >= 0 so that the error is the short way.
        let s = if x[3] < 0.0 { -1.0 } else { 1.0 };
        let dx: Vec<f64> = keep.iter().map(|&i| if (4..7).contains(&i) { s * x[i] } else { x[i] }).collect();
        for (j, rj) in r.iter_mut().enumerate() {
            *rj = mass * gravity / 4.0 - (0..12).map(|i| k[(j, i)] * dx[i]).sum::<f64>();
        }
    };
    #[cfg(feature = "viz")]
    let control_for_page = control.clone();
    let (half, tilt): (f64, [f64; 3]) = (0.25, [1.0, 1.0, 0.0]);
    let n = (tilt[0] * tilt[0] + tilt[1] * tilt[1]).sqrt();
    let mut x0 = vec![1.0, -0.5, 0.5, half.cos(), half.sin() * tilt[0] / n, half.sin() * tilt[1] / n, 0.0];
    x0.extend([0.0; 6]);
    let mut sim = MechanicalSystem::new(&rhs, &p).with_inputs(move |_t, x, r| control(x, r));
    let traj =
        ExplicitRk::rk4().integrate(&mut sim, 0.0, &x0, FixedSteps::new(1e-3, 10_000), &Output::every(10), &mut [])?;
    let last = traj.state(traj.len() - 1).ok_or("an empty trajectory")?;
    let offset = (last[0] * last[0] + last[1] * last[1] + last[2] * last[2]).sqrt();
    let norm = (3..7).map(|i| last[i] * last[i]).sum::<f64>().sqrt();
    println!(
        "after 10 s: {offset:.3e} m from hover, attitude error {:.3e} rad, |e| - 1 = {:.1e}",
        2.0 * (last[4].hypot(last[5]).hypot(last[6])).asin(),
        norm - 1.0
    );
    #[cfg(feature = "viz")]
    {
        use symdyn::viz::{Color, Geometry, Scene, Shape};
        // The body as its ellipsoid of inertia and axes, with the four rotors as discs and the path of
        // its centre.
        let out = std::path::Path::new("target/quadrotor");
        std::fs::create_dir_all(out)?;
        let path = out.join("quadrotor.html");
        let mut scene = Scene::from_model(&model)?;
        let centre = model.body("quad").map(|b| match b {
            symdyn::dynamics::Body::Rigid(rb) => rb.mass_center.clone(),
            symdyn::dynamics::Body::Particle(pa) => pa.point.clone(),
        });
        if let Some(c) = &centre {
            for (k, at) in [[0.25, 0.0, 0.0], [0.0, 0.25, 0.0], [-0.25, 0.0, 0.0], [0.0, -0.25, 0.0]].iter().enumerate()
            {
                let rotor =
                    Shape::new(format!("rotor {}", k + 1), c, &frame, Geometry::Cylinder { radius: 0.1, length: 0.01 });
                scene.add(rotor.offset(*at).color(Color(0.2, 0.2, 0.25)).opacity(0.8));
            }
            scene.add_trail("centre", c, Color(0.86, 0.22, 0.27));
        }
        let page = symdyn::viz::Page { title: "quadrotor returning to hover under LQR".into(), ..Default::default() };
        let inputs = move |_t: f64, x: &[f64]| {
            let mut r = vec![0.0; 4];
            control_for_page(x, &mut r);
            r
        };
        symdyn::viz::write_html(&path, &eom, &scene, &traj, &p, &inputs, &page)?;
        println!("animation: {}", path.display());
    }
    Ok(())
}
