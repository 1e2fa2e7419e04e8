//! Parameter sensitivities (`Linearizer::parameter_sensitivity`): `dx'/dp` by dual numbers against
//! central differences of `eval` in each parameter, at random states, inputs and parameter sets of the
//! cart-pole and the 3-link chain; the Jacobians of `A` and `B` in the parameters
//! (`Linearizer::linearization_sensitivity`, hyper-dual numbers) against central differences of
//! `linearize` for those and the four-bar (constrained); and the checks `linearize` makes.

mod common;

use common::Rng;
use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{Linearizer, StateDerivative};

fn check(rhs: &StateDerivative, seed: u64) {
    let l = rhs.layout();
    let (nx, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
    let mut rng = Rng(seed);
    let mut lin = Linearizer::new(rhs);
    let mut ws = rhs.workspace();
    for _ in 0..50 {
        let x: Vec<f64> = (0..nx).map(|_| rng.range(-1.5, 1.5)).collect();
        let r: Vec<f64> = (0..nr).map(|_| rng.range(-3.0, 3.0)).collect();
        let values: Vec<f64> = (0..np).map(|_| rng.range(0.5, 2.0)).collect();
        let bind =
            |v: &[f64]| l.parameter_symbols().iter().zip(v).fold(l.bind(), |b, (s, x)| b.set(s, *x)).finish().unwrap();
        let s = lin.parameter_sensitivity(0.3, &x, &r, &bind(&values)).unwrap();
        for j in 0..np {
            let h = 1e-6 * values[j];
            let (mut up, mut down) = (values.clone(), values.clone());
            up[j] += h;
            down[j] -= h;
            let (mut fu, mut fd) = (vec![0.0; nx], vec![0.0; nx]);
            rhs.eval(&mut ws, 0.3, &x, &r, &bind(&up), &mut fu).unwrap();
            rhs.eval(&mut ws, 0.3, &x, &r, &bind(&down), &mut fd).unwrap();
            for i in 0..nx {
                let fdiff = (fu[i] - fd[i]) / (2.0 * h);
                assert!(
                    (s[(i, j)] - fdiff).abs() <= 1e-5 * (1.0 + fdiff.abs()),
                    "d x'[{i}] / d {}: dual {} vs central difference {fdiff}",
                    l.parameter_names()[j],
                    s[(i, j)]
                );
            }
        }
    }
}

#[test]
fn sensitivities_match_central_differences() {
    check(&StateDerivative::new(&kane(&models::cart_pole().model).unwrap()).unwrap(), 1);
    check(&StateDerivative::new(&kane(&models::n_pendulum_cart(3).model).unwrap()).unwrap(), 2);
}

#[test]
fn sensitivities_refuse_what_linearize_refuses() {
    let cp = models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut lin = Linearizer::new(&rhs);
    assert!(matches!(lin.parameter_sensitivity(0.0, &[0.0; 3], &[0.0], &p), Err(Error::LengthMismatch { .. })));
    assert!(matches!(
        lin.parameter_sensitivity(0.0, &[0.0, f64::NAN, 0.0, 0.0], &[0.0], &p),
        Err(Error::NonFiniteState { .. })
    ));
    assert!(matches!(lin.parameter_sensitivity(f64::NAN, &[0.0; 4], &[0.0], &p), Err(Error::NonFiniteValue { .. })));
    let mut massless = cp.parameters();
    massless.set(&cp.m_a, 0.0).set(&cp.m_b, 0.0).set(&cp.i_zz, 0.0);
    let p0 = rhs.layout().parameters_from(&massless).unwrap();
    assert!(matches!(lin.parameter_sensitivity(0.0, &[0.0; 4], &[0.0], &p0), Err(Error::SingularMassMatrix { .. })));
}

/// `dA/dp` and `dB/dp` (hyper-dual numbers) against central differences of `Linearizer::linearize` in
/// each parameter, at `count` random points; `x` made by `state` from the generator.
fn check_jacobians(rhs: &StateDerivative, mut state: impl FnMut(&mut Rng) -> Vec<f64>, nominal: &[f64], seed: u64) {
    let l = rhs.layout();
    let (nr, np) = (l.n_inputs(), l.n_parameters());
    let mut rng = Rng(seed);
    let mut lin = Linearizer::new(rhs);
    let bind =
        |v: &[f64]| l.parameter_symbols().iter().zip(v).fold(l.bind(), |b, (s, x)| b.set(s, *x)).finish().unwrap();
    for _ in 0..10 {
        let x = state(&mut rng);
        let r: Vec<f64> = (0..nr).map(|_| rng.range(-3.0, 3.0)).collect();
        let values: Vec<f64> = nominal.iter().map(|v| v * rng.range(0.8, 1.25)).collect();
        let d = lin.linearization_sensitivity(0.3, &x, &r, &bind(&values)).unwrap();
        assert_eq!(d.len(), np);
        for (k, (da, db)) in d.iter().enumerate() {
            let h = 1e-5 * values[k].abs().max(1e-3);
            let (mut up, mut down) = (values.clone(), values.clone());
            up[k] += h;
            down[k] -= h;
            let lu = lin.linearize(0.3, &x, &r, &bind(&up)).unwrap();
            let ld = lin.linearize(0.3, &x, &r, &bind(&down)).unwrap();
            for (name, got, plus, minus) in [("A", da, &lu.a, &ld.a), ("B", db, &lu.b, &ld.b)] {
                assert_eq!(got.shape(), plus.shape());
                let scale = 1.0 + got.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (g, (u, w)) in got.iter().zip(plus.iter().zip(minus.iter())) {
                    let fd = (u - w) / (2.0 * h);
                    assert!(
                        (g - fd).abs() <= 1e-5 * scale,
                        "d{name}/d{}: hyper-dual {g} vs central difference {fd}",
                        l.parameter_names()[k]
                    );
                }
            }
        }
    }
}

#[test]
fn jacobians_of_a_and_b_in_the_parameters_match_central_differences() {
    for (n, seed) in [(0usize, 3u64), (3, 4)] {
        let (rhs, nominal) = if n == 0 {
            let cp = models::cart_pole();
            let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
            let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
            (rhs, p.values().to_vec())
        } else {
            let m = models::n_pendulum_cart(n);
            let rhs = StateDerivative::new(&kane(&m.model).unwrap()).unwrap();
            let p = rhs.layout().parameters_from(&m.parameters()).unwrap();
            (rhs, p.values().to_vec())
        };
        let nx = rhs.layout().n_states();
        check_jacobians(&rhs, |rng| (0..nx).map(|_| rng.range(-1.5, 1.5)).collect(), &nominal, seed);
    }
    // A closed loop: the dependent coordinates move with the parameters through the projection.
    let fb = models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let nominal = rhs.layout().parameters_from(&fb.parameters()).unwrap().values().to_vec();
    let guess = fb.initial_guess();
    check_jacobians(
        &rhs,
        |rng| {
            let mut x = guess.clone();
            x[0] += rng.range(-0.2, 0.2);
            x[3] = rng.range(-2.0, 2.0);
            x
        },
        &nominal,
        5,
    );
}
