//! Every back-end on constrained models: the fused tape (the dependent speeds' elimination and
//! `Nᵀ M N` unrolled, what emitted code, batches and the JIT run) gives the interpreter's `x'` (LU with
//! pivoting) to 1e-13 at 200 consistent states of the four-bar, the rolling disc and the bicycle, its
//! pivots pass their checks there (so the fast path is the one taken), and the batch and the JIT give
//! the same; where the fixed elimination order fails, the batch falls back to the interpreter.

mod common;

use common::Rng;
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{Parameters, StateDerivative};

struct Case {
    name: &'static str,
    rhs: StateDerivative,
    p: Parameters,
    states: Vec<Vec<f64>>,
}

/// 200 consistent states of each model: independent coordinates and speeds drawn, the rest solved.
fn cases() -> Vec<Case> {
    let mut rng = Rng(0xc0ffee_u64);
    let mut out = Vec::new();

    let fb = models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut states = Vec::new();
    let mut x = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    while states.len() < 200 {
        // Walk along the loop: small crank steps from the last consistent state keep Newton's start close.
        x[0] += rng.range(-0.05, 0.05);
        x[3] = rng.range(-3.0, 3.0);
        if let Ok(y) = rhs.make_consistent(0.0, &x, &p) {
            x = y.clone();
            states.push(y);
        }
    }
    out.push(Case { name: "four_bar", rhs, p, states });

    let disc = models::rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&disc.parameters()).unwrap();
    let nx = rhs.layout().n_states();
    let states = (0..200)
        .map(|_| {
            let g: Vec<f64> = (0..nx)
                .map(|i| match i {
                    3 => rng.range(0.2, 1.2), // lean away from flat on the ground
                    _ => rng.range(-1.5, 1.5),
                })
                .collect();
            rhs.make_consistent(0.0, &g, &p).unwrap()
        })
        .collect();
    out.push(Case { name: "rolling_disc", rhs, p, states });

    let bike = models::bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&bike.benchmark()).unwrap();
    let states = (0..200)
        .map(|_| {
            let mut x = bike.upright(rng.range(0.5, 9.0), &p).unwrap();
            x[3] = rng.range(-0.5, 0.5); // roll
            x[5] = rng.range(-0.6, 0.6); // steer
            x[2] = rng.range(-3.0, 3.0); // yaw
            x[8 + 3] = rng.range(-1.0, 1.0);
            x[8 + 5] = rng.range(-2.0, 2.0);
            rhs.make_consistent(0.0, &x, &p).unwrap()
        })
        .collect();
    out.push(Case { name: "bicycle", rhs, p, states });
    out
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * scale)
}

#[test]
fn the_fused_tape_of_a_constrained_system_gives_the_interpreters_motion() {
    for c in cases() {
        assert!(c.rhs.is_constrained(), "{}", c.name);
        let l = c.rhs.layout();
        let (nx, nr) = (l.n_states(), l.n_inputs());
        let fused = c.rhs.fused_tape();
        let (nm, na) = c.rhs.n_pivots();
        assert_eq!((nm, na), (c.rhs.independent_speeds().len(), c.rhs.dependent_speeds().len()), "{}", c.name);
        assert_eq!(fused.n_outputs(), nx + nm + na);
        let mut fw = fused.workspace::<f64>();
        let mut ws = c.rhs.workspace();
        let mut out = vec![0.0; fused.n_outputs()];
        let mut rng = Rng(17);
        for x in &c.states {
            let r: Vec<f64> = (0..nr).map(|_| rng.range(-2.0, 2.0)).collect();
            let mut input = x.clone();
            input.extend_from_slice(&r);
            input.extend_from_slice(c.p.values());
            input.push(0.0);
            fused.eval(&mut fw, &input, &mut out).unwrap();
            c.rhs.check_pivots(&out[nx..], x).unwrap_or_else(|e| panic!("{}: pivots at {x:?}: {e}", c.name));
            let mut want = vec![0.0; nx];
            c.rhs.eval(&mut ws, 0.0, x, &r, &c.p, &mut want).unwrap();
            assert!(close(&out[..nx], &want, 1e-13), "{}: fused {:?} vs interpreted {want:?}", c.name, &out[..nx]);
        }
    }
}

#[test]
fn a_batch_of_constrained_states_gives_one_call_per_state() {
    for c in cases() {
        let l = c.rhs.layout();
        let (nx, nr) = (l.n_states(), l.n_inputs());
        let m = c.states.len();
        let x: Vec<f64> = c.states.concat();
        let mut rng = Rng(23);
        let r: Vec<f64> = (0..m * nr).map(|_| rng.range(-2.0, 2.0)).collect();
        let t: Vec<f64> = (0..m).map(|_| rng.range(0.0, 1.0)).collect();
        let mut dx = vec![0.0; m * nx];
        c.rhs.eval_batch(&mut c.rhs.batch_workspace(), &t, &x, &r, &c.p, &mut dx).unwrap();
        let mut ws = c.rhs.workspace();
        for k in 0..m {
            let mut want = vec![0.0; nx];
            c.rhs.eval(&mut ws, t[k], &c.states[k], &r[k * nr..(k + 1) * nr], &c.p, &mut want).unwrap();
            assert!(close(&dx[k * nx..(k + 1) * nx], &want, 1e-13), "{} state {k}", c.name);
        }
    }
}

/// Four-bar states where the fixed elimination order meets a zero pivot (the second link at a right
/// angle: the block is regular, but needs its rows swapped) or the block is singular: the fused
/// tape's pivots fail their check, and the batch answers as `eval` does (the interpreter's pivoted
/// answer, or the error naming the state).
#[test]
fn where_the_fused_elimination_cannot_be_used_the_batch_answers_as_eval() {
    let fb = models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let good = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    // Any state at all (not consistent): what `eval` says is what the batch says.
    let mut rng = Rng(99);
    let nx = rhs.layout().n_states();
    let h = std::f64::consts::FRAC_PI_2;
    let needs_pivoting = [vec![0.0, h, 0.0, 1.0, 0.5, -0.5], vec![0.0, 3.0 * h, 2.0 * h, 1.0, 0.5, -0.5]];
    let mut states = vec![good];
    states.extend(needs_pivoting.iter().cloned());
    for _ in 0..300 {
        states.push((0..nx).map(|_| rng.range(-4.0, 4.0)).collect());
    }
    let fused = rhs.fused_tape();
    let mut fw = fused.workspace::<f64>();
    let mut out = vec![0.0; fused.n_outputs()];
    let mut fallbacks = 0;
    let mut ws = rhs.workspace();
    let mut bw = rhs.batch_workspace();
    for x in &states {
        let mut input = x.clone();
        input.extend_from_slice(p.values());
        input.push(0.0);
        fused.eval(&mut fw, &input, &mut out).unwrap();
        if rhs.check_pivots(&out[nx..], x).is_err() {
            fallbacks += 1;
        }
        let mut one = vec![0.0; nx];
        let mut batch = vec![0.0; nx];
        let a = rhs.eval(&mut ws, 0.0, x, &[], &p, &mut one);
        let b = rhs.eval_batch(&mut bw, &[0.0], x, &[], &p, &mut batch);
        match (a, b) {
            (Ok(()), Ok(())) => assert!(close(&batch, &one, 1e-9), "{x:?}: {batch:?} vs {one:?}"),
            (Err(e), Err(symdyn::Error::InBatch { index: 0, source })) => assert_eq!(e, *source),
            (a, b) => panic!("{x:?}: eval {a:?}, batch {b:?}"),
        }
    }
    // The check is exercised, and where pivoting helps the answer is the interpreter's.
    assert!(fallbacks >= needs_pivoting.len());
    for x in &needs_pivoting {
        let mut batch = vec![0.0; nx];
        rhs.eval_batch(&mut bw, &[0.0], x, &[], &p, &mut batch).unwrap();
        assert!(batch.iter().all(|v| v.is_finite()));
    }
}

#[cfg(feature = "jit")]
#[test]
fn the_jit_of_a_constrained_system_takes_the_fused_path_and_agrees() {
    for c in cases() {
        let jit = c.rhs.clone().with_jit().unwrap();
        let (mut wj, mut wi) = (jit.workspace(), c.rhs.workspace());
        let nx = c.rhs.layout().n_states();
        let r = vec![0.3; c.rhs.layout().n_inputs()];
        for x in &c.states {
            let (mut a, mut b) = (vec![0.0; nx], vec![0.0; nx]);
            jit.eval(&mut wj, 0.0, x, &r, &c.p, &mut a).unwrap();
            c.rhs.eval(&mut wi, 0.0, x, &r, &c.p, &mut b).unwrap();
            assert!(close(&a, &b, 1e-13), "{}: {a:?} vs {b:?}", c.name);
        }
    }
}
