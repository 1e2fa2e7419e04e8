//! A URDF file to equations of motion and compiled code, timed: what a robotics user measures first.
//!
//! `cargo run --release --example robot -- <file.urdf> [--floating] [--emit-rust <dir>] [--emit-c <dir>]` (add
//! `--features jit` for the machine-code back-end) prints one line:
//!
//! `robot name=<> dof=<> derive_ms=<> compile_ms=<> ops=<> ns_per_call=<backend:ns,...>`
//!
//! then a comment line with the robotics set timed the same way (`# robotics name=<> form=<expanded|
//! recursive> id_ops=<> id_ns=<> mass_matrix_ops=<> mass_matrix_ns=<>`, by the JIT with `--features
//! jit`, by the interpreter otherwise).
//!
//! - `derive_ms`: reading the file, building the system and Kane's method (best of 3);
//! - `compile_ms`: `StateDerivative::new` (best of 3);
//! - `ops`: the operations of the fused program `[x; r] -> x'` that the JIT and the emitted code run
//!   (the mass matrix, forcing and kinematic equations with the solve of `M u' = f`);
//! - `ns_per_call`: the median over 9 batches of 20,000 calls cycling over 64 random states (joint
//!   coordinates in [-1, 1], speeds and torques in [-1, 1], a random unit quaternion for a floating
//!   base): `tape` is `StateDerivative::eval` interpreted (dense solve with pivoting), `fused` the
//!   fused program interpreted, `jit` the same program as machine code (feature `jit`), `rust` the
//!   emitted Rust built by cargo in `<dir>` (with `--emit-rust`; its build time is printed as a
//!   comment line first). `--emit-c <dir>` writes `<dir>/robot.{h,c}` (x', M and f, A and B) and
//!   `<dir>/robot_id.{h,c}` (inverse dynamics) for a C toolchain.
//!
//! With `--features viz`, `--animate <dir>` also simulates the robot for 2 s under gravity, from every
//! joint at 0.3 rad (a floating base upright at rest), each actuated joint pulled back to 0 by a PD
//! law (`tau = -40 q - 4 q'`: a joint without limits would otherwise fall for ever), and writes
//! `<dir>/<name>.html` drawn from the file's visuals (meshes found beside the file and under each
//! `--mesh-root <dir>`), printing `animation: <path>` and a `# missing mesh <name>` line for each
//! mesh not found. `--limits` makes the file's joint limits unilateral springs (`Options::limits`,
//! 1e4 N m/rad or N/m, dissipation 0.5 s/m) and lets the joints fall under gravity onto them, with no
//! PD law.

use std::hint::black_box;
use std::time::Instant;
use symdyn::dynamics::kane;
use symdyn::numeric::StateDerivative;
use symdyn::urdf::{self, Base, Options};

fn best_of<T>(n: usize, mut f: impl FnMut() -> Result<T, symdyn::Error>) -> Result<(f64, T), symdyn::Error> {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let t0 = Instant::now();
        let v = f()?;
        best = best.min(t0.elapsed().as_secs_f64());
        out = Some(v);
    }
    Ok((best * 1e3, out.expect("n > 0")))
}

/// A small deterministic generator (xorshift), so every run times the same states.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn median_ns(mut f: impl FnMut(usize)) -> f64 {
    let iters = 20_000;
    let mut times: Vec<f64> = (0..9)
        .map(|_| {
            let t0 = Instant::now();
            for i in 0..iters {
                f(i & 63);
            }
            t0.elapsed().as_secs_f64() * 1e9 / iters as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[4]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // The file is the one argument that is neither a flag nor a flag's value.
    let valued = ["--emit-rust", "--emit-c", "--animate", "--mesh-root"];
    let Some(path) = args
        .iter()
        .enumerate()
        .find(|(i, a)| {
            let is_value = *i > 0 && valued.contains(&args[i - 1].as_str());
            !a.starts_with("--") && !is_value
        })
        .map(|(_, a)| a)
    else {
        eprintln!(
            "usage: robot <file.urdf> [--floating] [--limits] [--emit-rust <dir>] [--emit-c <dir>] [--animate <dir> [--mesh-root <dir>]...]"
        );
        std::process::exit(2);
    };
    let floating = args.iter().any(|a| a == "--floating");
    let emit_dir = args.windows(2).find(|w| w[0] == "--emit-rust").map(|w| w[1].clone());
    let emit_c = args.windows(2).find(|w| w[0] == "--emit-c").map(|w| w[1].clone());
    let limits = args.iter().any(|a| a == "--limits");
    let options = Options::default()
        .base(if floating { Base::Floating } else { Base::Fixed })
        .limits(limits.then_some((1e4, 0.5)));
    let (derive_ms, (robot, eom)) = best_of(3, || {
        let robot = urdf::read(path)?.robot(&options)?;
        let eom = kane(&robot.model()?)?;
        Ok((robot, eom))
    })?;
    let (compile_ms, rhs) = best_of(3, || StateDerivative::new(&eom))?;
    let fused = rhs.fused_tape();
    let layout = rhs.layout();
    let (nx, nr) = (layout.n_states(), layout.n_inputs());
    let nq = eom.coordinates().len();
    let p = layout.bind().finish()?;
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..64)
        .map(|_| {
            let mut x: Vec<f64> = (0..nx).map(|_| rng.uniform()).collect();
            if floating {
                let n = x[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
                x[3..7].iter_mut().for_each(|v| *v /= n);
            }
            (x, (0..nr).map(|_| rng.uniform()).collect())
        })
        .collect();
    let mut dx = vec![0.0; nx];
    let mut ws = rhs.workspace();
    let mut backends = Vec::new();
    let tape_ns = median_ns(|k| {
        let (x, r) = &states[k];
        rhs.eval(&mut ws, 0.0, black_box(x), r, &p, &mut dx).expect("a random state evaluates");
        black_box(&dx);
    });
    backends.push(format!("tape:{tape_ns:.0}"));
    let mut fws = fused.workspace::<f64>();
    let mut input = vec![0.0; fused.n_inputs()];
    let mut out = vec![0.0; fused.n_outputs()];
    let fused_ns = median_ns(|k| {
        let (x, r) = &states[k];
        input[..nx].copy_from_slice(x);
        input[nx..nx + nr].copy_from_slice(r);
        fused.eval(&mut fws, black_box(&input), &mut out).expect("sizes fit");
        black_box(&out);
    });
    backends.push(format!("fused:{fused_ns:.0}"));
    #[cfg(feature = "jit")]
    {
        let t0 = Instant::now();
        let jit = rhs.clone().with_jit()?;
        eprintln!("# jit compile_ms={:.1}", t0.elapsed().as_secs_f64() * 1e3);
        let f = jit.jit_function().expect("compiled");
        let mut input = vec![0.0; f.n_inputs()];
        let mut out = vec![0.0; f.n_outputs()];
        let jit_ns = median_ns(|k| {
            let (x, r) = &states[k];
            input[..nx].copy_from_slice(x);
            input[nx..nx + nr].copy_from_slice(r);
            f.call(black_box(&input), &mut out).expect("sizes fit");
            black_box(&out);
        });
        backends.push(format!("jit:{jit_ns:.0}"));
    }
    if let Some(dir) = emit_dir {
        backends.push(format!("rust:{:.0}", emitted_rust_ns(&rhs, &dir, &states)?));
    }
    let _ = nq;
    if let Some(dir) = emit_c {
        std::fs::create_dir_all(&dir)?;
        let c = rhs.emit_c("robot")?;
        std::fs::write(format!("{dir}/robot.h"), &c.header)?;
        std::fs::write(format!("{dir}/robot.c"), &c.source)?;
        let id = symdyn::numeric::Outputs::inverse_dynamics(&eom)?.emit_c("robot_id")?;
        std::fs::write(format!("{dir}/robot_id.h"), &id.header)?;
        std::fs::write(format!("{dir}/robot_id.c"), &id.source)?;
    }
    let robotics = robotics_line(&robot.name, &eom, &states, &p)?;
    println!(
        "robot name={} dof={} derive_ms={derive_ms:.1} compile_ms={compile_ms:.1} ops={} ns_per_call={}",
        robot.name,
        eom.speeds().len(),
        fused.operation_count(),
        backends.join(",")
    );
    println!("{robotics}");
    let animate = args.windows(2).find(|w| w[0] == "--animate").map(|w| w[1].clone());
    #[cfg(feature = "viz")]
    if let Some(dir) = animate {
        let roots: Vec<std::path::PathBuf> =
            std::iter::once(std::path::Path::new(path).parent().unwrap_or(std::path::Path::new(".")).to_path_buf())
                .chain(args.windows(2).filter(|w| w[0] == "--mesh-root").map(|w| std::path::PathBuf::from(&w[1])))
                .collect();
        let out = animate_robot(&robot, &eom, &rhs, &p, std::path::Path::new(&dir), &roots, !limits)?;
        println!("animation: {}", out.display());
    }
    #[cfg(not(feature = "viz"))]
    if animate.is_some() {
        println!("no animation: run with --features viz to write one");
    }
    Ok(())
}

/// Two seconds of the robot under gravity, with a PD law on every actuated joint when `hold` (and on
/// its joint limits otherwise), written as its animation.
#[cfg(feature = "viz")]
#[allow(clippy::too_many_arguments)]
fn animate_robot(
    robot: &urdf::Robot,
    eom: &symdyn::dynamics::Eom,
    rhs: &StateDerivative,
    p: &symdyn::numeric::Parameters,
    dir: &std::path::Path,
    roots: &[std::path::PathBuf],
    hold: bool,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    use symdyn::integrate::{DormandPrince, Output};
    let layout = rhs.layout();
    let mut x0 = vec![0.0; layout.n_states()];
    x0[..layout.dof()].iter_mut().for_each(|q| *q = 0.3);
    for g in eom.unit_quaternions() {
        // A floating base upright and at rest: the quaternion (1, 0, 0, 0), its position at 0.
        g.iter().for_each(|&i| x0[i] = 0.0);
        x0[g[0]] = 1.0;
        x0[..3].iter_mut().for_each(|v| *v = 0.0);
    }
    // tau_<joint> acts on q_<joint>, u_<joint>.
    let names = layout.state_names();
    let gains: Vec<Option<(usize, usize)>> = layout
        .input_names()
        .iter()
        .map(|tau| {
            let joint = tau.strip_prefix("tau_")?;
            let q = names.iter().position(|n| *n == format!("q_{joint}"))?;
            let u = names.iter().position(|n| *n == format!("u_{joint}"))?;
            Some((q, u))
        })
        .collect();
    let pd = move |_t: f64, x: &[f64], r: &mut [f64]| {
        for (r, g) in r.iter_mut().zip(&gains) {
            *r = if hold { g.map_or(0.0, |(q, u)| -40.0 * x[q] - 4.0 * x[u]) } else { 0.0 };
        }
    };
    let traj = DormandPrince::new(1e-8, 1e-10)
        .integrate(
            &mut symdyn::numeric::MechanicalSystem::new(rhs, p).with_inputs(pd),
            0.0,
            &x0,
            2.0,
            &Output::at(&(0..=400).map(|k| k as f64 * 0.005).collect::<Vec<_>>()),
            &mut [],
        )
        .map_err(|f| f.error)?;
    let model = robot.model()?;
    let roots: Vec<&std::path::Path> = roots.iter().map(|r| r.as_path()).collect();
    let drawn = symdyn::viz::Scene::from_robot(robot, &model, &roots)?;
    for m in &drawn.missing_meshes {
        println!("# missing mesh {m}");
    }
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{}.html", robot.name));
    let page = symdyn::viz::Page {
        title: format!(
            "{}, under gravity {}",
            robot.name,
            if hold { "and a PD hold" } else { "onto its joint limits" }
        ),
        ..Default::default()
    };
    // The inputs as the run recorded them, sample by sample.
    let inputs: Vec<Vec<f64>> = layout.input_names().iter().map(|n| traj.column(n)).collect::<Result<_, _>>()?;
    let times = traj.times().to_vec();
    let at = move |t: f64, _x: &[f64]| {
        let i = times.partition_point(|s| *s < t).min(times.len() - 1);
        inputs.iter().map(|c| c[i]).collect::<Vec<f64>>()
    };
    symdyn::viz::write_html(&path, eom, &drawn.scene, &traj, p, &at, &page)?;
    Ok(path)
}

/// Inverse dynamics and the mass matrix compiled as outputs and timed like x'.
fn robotics_line(
    name: &str,
    eom: &symdyn::dynamics::Eom,
    states: &[(Vec<f64>, Vec<f64>)],
    p: &symdyn::numeric::Parameters,
) -> Result<String, Box<dyn std::error::Error>> {
    use symdyn::numeric::Outputs;
    let n = eom.speeds().len();
    let id = Outputs::inverse_dynamics(eom)?;
    let mm = Outputs::mass_matrix(eom)?;
    let form = format!("{:?}", id.form()).to_lowercase();
    let mut times = Vec::new();
    for out in [&id, &mm] {
        let mut ws = out.workspace();
        let mut y = vec![0.0; out.len()];
        let na = out.n_accelerations();
        let accel: Vec<f64> = (0..na).map(|k| ((k as f64) * 0.37).sin()).collect();
        let zeros = vec![0.0; out.layout().n_inputs()];
        #[cfg(feature = "jit")]
        let ns = {
            let jit = out.clone().with_jit()?;
            median_ns(|k| {
                let (x, _) = &states[k];
                jit.eval(&mut ws, 0.0, black_box(x), &zeros, p, &accel, &mut y).expect("evaluates");
                black_box(&y);
            })
        };
        #[cfg(not(feature = "jit"))]
        let ns = median_ns(|k| {
            let (x, _) = &states[k];
            out.eval(&mut ws, 0.0, black_box(x), &zeros, p, &accel, &mut y).expect("evaluates");
            black_box(&y);
        });
        times.push((out.tape().operation_count(), ns));
    }
    let _ = n;
    Ok(format!(
        "# robotics name={name} form={form} id_ops={} id_ns={:.0} mass_matrix_ops={} mass_matrix_ns={:.0}",
        times[0].0, times[0].1, times[1].0, times[1].1
    ))
}

/// Writes the emitted Rust into a cargo project in `dir` with a timing loop over `states`, builds it
/// (release, native CPU) and returns the median ns per call it prints.
fn emitted_rust_ns(
    rhs: &StateDerivative,
    dir: &str,
    states: &[(Vec<f64>, Vec<f64>)],
) -> Result<f64, Box<dyn std::error::Error>> {
    let l = rhs.layout();
    let (nx, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
    let code = rhs.emit_rust("rhs")?;
    std::fs::create_dir_all(format!("{dir}/src"))?;
    std::fs::write(
        format!("{dir}/Cargo.toml"),
        "[package]\nname = \"robot_rhs\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n[workspace]\n\n[profile.release]\ncodegen-units = 1\n",
    )?;
    std::fs::write(format!("{dir}/src/rhs.rs"), code)?;
    let list = |v: &[f64]| v.iter().map(|x| format!("{x:e}")).collect::<Vec<_>>().join(", ");
    let xs: Vec<String> = states.iter().map(|(x, _)| format!("[{}]", list(x))).collect();
    let rs: Vec<String> = states.iter().map(|(_, r)| format!("[{}]", list(r))).collect();
    let main = format!(
        "#[allow(dead_code)]\nmod rhs;\nuse std::hint::black_box;\nconst XS: [[f64; {nx}]; {n}] = [{xs}];\nconst RS: [[f64; {nr}]; {n}] = [{rs}];\n\
         fn main() {{\n    let p = [0.0f64; {np}];\n    let mut dx = [0.0f64; {nx}];\n    let mut t = Vec::new();\n\
         for _ in 0..9 {{\n        let t0 = std::time::Instant::now();\n        for i in 0..20000usize {{\n\
         let k = i & 63;\n            black_box(rhs::rhs(0.0, black_box(&XS[k]), &RS[k], &p, &mut dx));\n            black_box(&dx);\n        }}\n\
         t.push(t0.elapsed().as_secs_f64() * 1e9 / 20000.0);\n    }}\n    t.sort_by(f64::total_cmp);\n    println!(\"{{}}\", t[4]);\n}}\n",
        n = states.len(),
        xs = xs.join(", "),
        rs = rs.join(", "),
    );
    std::fs::write(format!("{dir}/src/main.rs"), main)?;
    let t0 = Instant::now();
    let status = std::process::Command::new("cargo")
        .args(["build", "--release", "--quiet", "--manifest-path", &format!("{dir}/Cargo.toml")])
        .env("RUSTFLAGS", "-C target-cpu=native")
        .status()?;
    if !status.success() {
        return Err("the emitted Rust did not build".into());
    }
    eprintln!("# emitted rust build_s={:.1}", t0.elapsed().as_secs_f64());
    let out = std::process::Command::new(format!("{dir}/target/release/robot_rhs")).output()?;
    Ok(String::from_utf8(out.stdout)?.trim().parse()?)
}
