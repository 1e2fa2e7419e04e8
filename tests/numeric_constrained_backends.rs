//! Every back-end on constrained models: the fused tape (the dependent speeds' elimination by
//! Householder QR and `Nᵀ M N` unrolled, what emitted code, batches and the JIT run) gives the
//! interpreter's `x'` (the same QR as loops, `L D Lᵀ` of `Nᵀ M N`, LU where that fails
//! pivoting) to 1e-13 at 200 consistent states of the four-bar, the rolling disc and the bicycle, its
//! pivots pass their checks there (so the fast path is the one taken), and the batch and the JIT give
//! the same; states an unpivoted LU could not take pass too, and singular ones are refused alike.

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
    let states = (0..200).map(|_| common::bicycle_state(&bike, &rhs, &p, &mut rng)).collect();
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

/// States where an elimination without pivoting in a fixed order would meet a zero pivot: the
/// four-bar's second link at a right angle, the bicycle heading along either ground axis (half the
/// contact constraints' dependent entries vanish there). The QR of the fused tape needs no pivoting:
/// its check passes and its `x'` is the interpreter's.
#[test]
fn states_that_would_need_pivoting_take_the_fused_path() {
    let h = std::f64::consts::FRAC_PI_2;
    let fb = models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let four_bar_states = vec![vec![0.0, h, 0.0, 1.0, 0.5, -0.5], vec![0.0, 3.0 * h, 2.0 * h, 1.0, 0.5, -0.5]];
    let bike = models::bicycle();
    let brhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let bp = brhs.layout().parameters_from(&bike.benchmark()).unwrap();
    let bike_states: Vec<Vec<f64>> = [0.0, h, 2.0 * h, -h]
        .iter()
        .map(|&yaw| {
            let mut x = bike.upright(4.0, &bp).unwrap();
            x[2] = yaw;
            x[3] = 0.1;
            x[8 + 5] = 0.3;
            brhs.make_consistent(0.0, &x, &bp).unwrap()
        })
        .collect();
    for (rhs, p, states) in [(&rhs, &p, four_bar_states), (&brhs, &bp, bike_states)] {
        let (nx, nr) = (rhs.layout().n_states(), rhs.layout().n_inputs());
        let fused = rhs.fused_tape();
        let mut fw = fused.workspace::<f64>();
        let mut out = vec![0.0; fused.n_outputs()];
        for x in &states {
            let mut input = x.clone();
            input.extend(std::iter::repeat_n(0.0, nr));
            input.extend_from_slice(p.values());
            input.push(0.0);
            fused.eval(&mut fw, &input, &mut out).unwrap();
            rhs.check_pivots(&out[nx..], x).unwrap();
            let mut want = vec![0.0; nx];
            rhs.eval(&mut rhs.workspace(), 0.0, x, &vec![0.0; nr], p, &mut want).unwrap();
            assert!(close(&out[..nx], &want, 1e-13), "{x:?}");
        }
    }
}

/// At arbitrary four-bar states (not on the loop; some with the dependent block singular) the fused
/// check refuses exactly where `eval` does, and the batch answers as `eval`: the same numbers, or the
/// same error naming the state.
#[test]
fn the_batch_refuses_what_eval_refuses() {
    let fb = models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let mut rng = Rng(99);
    let nx = rhs.layout().n_states();
    let mut states: Vec<Vec<f64>> = (0..300).map(|_| (0..nx).map(|_| rng.range(-4.0, 4.0)).collect()).collect();
    // Coupler and rocker in line: q2 = q3 makes the dependent block singular.
    states.push(vec![0.3, 0.8, 0.8, 1.0, 0.0, 0.0]);
    let fused = rhs.fused_tape();
    let mut fw = fused.workspace::<f64>();
    let mut out = vec![0.0; fused.n_outputs()];
    let (mut ws, mut bw) = (rhs.workspace(), rhs.batch_workspace());
    let mut refused = 0;
    for x in &states {
        let mut input = x.clone();
        input.extend_from_slice(p.values());
        input.push(0.0);
        fused.eval(&mut fw, &input, &mut out).unwrap();
        let fused_ok = rhs.check_pivots(&out[nx..], x).is_ok();
        let (mut one, mut batch) = (vec![0.0; nx], vec![0.0; nx]);
        let a = rhs.eval(&mut ws, 0.0, x, &[], &p, &mut one);
        let b = rhs.eval_batch(&mut bw, &[0.0], x, &[], &p, &mut batch);
        match (a, b) {
            (Ok(()), Ok(())) => {
                assert!(fused_ok, "{x:?}");
                assert!(close(&batch, &one, 1e-13), "{x:?}: {batch:?} vs {one:?}");
            }
            (Err(e), Err(symdyn::Error::InBatch { index: 0, source })) => {
                assert_eq!(e, *source);
                refused += 1;
            }
            (a, b) => panic!("{x:?}: eval {a:?}, batch {b:?}"),
        }
    }
    assert!(refused >= 1, "the singular state is refused");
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
