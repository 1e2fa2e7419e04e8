//! Batched evaluation (`StateDerivative::eval_batch`): bit for bit the `x'` of the same program run
//! per state, and that of `eval` to round-off, for batches shorter than, equal to and longer than the lane width; and every per-state
//! check of `eval` still made, its error naming the state's index in the batch.

mod common;

use common::Rng;
use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{LANES, StateDerivative};
use symdyn::symbolic::Bindings;

fn rhs_and_parameters(n: usize) -> (StateDerivative, Bindings) {
    if n == 0 {
        let cp = models::cart_pole();
        (StateDerivative::new(&kane(&cp.model).unwrap()).unwrap(), cp.parameters())
    } else {
        let p = models::n_pendulum_cart(n);
        (StateDerivative::new(&kane(&p.model).unwrap()).unwrap(), p.parameters())
    }
}

#[test]
fn a_batch_gives_what_one_call_per_state_gives() {
    let mut rng = Rng(0x5eed_ba7c);
    for n in [0, 3, 10] {
        let (rhs, bindings) = rhs_and_parameters(n);
        let p = rhs.layout().parameters_from(&bindings).unwrap();
        let (nx, nr) = (rhs.layout().n_states(), rhs.layout().n_inputs());
        let mut ws = rhs.batch_workspace();
        let mut one = rhs.workspace();
        for m in [1, 5, LANES, LANES + 1, 64, 100] {
            let t: Vec<f64> = (0..m).map(|_| rng.range(0.0, 2.0)).collect();
            let x: Vec<f64> = (0..m * nx).map(|_| rng.range(-2.0, 2.0)).collect();
            let r: Vec<f64> = (0..m * nr).map(|_| rng.range(-5.0, 5.0)).collect();
            let mut dx = vec![0.0; m * nx];
            rhs.eval_batch(&mut ws, &t, &x, &r, &p, &mut dx).unwrap();
            // The same program per state (the fused tape, scalar): the very same values; and one call of
            // `eval` per state (the interpreter's own solve of M u' = f): equal to round-off.
            let fused = rhs.fused_tape();
            let mut fws = fused.workspace::<f64>();
            let mut out = vec![0.0; fused.n_outputs()];
            let mut want = vec![0.0; nx];
            for k in 0..m {
                let mut input: Vec<f64> = x[k * nx..(k + 1) * nx].to_vec();
                input.extend_from_slice(&r[k * nr..(k + 1) * nr]);
                input.extend_from_slice(p.values());
                input.push(t[k]);
                fused.eval(&mut fws, &input, &mut out).unwrap();
                assert_eq!(&dx[k * nx..(k + 1) * nx], &out[..nx], "n = {n}, m = {m}, state {k}");
                rhs.eval(&mut one, t[k], &x[k * nx..(k + 1) * nx], &r[k * nr..(k + 1) * nr], &p, &mut want).unwrap();
                let scale = 1.0 + want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                for i in 0..nx {
                    let got = dx[k * nx + i];
                    assert!(
                        (got - want[i]).abs() <= 1e-9 * scale,
                        "n = {n}, m = {m}, state {k}, x'[{i}]: {got} vs {}",
                        want[i]
                    );
                }
            }
        }
    }
}

#[test]
fn every_check_of_eval_holds_per_state() {
    let cp = models::cart_pole();
    let (rhs, bindings) = (StateDerivative::new(&kane(&cp.model).unwrap()).unwrap(), cp.parameters());
    let p = rhs.layout().parameters_from(&bindings).unwrap();
    let mut ws = rhs.batch_workspace();
    let x = vec![0.1; 3 * 4];
    let mut dx = vec![0.0; 3 * 4];
    // Lengths.
    assert!(matches!(
        rhs.eval_batch(&mut ws, &[0.0; 3], &x[..8], &[0.0; 3], &p, &mut dx),
        Err(Error::LengthMismatch { what: "batch states", expected: 12, got: 8 })
    ));
    assert!(matches!(
        rhs.eval_batch(&mut ws, &[0.0; 3], &x, &[0.0; 2], &p, &mut dx),
        Err(Error::LengthMismatch { what: "batch inputs", expected: 3, got: 2 })
    ));
    // A state that is not finite, and an input: named with the state's index.
    let mut bad = x.clone();
    bad[2 * 4 + 1] = f64::NAN;
    match rhs.eval_batch(&mut ws, &[0.0; 3], &bad, &[0.0; 3], &p, &mut dx) {
        Err(Error::InBatch { index: 2, source }) => {
            assert!(matches!(*source, Error::NonFiniteState { ref name, .. } if name == "theta"), "{source}")
        }
        other => panic!("{other:?}"),
    }
    match rhs.eval_batch(&mut ws, &[0.0, f64::INFINITY, 0.0], &x, &[0.0; 3], &p, &mut dx) {
        Err(Error::InBatch { index: 1, source }) => {
            assert!(matches!(*source, Error::NonFiniteValue { what: "t", .. }), "{source}")
        }
        other => panic!("{other:?}"),
    }
    // A singular mass matrix (no mass anywhere).
    let mut massless = bindings.clone();
    massless.set(&cp.m_a, 0.0).set(&cp.m_b, 0.0).set(&cp.i_zz, 0.0);
    let p0 = rhs.layout().parameters_from(&massless).unwrap();
    match rhs.eval_batch(&mut ws, &[0.0; 3], &x, &[0.0; 3], &p0, &mut dx) {
        Err(Error::InBatch { index: 0, source }) => {
            assert!(matches!(*source, Error::SingularMassMatrix { .. }), "{source}")
        }
        other => panic!("{other:?}"),
    }
    // A workspace another state derivative made.
    let (other, _) = rhs_and_parameters(3);
    let mut foreign = other.batch_workspace();
    let e = rhs.eval_batch(&mut foreign, &[0.0; 3], &x, &[0.0; 3], &p, &mut dx).unwrap_err();
    assert_eq!(e, Error::ForeignWorkspace { what: "batch state derivative", maker: "batch_workspace" });
    // It advises the batch workspace, not the scalar one.
    assert!(e.to_string().contains("`batch_workspace()`"), "{e}");
    // An empty batch is nothing to do.
    rhs.eval_batch(&mut ws, &[], &[], &[], &p, &mut []).unwrap();
}

/// Across threads (feature `rayon`): bit for bit what one `eval_batch` gives, for any number of
/// workspaces and batch sizes around the split points; an error names the state's index in the whole
/// batch.
#[cfg(feature = "rayon")]
#[test]
fn a_batch_across_threads_gives_the_single_threaded_batch() {
    let mut rng = Rng(0x7ead5);
    let (rhs, bindings) = rhs_and_parameters(3);
    let p = rhs.layout().parameters_from(&bindings).unwrap();
    let (nx, nr) = (rhs.layout().n_states(), rhs.layout().n_inputs());
    let mut one = rhs.batch_workspace();
    for threads in [1usize, 2, 3, 4] {
        let mut pool: Vec<_> = (0..threads).map(|_| rhs.batch_workspace()).collect();
        for m in [0usize, 1, LANES - 1, 2 * LANES + 1, 100, 1000] {
            let t: Vec<f64> = (0..m).map(|_| rng.range(0.0, 2.0)).collect();
            let x: Vec<f64> = (0..m * nx).map(|_| rng.range(-2.0, 2.0)).collect();
            let r: Vec<f64> = (0..m * nr).map(|_| rng.range(-5.0, 5.0)).collect();
            let (mut a, mut b) = (vec![0.0; m * nx], vec![0.0; m * nx]);
            rhs.eval_batch(&mut one, &t, &x, &r, &p, &mut a).unwrap();
            rhs.eval_batch_parallel(&mut pool, &t, &x, &r, &p, &mut b).unwrap();
            assert!(a.iter().zip(&b).all(|(u, v)| u.to_bits() == v.to_bits()), "threads={threads} m={m}");
            if m == 1000 {
                let mut bad = x.clone();
                bad[777 * nx + 1] = f64::NAN;
                let e = rhs.eval_batch_parallel(&mut pool, &t, &bad, &r, &p, &mut b).unwrap_err();
                assert!(matches!(e, Error::InBatch { index: 777, .. }), "{e}");
            }
        }
    }
    assert!(matches!(
        rhs.eval_batch_parallel(&mut [], &[0.0], &[0.0; 8], &[0.0], &p, &mut [0.0; 8]),
        Err(Error::InvalidOption { .. })
    ));
}
