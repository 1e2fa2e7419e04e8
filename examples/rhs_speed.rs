//! Speed of the compiled state derivative `x' = [q'; u']` (the solve of `M u' = f` included) for the
//! cart-pole and the n-link pendulum on a cart, per back-end: the tape interpreter, the emitted Rust of
//! `examples/generated/` (compiled into this example by rustc) and, with `--features jit`, the
//! Cranelift JIT. One line per model and back-end:
//!
//! `rhs_speed model=<cart_pole|n_pendulum_cart> n=<links> backend=<tape|rust|jit> ops=<operations> ns_per_call=<median>`
//!
//! `ops` counts the tape's instructions: for `tape`, `M`, `f` and `q'` (the loop solve is not a tape);
//! for `rust` and `jit`, the fused program with the unrolled `L D Lᵀ` solve. The median is over 11
//! batches at one fixed random state with the models' default parameters. The Whipple bicycle
//! (`model=bicycle n=1`, a constrained system: `ops` for `tape` includes the constraints' `A` and `a`,
//! for `rust` and `jit` the dependent speeds' elimination) is timed at a consistent state.
//!
//! Then many states per call, per state:
//!
//! `rhs_batch model=<n_pendulum_cart|bicycle> n=<links> backend=<tape|rust|jit> lanes=<m> ns_per_state=<median>`
//!
//! `tape` is `StateDerivative::eval_batch`, `rust` the emitted batched code
//! (`examples/generated/*_batch.rs`, 4 states side by side), `jit` the JIT's `eval` once per state.
//!
//! `cargo run --release --example rhs_speed [--features jit,rayon]` (with `rayon`, a comment line gives
//! the interpreter's batch of 1,024 states across every core, wall time per state)

use std::hint::black_box;
use std::time::Instant;
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{Parameters, StateDerivative};

#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/bicycle.rs"]
mod bicycle_rs;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/bicycle_batch.rs"]
mod bicycle_batch_rs;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/cart_pole.rs"]
mod cart_pole_rs;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/n_pendulum_cart_10_batch.rs"]
mod npc10_batch_rs;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/n_pendulum_cart_1.rs"]
mod npc1;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/n_pendulum_cart_10.rs"]
mod npc10;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/n_pendulum_cart_20.rs"]
mod npc20;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/n_pendulum_cart_3.rs"]
mod npc3;
#[allow(dead_code)] // the layout constants are checked in tests/numeric_emitted.rs
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "generated/n_pendulum_cart_5.rs"]
mod npc5;

const BATCHES: usize = 11;

/// Median ns per call of `f` over [`BATCHES`] batches sized to about 20 ms each.
/// The signature of an emitted state derivative.
type Emitted<const NX: usize, const NR: usize, const NP: usize> =
    fn(f64, &[f64; NX], &[f64; NR], &[f64; NP], &mut [f64; NX]) -> f64;

fn median_ns(mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    let mut calls = 0usize;
    while t.elapsed().as_secs_f64() < 0.02 {
        f();
        calls += 1;
    }
    let per_batch = calls.max(10);
    let mut times: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / per_batch as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[BATCHES / 2]
}

/// A fixed pseudo-random state: coordinates in [-1, 1] rad/m, speeds in [-1, 1].
fn state(ns: usize) -> Vec<f64> {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    (0..ns)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        })
        .collect()
}

struct Case {
    model: &'static str,
    n: usize,
    rhs: StateDerivative,
    p: Parameters,
}

fn cases() -> Vec<Case> {
    let cp = models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).expect("derives")).expect("compiles");
    let p = rhs.layout().parameters_from(&cp.parameters()).expect("binds");
    let mut v = vec![Case { model: "cart_pole", n: 1, rhs, p }];
    for n in [1, 3, 5, 10, 20] {
        let m = models::n_pendulum_cart(n);
        let rhs = StateDerivative::new(&kane(&m.model).expect("derives")).expect("compiles");
        let p = rhs.layout().parameters_from(&m.parameters()).expect("binds");
        v.push(Case { model: "n_pendulum_cart", n, rhs, p });
    }
    v
}

fn line(c: &Case, backend: &str, ops: usize, ns: f64) {
    println!("rhs_speed model={} n={} backend={backend} ops={ops} ns_per_call={ns:.1}", c.model, c.n);
}

/// Times an emitted function at the case's state; checks it against the tape first.
fn time_rust<const NX: usize, const NR: usize, const NP: usize>(c: &Case, f: Emitted<NX, NR, NP>) {
    let x: [f64; NX] = state(NX).try_into().expect("length");
    let r = [0.0; NR];
    let p: [f64; NP] = c.p.values().try_into().expect("length");
    let mut want = [0.0; NX];
    c.rhs.eval(&mut c.rhs.workspace(), 0.0, &x, &r, &c.p, &mut want).expect("evaluates");
    let mut dx = [0.0; NX];
    assert!(f(0.0, &x, &r, &p, &mut dx).is_finite());
    assert!(dx.iter().zip(&want).all(|(a, b)| (a - b).abs() <= 1e-10 * (1.0 + b.abs())), "emitted code disagrees");
    let ns = median_ns(|| {
        let cond = f(0.0, black_box(&x), black_box(&r), black_box(&p), &mut dx);
        assert!(cond.is_finite());
        black_box(&dx);
    });
    line(c, "rust", c.rhs.fused_tape().operation_count(), ns);
}

fn main() -> Result<(), symdyn::Error> {
    for c in cases() {
        let ns = c.rhs.layout().n_states();
        let x = state(ns);
        let r = vec![0.0; c.rhs.layout().n_inputs()];
        let mut dx = vec![0.0; ns];
        let mut ws = c.rhs.workspace();
        let tape_ns = median_ns(|| {
            c.rhs.eval(&mut ws, 0.0, black_box(&x), black_box(&r), &c.p, &mut dx).expect("evaluates");
            black_box(&dx);
        });
        line(&c, "tape", c.rhs.tape().operation_count(), tape_ns);
        match (c.model, c.n) {
            ("cart_pole", _) => time_rust(&c, cart_pole_rs::rhs),
            (_, 1) => time_rust(&c, npc1::rhs),
            (_, 3) => time_rust(&c, npc3::rhs),
            (_, 5) => time_rust(&c, npc5::rhs),
            (_, 10) => time_rust(&c, npc10::rhs),
            (_, 20) => time_rust(&c, npc20::rhs),
            _ => unreachable!("the cases above"),
        }
        #[cfg(feature = "jit")]
        {
            let t = Instant::now();
            let jit = c.rhs.clone().with_jit()?;
            let compile_ms = t.elapsed().as_secs_f64() * 1e3;
            // Like the emitted function: [x; r; p; t] in, [x'; pivots] out, the pivot ratio checked.
            let f = jit.jit_function().expect("compiled");
            let mut input: Vec<f64> = x.iter().chain(&r).chain(c.p.values()).copied().collect();
            input.push(0.0);
            let mut out = vec![0.0; f.n_outputs()];
            let n = c.rhs.dof();
            let ns_jit = median_ns(|| {
                let xin = black_box(&x);
                input[..ns].copy_from_slice(xin);
                f.call(&input, &mut out).expect("lengths");
                let (lo, hi) = out[ns..ns + n].iter().fold((f64::INFINITY, 0.0f64), |(l, h), d| (l.min(*d), h.max(*d)));
                assert!(lo > 0.0 && (hi / lo).is_finite());
                black_box(&out);
            });
            line(&c, "jit", c.rhs.fused_tape().operation_count(), ns_jit);
            // The safe wrapper: layout, finiteness and parameter checks, and the LU fallback.
            let mut wj = jit.workspace();
            let ns_safe = median_ns(|| {
                jit.eval(&mut wj, 0.0, black_box(&x), black_box(&r), &c.p, &mut dx).expect("evaluates");
                black_box(&dx);
            });
            println!(
                "# jit compile of {} n={}: {compile_ms:.1} ms; StateDerivative::eval with the JIT {ns_safe:.1} ns",
                c.model, c.n
            );
        }
    }
    #[cfg(not(feature = "jit"))]
    println!("# backend=jit: run with --features jit");
    bicycle_runs()?;
    batch_runs();
    rk4_runs()
}

/// An emitted batched function: `(t, x, r, p, dx, cond)` over many states.
type EmittedBatch<const NP: usize> = fn(&[f64], &[f64], &[f64], &[f64; NP], &mut [f64], &mut [f64]);

/// Batches on the ten-link chain and the bicycle: time per state for 1, 4, 64 and 1,024 states, by the
/// interpreter (`eval_batch`), the emitted batched Rust and (feature `jit`) the JIT called per state.
fn batch_runs() {
    let m = models::n_pendulum_cart(10);
    let rhs = StateDerivative::new(&kane(&m.model).expect("derives")).expect("compiles");
    let p = rhs.layout().parameters_from(&m.parameters()).expect("binds");
    let states = |lanes: usize| -> Vec<f64> {
        let nx = rhs.layout().n_states();
        (0..lanes).flat_map(|k| state(nx).into_iter().map(move |v| v * (1.0 - 0.3 * (k % 7) as f64 / 7.0))).collect()
    };
    batch_lines("n_pendulum_cart", 10, &rhs, &p, &states, npc10_batch_rs::rhs_batch);
    let bike = models::bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).expect("derives")).expect("compiles");
    let p = rhs.layout().parameters_from(&bike.benchmark()).expect("binds");
    let consistent: Vec<Vec<f64>> = (0..16).map(|k| bicycle_state(&bike, &rhs, &p, k)).collect();
    let states = |lanes: usize| -> Vec<f64> { (0..lanes).flat_map(|k| consistent[k % 16].clone()).collect() };
    batch_lines("bicycle", 1, &rhs, &p, &states, bicycle_batch_rs::rhs_batch);
}

/// A consistent bicycle state: upright running at 3-7 m/s with some roll, steer and their rates.
fn bicycle_state(bike: &models::Bicycle, rhs: &StateDerivative, p: &Parameters, k: usize) -> Vec<f64> {
    let s = k as f64 / 16.0;
    let mut x = bike.upright(3.0 + 4.0 * s, p).expect("r_R");
    x[3] = 0.2 * (7.0 * s).sin();
    x[5] = -0.3 * (3.0 * s).cos();
    x[8 + 3] = 0.5 - s;
    x[8 + 5] = 0.4 * s;
    rhs.make_consistent(0.0, &x, p).expect("consistent")
}

fn batch_lines<const NP: usize>(
    model: &str,
    n: usize,
    rhs: &StateDerivative,
    p: &Parameters,
    states: &dyn Fn(usize) -> Vec<f64>,
    emitted: EmittedBatch<NP>,
) {
    let (nx, nr) = (rhs.layout().n_states(), rhs.layout().n_inputs());
    let mut ws = rhs.batch_workspace();
    let pv: [f64; NP] = p.values().try_into().expect("length");
    #[cfg(feature = "jit")]
    let jit = rhs.clone().with_jit().expect("compiles");
    #[cfg(feature = "jit")]
    let mut wj = jit.workspace();
    for lanes in [1usize, 4, 64, 1024] {
        let x = states(lanes);
        let t = vec![0.0; lanes];
        let r = vec![0.0; lanes * nr];
        let mut dx = vec![0.0; lanes * nx];
        let mut want = vec![0.0; lanes * nx];
        let mut cond = vec![0.0; lanes];
        let line = |backend: &str, ns: f64| {
            println!(
                "rhs_batch model={model} n={n} backend={backend} lanes={lanes} ns_per_state={:.1}",
                ns / lanes as f64
            )
        };
        let ns = median_ns(|| {
            rhs.eval_batch(&mut ws, &t, black_box(&x), &r, p, &mut want).expect("evaluates");
            black_box(&want);
        });
        line("tape", ns);
        emitted(&t, &x, &r, &pv, &mut dx, &mut cond);
        assert!(cond.iter().all(|c| c.is_finite()), "the emitted batch's fixed elimination holds");
        assert!(dx.iter().zip(&want).all(|(a, b)| (a - b).abs() <= 1e-10 * (1.0 + b.abs())), "emitted batch disagrees");
        let ns = median_ns(|| {
            emitted(&t, black_box(&x), &r, &pv, &mut dx, &mut cond);
            black_box(&dx);
        });
        line("rust", ns);
        #[cfg(feature = "rayon")]
        if lanes == 1024 {
            // Across cores: one workspace per thread of rayon's pool (a comment line, not per core).
            let threads = rayon::current_num_threads();
            let mut pool: Vec<_> = (0..threads).map(|_| rhs.batch_workspace()).collect();
            let ns = median_ns(|| {
                rhs.eval_batch_parallel(&mut pool, &t, black_box(&x), &r, p, &mut want).expect("evaluates");
                black_box(&want);
            });
            println!(
                "# rhs_batch model={model} n={n} backend=tape threads={threads} lanes={lanes} ns_per_state={:.1} (wall)",
                ns / lanes as f64
            );
        }
        #[cfg(feature = "jit")]
        {
            let ns = median_ns(|| {
                for k in 0..lanes {
                    let (xs, d) = (&x[k * nx..(k + 1) * nx], &mut dx[k * nx..(k + 1) * nx]);
                    jit.eval(&mut wj, 0.0, black_box(xs), &r[k * nr..(k + 1) * nr], p, d).expect("evaluates");
                }
                black_box(&dx);
            });
            line("jit", ns);
        }
    }
}

/// The bicycle's state derivative per back-end, at a consistent state: `rhs_speed model=bicycle` lines.
fn bicycle_runs() -> Result<(), symdyn::Error> {
    let bike = models::bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model)?)?;
    let p = rhs.layout().parameters_from(&bike.benchmark())?;
    let x = bicycle_state(&bike, &rhs, &p, 5);
    let r = [0.0; 2];
    let mut dx = vec![0.0; 16];
    let mut ws = rhs.workspace();
    let line = |backend: &str, ops: usize, ns: f64| {
        println!("rhs_speed model=bicycle n=1 backend={backend} ops={ops} ns_per_call={ns:.1}")
    };
    let ns = median_ns(|| {
        rhs.eval(&mut ws, 0.0, black_box(&x), black_box(&r), &p, &mut dx).expect("evaluates");
        black_box(&dx);
    });
    line("tape", rhs.tape().operation_count(), ns);
    let xa: [f64; 16] = x.clone().try_into().expect("16 states");
    let pv: [f64; 26] = p.values().try_into().expect("26 parameters");
    let mut da = [0.0; 16];
    assert!(bicycle_rs::rhs(0.0, &xa, &r, &pv, &mut da).is_finite());
    assert!(da.iter().zip(&dx).all(|(a, b)| (a - b).abs() <= 1e-10 * (1.0 + b.abs())), "emitted code disagrees");
    let ns = median_ns(|| {
        let cond = bicycle_rs::rhs(0.0, black_box(&xa), black_box(&r), black_box(&pv), &mut da);
        assert!(cond.is_finite());
        black_box(&da);
    });
    line("rust", rhs.fused_tape().operation_count(), ns);
    #[cfg(feature = "jit")]
    {
        let jit = rhs.clone().with_jit()?;
        let mut wj = jit.workspace();
        let ns = median_ns(|| {
            jit.eval(&mut wj, 0.0, black_box(&x), black_box(&r), &p, &mut dx).expect("evaluates");
            black_box(&dx);
        });
        line("jit", rhs.fused_tape().operation_count(), ns);
    }
    Ok(())
}

/// The chapter's 10 s RK4 run of the cart-pole at h = 1 ms (40,000 state-derivative calls), recording
/// every step, per back-end: median wall time of 11 runs.
fn rk4_runs() -> Result<(), symdyn::Error> {
    use symdyn::integrate::{ExplicitRk, FixedSteps, FnSystem, OdeSystem, Output};
    let cp = models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    let p = rhs.layout().parameters_from(&cp.parameters())?;
    let rk4 = ExplicitRk::rk4();
    let x0 = [0.0, 0.1, 0.0, 0.0];
    fn run<S: OdeSystem>(rk4: &ExplicitRk, sys: &mut S, x0: &[f64]) -> f64 {
        let mut times: Vec<f64> = (0..11)
            .map(|_| {
                let t = Instant::now();
                let traj = rk4
                    .integrate(sys, 0.0, x0, FixedSteps::new(1e-3, 10_000), &Output::every(1), &mut [])
                    .expect("runs");
                let ms = t.elapsed().as_secs_f64() * 1e3;
                black_box(traj.last());
                ms
            })
            .collect();
        times.sort_by(f64::total_cmp);
        times[5]
    }
    let line = |b: &str, ms: f64| println!("rk4_run model=cart_pole backend={b} steps=10000 ms={ms:.3}");
    line("tape", run(&rk4, &mut symdyn::numeric::MechanicalSystem::new(&rhs, &p), &x0));
    let pv: [f64; 5] = p.values().try_into().expect("five parameters");
    let mut emitted = FnSystem::new(4, |t, x: &[f64], dx: &mut [f64]| {
        let (x, dx): (&[f64; 4], &mut [f64; 4]) = (x.try_into().expect("4"), dx.try_into().expect("4"));
        if cart_pole_rs::rhs(t, x, &[0.0], &pv, dx).is_finite() {
            Ok(())
        } else {
            Err(symdyn::Error::SingularMassMatrix { state: format!("{x:?}") })
        }
    });
    line("rust", run(&rk4, &mut emitted, &x0));
    #[cfg(feature = "jit")]
    {
        let jit = rhs.clone().with_jit()?;
        let f = jit.jit_function().expect("compiled");
        let mut input = [0.0; 11];
        input[5..10].copy_from_slice(&pv);
        let mut out = [0.0; 6];
        let mut compiled = FnSystem::new(4, |t, x: &[f64], dx: &mut [f64]| {
            input[..4].copy_from_slice(x);
            input[10] = t;
            f.call(&input, &mut out)?;
            if out[4] > 0.0 && out[5] > 0.0 {
                dx.copy_from_slice(&out[..4]);
                Ok(())
            } else {
                Err(symdyn::Error::SingularMassMatrix { state: format!("{x:?}") })
            }
        });
        line("jit", run(&rk4, &mut compiled, &x0));
    }
    Ok(())
}
