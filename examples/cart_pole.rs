//! The chapter's inverted pendulum on a cart, end to end: derived by Kane's method and by Lagrange's,
//! printed as the chapter writes it, checked against Newton-Euler at the chapter's parameter values, then
//! compiled and simulated for 10 s by RK4 at h = 1 ms from theta = 0.1 rad (F_c = 0), written as CSV and
//! plotted (SVG and PNG with the `plot` feature).
//!
//! `cargo run --release --features plot,viz --example cart_pole [-- --out DIR]` (default
//! `target/cart_pole/`); with `viz` it also writes `cart_pole.html`, the run animated, and prints
//! `animation: <path>`.

use symdyn::dynamics::{Gravity, generalized_active_forces, generalized_effective_forces, kane, lagrange};
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::models::cart_pole;
use symdyn::numeric::{Energy, MechanicalSystem, StateDerivative};
use symdyn::symbolic::format_matrix;

fn main() -> Result<(), symdyn::Error> {
    let t0 = std::time::Instant::now();
    let cp = cart_pole();
    let n = &cp.n;
    println!("== Kinematics (30.2, 30.3)");
    println!("^N w^B     = {}", cp.b.ang_vel_in(n)?);
    println!("^N alpha^B = {}", cp.b.ang_acc_in(n)?);
    println!("r^Bcm/No   = {}", cp.bcm.pos_from(&cp.no)?);
    println!("^N v^Bcm   = {}", cp.bcm.vel(n)?);
    println!("^N a^Bcm   = {}", cp.bcm.acc(n)?);

    println!("\n== Generalized forces (30.8) and generalized effective forces (30.10)");
    let fr = generalized_active_forces(&cp.model)?;
    let frs = generalized_effective_forces(&cp.model)?;
    for (r, u) in cp.model.speeds().iter().enumerate() {
        println!("F_{u}  = {}", fr[r]);
        println!("F*_{u} = {}", frs[r].expand()?);
    }
    println!("\n== Kinetic energy (30.9)\nK = {}", cp.model.kinetic_energy()?.expand()?);

    println!("\n== Newton-Euler, A and B separately (30.6): five equations, five unknowns");
    let ne = cp.newton_euler();
    for eq in ne.equations()? {
        println!("{:<36} 0 = {}", eq.label, eq.residual.expand()?);
    }

    let k = kane(&cp.model)?;
    let l = lagrange(&cp.model, Gravity::Potential)?;
    let derive = t0.elapsed();
    println!("\n== Kane's equations, M u' = f (30.10, 30.11)\n{k}");
    println!("== Lagrange's equations (30.9)\n{l}");
    println!("M =\n{}", format_matrix(k.mass_matrix(), 100));
    println!("f =\n{}", format_matrix(k.forcing(), 100));
    println!("LaTeX:\n{}", k.latex());

    println!("== The three methods at the chapter's values (m_A = 10, m_B = 1, L = 0.5, I_zz = 0.08333, g = 9.8)");
    let (kn, ln) = (StateDerivative::new(&k)?, StateDerivative::new(&l)?);
    let p = kn.layout().parameters_from(&cp.parameters())?;
    let (mut wk, mut wl) = (kn.workspace(), ln.workspace());
    let ne = cp.newton_euler().prepare()?;
    let mut worst = 0.0f64;
    for (q, u, f_c) in [([0.0, 0.1], [0.0, 0.0], 0.0), ([0.3, -1.2], [0.5, 2.0], 3.0), ([-1.0, 2.5], [-0.7, 0.4], -5.0)]
    {
        let x = [q[0], q[1], u[0], u[1]];
        let (mut dk, mut dl) = ([0.0; 4], [0.0; 4]);
        kn.eval(&mut wk, 0.0, &x, &[f_c], &p, &mut dk)?;
        ln.eval(&mut wl, 0.0, &x, &[f_c], &p, &mut dl)?;
        let (ak, al) = (&dk[2..], &dl[2..]);
        let mut b = cp.parameters();
        b.set(&cp.x, q[0]).set(&cp.theta, q[1]).set_derivative(&cp.x, 1, u[0]).set_derivative(&cp.theta, 1, u[1]);
        b.set(&cp.f_c, f_c);
        let an = ne.solve(&b)?;
        println!(
            "q = {q:?}, u = {u:?}, F_c = {f_c}:\n  Kane     x'' = {:+.12}, theta'' = {:+.12}\n  Lagrange x'' = {:+.12}, theta'' = {:+.12}\n  Newton-Euler x'' = {:+.12}, theta'' = {:+.12}, R_x = {:.6}, R_y = {:.6}, N = {:.6}",
            ak[0], ak[1], al[0], al[1], an[0], an[1], an[2], an[3], an[4]
        );
        for i in 0..2 {
            worst = worst.max((ak[i] - al[i]).abs()).max((ak[i] - an[i]).abs());
        }
    }
    println!("largest disagreement: {worst:.1e}");
    println!("derivation (model, Kane and Lagrange): {:.3} ms", derive.as_secs_f64() * 1e3);

    println!("\n== Simulation: RK4, h = 1 ms, 10 s, from theta = 0.1 rad at rest, F_c = 0");
    let args: Vec<String> = std::env::args().collect();
    let out = match args.iter().position(|a| a == "--out") {
        Some(i) => std::path::PathBuf::from(args.get(i + 1).map(String::as_str).unwrap_or("target/cart_pole")),
        None => std::path::PathBuf::from("target/cart_pole"),
    };
    let t = std::time::Instant::now();
    let traj = ExplicitRk::rk4()
        .integrate(
            &mut MechanicalSystem::new(&kn, &p),
            0.0,
            &[0.0, 0.1, 0.0, 0.0],
            FixedSteps::new(1e-3, 10_000),
            &Output::every(1),
            &mut [],
        )
        .map_err(|f| f.error)?;
    let sim_ms = t.elapsed().as_secs_f64() * 1e3;
    let (_, x) = traj.last().expect("the run has samples");
    let energy = Energy::new(&cp.model, kn.layout())?.along(&traj, &p, |_, _| vec![0.0])?;
    println!("final state: x={:.12} theta={:.12} x'={:.12} theta'={:.12}", x[0], x[1], x[2], x[3]);
    println!("energy drift: {} J", c_exp3(energy[energy.len() - 1] - energy[0]));
    println!("simulated in {sim_ms:.2} ms ({} samples)", traj.len());
    let mut traj = traj;
    traj.add_column("energy", energy)?;
    traj.set_unit("energy", "J")?;
    std::fs::create_dir_all(&out).map_err(|e| symdyn::Error::Io { reason: format!("{}: {e}", out.display()) })?;
    let csv = out.join("cart_pole.csv");
    let mut file = std::io::BufWriter::new(
        std::fs::File::create(&csv).map_err(|e| symdyn::Error::Io { reason: format!("{}: {e}", csv.display()) })?,
    );
    traj.write_csv(&mut file)?;
    println!("wrote {}", csv.display());
    #[cfg(feature = "plot")]
    {
        // The energy's change is what is worth seeing: it is 1e-11 of a 4.9 J total.
        let e = traj.column("energy")?;
        let mut shown = traj.clone();
        shown.add_column("E - E(0)", e.iter().map(|v| v - e[0]).collect())?;
        shown.set_unit("E - E(0)", "J")?;
        // The pole's tip in the plane of motion, for its path.
        let tip = cp.bcm.pos_from(&cp.no)? + cp.b.y() * cp.l.expr();
        let tip = symdyn::numeric::Outputs::new(&k, &[("tip x", tip.dot(&cp.n.x())?), ("tip y", tip.dot(&cp.n.y())?)])?
            .along(&traj, &p)?;
        for (name, values) in ["tip x", "tip y"].iter().zip(tip) {
            shown.add_column(name, values)?;
            shown.set_unit(name, "m")?;
        }
        for ext in ["svg", "png"] {
            let path = out.join(format!("cart_pole.{ext}"));
            symdyn::plot::plot_columns(
                &shown,
                &["x", "theta", "x'", "theta'", "F_c", "E - E(0)"],
                &path,
                "cart-pole, RK4 h = 1 ms",
            )?;
            println!("wrote {}", path.display());
            let path = out.join(format!("cart_pole_xy.{ext}"));
            symdyn::plot::plot_xy(
                &shown,
                &[("tip x", "tip y"), ("theta", "theta'")],
                &path,
                "cart-pole: the pole tip's path, and theta's phase portrait",
            )?;
            println!("wrote {}", path.display());
        }
    }
    #[cfg(not(feature = "plot"))]
    println!("plots: run with --features plot to write cart_pole.svg and cart_pole.png into {}", out.display());
    #[cfg(feature = "viz")]
    {
        use symdyn::viz::{Color, Geometry, Scene, Shape};
        // The model's own drawing (the pole as a link from the cart through its mass centre), with a
        // box for the cart, which the model knows only as a particle.
        let mut scene = Scene::from_model(&cp.model)?;
        scene.add(
            Shape::new("cart", &cp.a, &cp.n, Geometry::Box { size: [0.4, 0.16, 0.2] }).color(Color(0.5, 0.5, 0.55)),
        );
        scene.add_trail("pole tip", &cp.bcm.locate("tip", cp.b.y() * cp.l.expr()), Color(0.86, 0.22, 0.27));
        let path = out.join("cart_pole.html");
        let t = std::time::Instant::now();
        let page = symdyn::viz::Page {
            title: "cart-pole, RK4 h = 1 ms".into(),
            xy_plots: vec![("theta".into(), "theta'".into())],
            ..Default::default()
        };
        let written = symdyn::viz::write_html(&path, &k, &scene, &traj, &p, &|_, _| vec![0.0], &page)?;
        println!(
            "animation written in {:.1} ms: {} of {} samples, {} kB",
            t.elapsed().as_secs_f64() * 1e3,
            written.samples.len(),
            traj.len(),
            written.html.len() / 1000
        );
        println!("animation: {}", path.display());
    }
    #[cfg(not(feature = "viz"))]
    println!("no animation: run with --features viz to write cart_pole.html into {}", out.display());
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
