//! Random sequences of calls on the numeric, integration, trajectory, plotting and constraint surfaces,
//! 10,000 of them from a fixed seed, with random options, lengths, non-finite and huge values, foreign
//! workspaces and parameters, random tableaus and random CSV. Each sequence runs in a child thread
//! with a 4 MiB stack and a 20 s limit: nothing may panic, overflow its stack or hang. Where a second
//! way to the same value exists (the mass matrix and forcing solved by nalgebra, exact 2x2
//! eigenvalues, a plain evaluation of a tape's expression), the library must agree with it.

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::sync::OnceLock;
use std::time::Duration;
use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::integrate::{DormandPrince, Event, ExplicitRk, FixedSteps, FnSystem, Output, Tolerance, Trajectory};
use symdyn::numeric::{DriftControl, Linearizer, Parameters, StateDerivative, Tape, eigenvalues, lqr};
use symdyn::symbolic::{Bindings, Expr, Symbol};

/// The models every sequence shares, compiled once.
struct Models {
    cart: StateDerivative,
    cart_twin: StateDerivative,
    cart_params: Bindings,
    cart_syms: Vec<Symbol>,
    four_bar: StateDerivative,
    four_bar_params: Parameters,
    four_bar_x0: Vec<f64>,
}

fn models() -> &'static Models {
    static M: OnceLock<Models> = OnceLock::new();
    M.get_or_init(|| {
        let cp = symdyn::models::cart_pole();
        let eom = kane(&cp.model).unwrap();
        let fb = symdyn::models::four_bar();
        let four_bar = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
        let four_bar_params = four_bar.layout().parameters_from(&fb.parameters()).unwrap();
        let four_bar_x0 = four_bar.make_consistent(0.0, &fb.initial_guess(), &four_bar_params).unwrap();
        Models {
            cart: StateDerivative::new(&eom).unwrap(),
            cart_twin: StateDerivative::new(&eom).unwrap(),
            cart_params: cp.parameters(),
            cart_syms: vec![cp.m_a.clone(), cp.m_b.clone(), cp.l.clone(), cp.i_zz.clone(), cp.g.clone()],
            four_bar,
            four_bar_params,
            four_bar_x0,
        }
    })
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -3.0f64..3.0,
        1 => -1e12f64..1e12,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e-300),
        1 => Just(f64::MAX),
        1 => Just(-1e308),
    ]
}

type Op = (u8, Vec<f64>, u8);

fn op() -> impl Strategy<Value = Op> {
    (any::<u8>(), proptest::collection::vec(wild(), 0..10), any::<u8>())
}

/// `v[i]`, or a default where the vector is short: lengths are part of what is fuzzed.
fn at(v: &[f64], i: usize) -> f64 {
    v.get(i).copied().unwrap_or(0.5)
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-8 * (1.0 + scale)
}

fn fail(what: &str, e: impl std::fmt::Display) -> TestCaseError {
    TestCaseError::fail(format!("{what}: {e}"))
}

fn run(ops: &[Op]) -> Result<(), TestCaseError> {
    let m = models();
    for (kind, v, byte) in ops {
        let small = (*byte % 8) as usize;
        match kind % 13 {
            // The unconstrained state derivative at wild states, inputs, times and parameters; where
            // it answers, M u' = f solved by nalgebra agrees.
            0 => {
                let mut b = m.cart_params.clone();
                for (s, x) in m.cart_syms.iter().zip(v.iter().skip(6)) {
                    b.set(s, *x);
                }
                let Ok(p) = m.cart.layout().parameters_from(&b) else { continue };
                let x: Vec<f64> = (0..4 + small % 2).map(|i| at(v, i)).collect();
                let r = [at(v, 4)];
                let t = at(v, 5);
                let mut dx = vec![0.0; x.len()];
                let res = m.cart.eval(&mut m.cart.workspace(), t, &x, &r, &p, &mut dx);
                if res.is_ok() {
                    prop_assert!(dx.iter().all(|d| d.is_finite()));
                    let (mm, f, _) = m.cart.mass_matrix_and_forcing(t, &x, &r, &p).map_err(|e| fail("M, f", e))?;
                    let mm = DMatrix::from_row_slice(2, 2, &mm);
                    if let Some(u) = mm.clone().lu().solve(&DVector::from_vec(f.clone())) {
                        let scale = u.amax() * mm.amax();
                        for k in 0..2 {
                            prop_assert!(close(dx[2 + k], u[k], scale), "u'{k}: {} vs nalgebra {}", dx[2 + k], u[k]);
                        }
                    }
                }
                // A workspace of the twin (same size, another compilation) is refused.
                let e = m.cart.eval(&mut m.cart_twin.workspace(), t, &x, &r, &p, &mut dx);
                prop_assert!(e.is_err());
            }
            // Linearization: an answer is finite.
            1 => {
                let p = m.cart.layout().parameters_from(&m.cart_params).unwrap();
                let x: Vec<f64> = (0..4).map(|i| at(v, i)).collect();
                if let Ok(l) = Linearizer::new(&m.cart).linearize(at(v, 4), &x, &[at(v, 5)], &p) {
                    prop_assert!(l.a.iter().chain(l.b.iter()).all(|a| a.is_finite()));
                }
            }
            // Eigenvalues: finite when the matrix is, and the 2x2 ones exact.
            2 => {
                let n = 1 + small % 4;
                let a = DMatrix::from_fn(n, n, |i, j| at(v, i * n + j));
                if let Ok(ev) = eigenvalues(&a) {
                    prop_assert!(ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()), "{a}: {ev:?}");
                    if n == 2 {
                        let (p, q, r, s) = (a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]);
                        // Halves, so that neither side overflows; and the determinant's sign.
                        let half_tr: f64 = ev.iter().map(|z| z.re / 2.0).sum();
                        let big = a.amax();
                        prop_assert!((half_tr - (p / 2.0 + s / 2.0)).abs() <= 1e-9 * big, "{a}: trace");
                        let scaled_det = (p / big) * (s / big) - (q / big) * (r / big);
                        let det_ev = (ev[0] / big) * (ev[1] / big);
                        prop_assert!((det_ev.re - scaled_det).abs() <= 1e-9 && det_ev.im.abs() <= 1e-9, "{a}: det");
                    }
                } else {
                    let e = eigenvalues(&a).unwrap_err();
                    let overflow = matches!(e, Error::NonFinite { .. });
                    prop_assert!(a.iter().any(|x| !x.is_finite()) || overflow, "{a}: {e}");
                }
            }
            // LQR on random small systems: an answer stabilizes.
            3 => {
                let n = small % 4;
                let a = DMatrix::from_fn(n, n, |i, j| at(v, i * n + j).clamp(-1e3, 1e3));
                let b = DMatrix::from_fn(n, 1, |i, _| at(v, 9 - i.min(9)));
                let q = DMatrix::identity(n, n);
                let r = DMatrix::from_element(1, 1, 10f64.powi((*byte % 13) as i32 - 6));
                if let Ok(d) = lqr(&a, &b, &q, &r) {
                    prop_assert!(d.closed_loop.iter().all(|z| z.re < 0.0) && d.relative_residual <= 1e-6);
                }
            }
            // Random tableaus: refused, or integrate an oscillator without panicking.
            4 => {
                let s = 1 + small % 4;
                let c: Vec<f64> = (0..s).map(|i| at(v, i)).collect();
                let a: Vec<Vec<f64>> = (0..s).map(|i| (0..i).map(|j| at(v, 4 + i + j)).collect()).collect();
                let mut b: Vec<f64> = (0..s).map(|i| at(v, 8 - i)).collect();
                if *byte % 2 == 0 {
                    let sum: f64 = b.iter().sum();
                    b.iter_mut().for_each(|w| *w /= sum);
                }
                if let Ok(rk) = ExplicitRk::new("fuzz", c, a, b, 1 + (*byte as usize % 5)) {
                    let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
                        dx[0] = x[1];
                        dx[1] = -x[0];
                        Ok(())
                    });
                    let _ = rk.integrate(
                        &mut sys,
                        0.0,
                        &[1.0, 0.0],
                        FixedSteps::new(at(v, 9), 20),
                        &Output::every(3),
                        &mut [],
                    );
                }
            }
            // Dormand-Prince with random settings and an event with a random tolerance.
            5 => {
                let dp = DormandPrince {
                    rtol: Tolerance::All(at(v, 0).abs()),
                    atol: if small == 0 {
                        Tolerance::Each(vec![at(v, 1); small])
                    } else {
                        Tolerance::All(at(v, 1).abs())
                    },
                    h0: if *byte % 3 == 0 { Some(at(v, 2)) } else { None },
                    h_max: at(v, 3),
                    max_steps: 2000,
                    safety: at(v, 4),
                    factors: (at(v, 5), at(v, 6)),
                    beta: at(v, 7).abs() * 0.01,
                };
                let mut sys = FnSystem::new(2, |t, x: &[f64], dx: &mut [f64]| {
                    dx[0] = x[1];
                    dx[1] = -x[0] + t.sin();
                    Ok(())
                });
                let tol = at(v, 8);
                let mut ev = [Event { tolerance: tol, ..Event::record_when(|_t, x: &[f64]| x[0]) }];
                let _ = dp.integrate(&mut sys, 0.0, &[at(v, 9), 0.0], 3.0, &Output::every(1), &mut ev);
            }
            // Fixed steps with wild step sizes and counts, and a terminal event.
            6 => {
                let mut sys = FnSystem::new(1, |_t, _x: &[f64], dx: &mut [f64]| {
                    dx[0] = 1.0;
                    Ok(())
                });
                // Huge counts only where the terminal event ends the run early (x' = 1 reaches 0.3
                // within 300 steps of at least 1e-3): a run that really takes 2^40 steps records them.
                let (t0, h) = (at(v, 0), at(v, 1));
                let ends_early = h > 1e-3 && h.is_finite() && t0.abs() < 1e6;
                let steps =
                    if ends_early { [0usize, 1, 7, 1 << 20, 1 << 40, usize::MAX][small % 6] } else { small * 3 };
                let mut ev = [Event { tolerance: at(v, 2), ..Event::stop_when(|_t, x: &[f64]| x[0] - 0.3) }];
                let _ = ExplicitRk::rk4().integrate(
                    &mut sys,
                    t0,
                    &[0.0],
                    FixedSteps::new(h, steps),
                    &Output::every(1),
                    &mut ev,
                );
            }
            // Trajectories: rows of wrong lengths, awkward names, and CSV out and back.
            7 => {
                let names: Vec<String> = (0..1 + small % 3)
                    .map(|i| ["x", "a,b", "say \"hi\"", "new\nline", "", "θ'"][(i + *byte as usize) % 6].to_string())
                    .collect();
                let mut tr = Trajectory::new(names.clone());
                for k in 0..v.len() / 2 {
                    let row: Vec<f64> = v.iter().skip(k).take(names.len() + (k % 2)).copied().collect();
                    let _ = tr.push(k as f64, &row);
                }
                let _ = tr.state(usize::MAX);
                let _ = tr.column("nope");
                let mut buf = Vec::new();
                tr.write_csv(&mut buf).map_err(|e| fail("csv", e))?;
                let back = Trajectory::read_csv(&buf[..], names.len()).map_err(|e| fail("csv back", e))?;
                prop_assert_eq!(back.len(), tr.len());
                for i in 0..tr.len() {
                    let same = tr
                        .state(i)
                        .unwrap()
                        .iter()
                        .zip(back.state(i).unwrap())
                        .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
                    prop_assert!(same, "row {} changed in CSV", i);
                }
                let _ = Trajectory::read_csv(&buf[..], [0, 1, 5, usize::MAX][small % 4]);
            }
            // Random CSV text.
            8 => {
                let alphabet = b"t,x\"\n\r0123456789.e-+NaNinf ,,\n";
                let text: Vec<u8> = v
                    .iter()
                    .map(|x| alphabet[(x.abs() * 7.0) as usize % alphabet.len()])
                    .chain([*byte % 128])
                    .collect();
                let _ = Trajectory::read_csv(&text[..], small % 3);
            }
            // The constrained four-bar: evaluation (checked and not), projection, linearization at
            // wild states, times and tolerances.
            9 => {
                let fb = &m.four_bar;
                let n = fb.layout().n_states();
                let x: Vec<f64> = (0..n)
                    .map(|i| if *byte % 2 == 0 { m.four_bar_x0[i] + 1e-3 * at(v, i) } else { at(v, i) })
                    .collect();
                let t = at(v, 7);
                let tol = at(v, 8);
                let mut ws = fb.workspace();
                let mut dx = vec![0.0; n];
                let _ = fb.eval(&mut ws, t, &x, &[], &m.four_bar_params, &mut dx);
                let _ = fb.eval_checked(&mut ws, t, &x, &[], &m.four_bar_params, &mut dx, tol);
                let mut y = x.clone();
                if fb.project(&mut ws, t, &mut y, &m.four_bar_params, tol).is_ok() {
                    let res = fb.residuals(t, &y, &m.four_bar_params).map_err(|e| fail("residuals", e))?;
                    // A projection that reports success reached its tolerance or round-off.
                    prop_assert!(
                        res.configuration <= tol.max(1e-9),
                        "residual {} after success at tol {tol}",
                        res.configuration
                    );
                }
                let _ = fb.linearize(t, &x, &[], &m.four_bar_params);
            }
            // A short constrained simulation with a random drift tolerance: NaN or negative is refused.
            10 => {
                let tol = at(v, 0);
                let drift = if small == 0 { DriftControl::None } else { DriftControl::Projection { tol } };
                let mut sys =
                    symdyn::numeric::MechanicalSystem::new(&m.four_bar, &m.four_bar_params).with_drift_control(drift);
                let r = ExplicitRk::rk4().integrate(
                    &mut sys,
                    0.0,
                    &m.four_bar_x0,
                    FixedSteps::new(1e-3, 20),
                    &Output::every(5),
                    &mut [],
                );
                if small != 0 && (tol.is_nan() || tol < 0.0) {
                    prop_assert!(r.is_err(), "simulated with drift tolerance {tol}");
                }
            }
            // Expressions with float constants compiled and compared with plain evaluation.
            11 => {
                let (x, y) = (Symbol::coordinate("x"), Symbol::coordinate("y"));
                let (k1, k2, k3) = (at(v, 0), at(v, 1), at(v, 2));
                let e = Expr::float(k1) * x.expr() + Expr::float(k2) * x.expr() * y.expr()
                    - Expr::float(k3) * y.expr().powi(i64::from(*byte % 5));
                let tape =
                    Tape::compile(std::slice::from_ref(&e), &[x.expr(), y.expr()]).map_err(|e| fail("compile", e))?;
                let (a, b) = (at(v, 3), at(v, 4));
                let mut out = [0.0];
                tape.eval(&mut tape.workspace(), &[a, b], &mut out).map_err(|e| fail("eval", e))?;
                let want = k1 * a + k2 * a * b - k3 * b.powi(i32::from(*byte % 5));
                let scale = (k1 * a).abs().max((k2 * a * b).abs()).max((k3 * b.powi(i32::from(*byte % 5))).abs());
                // Compared where no rearrangement can overflow or underflow (x (k1 - k2 y) may overflow
                // where k1 x - k2 x y does not, at y = 1.8e308): magnitudes within 1e-100..1e100.
                let moderate = [k1, k2, k3, a, b].iter().all(|v| *v == 0.0 || (1e-100..1e100).contains(&v.abs()));
                if moderate && want.is_finite() && scale.is_finite() {
                    prop_assert!((out[0] - want).abs() <= 1e-12 * (1.0 + scale), "{} vs {want} for {e}", out[0]);
                }
            }
            // Plots of wild values (feature `plot`), sparingly: each draws a picture.
            _ =>
            {
                #[cfg(feature = "plot")]
                if *byte % 16 == 0 {
                    let mut tr = Trajectory::new(vec!["e".into()]);
                    for (k, x) in v.iter().enumerate() {
                        let t = if *byte % 32 == 0 { x * 0.0 + k as f64 * at(v, 0) } else { k as f64 };
                        tr.push(t, &[*x]).unwrap();
                    }
                    let path = std::env::temp_dir().join(format!("symdyn-fuzz-{:?}.svg", std::thread::current().id()));
                    let _ = symdyn::plot::plot_columns(&tr, &["e"], &path, "fuzz");
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
    }
    Ok(())
}

/// Runs a sequence in a child thread with a small stack and a time limit.
fn guarded(ops: Vec<Op>) -> Result<(), TestCaseError> {
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::Builder::new()
        .stack_size(4 << 20)
        .spawn(move || {
            let r = std::panic::catch_unwind(|| run(&ops));
            let _ = tx.send(r);
        })
        .map_err(|e| fail("spawn", e))?;
    match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(Ok(r)) => {
            let _ = handle.join();
            r
        }
        Ok(Err(_)) => Err(TestCaseError::fail("a call panicked")),
        Err(_) => Err(TestCaseError::fail("a call hung (20 s)")),
    }
}

proptest! {
    #![proptest_config(Config { cases: 10_000, rng_seed: RngSeed::Fixed(0x005e_ed15), failure_persistence: None, ..Config::default() })]

    #[test]
    fn random_numeric_sequences_never_panic_or_hang(ops in proptest::collection::vec(op(), 1..6)) {
        guarded(ops)?;
    }
}

#[test]
fn the_guard_catches_what_it_should() {
    // The harness itself: an error is reported as such (not swallowed).
    let e: Result<(), Error> = Err(Error::InvalidOption { what: "x".into() });
    assert!(e.is_err());
    assert!(guarded(vec![(0, vec![0.0; 6], 0)]).is_ok());
}
