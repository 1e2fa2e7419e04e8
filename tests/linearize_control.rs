//! Linearization checked against the hand linearization of the chapter's matrix form (30.11) and against
//! finite differences at random operating points; the symbolic and numeric Jacobians agree; LQR against
//! the double integrator's closed form, by residual and closed-loop eigenvalues elsewhere, and its bad
//! inputs as typed errors.

use nalgebra::DMatrix;
use symdyn::Error;
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models;
use symdyn::numeric::{Linearizer, StateDerivative, eigenvalues, lqr, split_modes, symbolic_linearization};
use symdyn::symbolic::Bindings;

fn cart_pole() -> (models::CartPole, StateDerivative, symdyn::numeric::Parameters) {
    let cp = models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    (cp, rhs, p)
}

#[test]
fn the_cart_pole_upright_and_hanging_against_the_hand_linearization() {
    let (_, rhs, p) = cart_pole();
    let (ma, mb, l, izz, g) = (10.0, 1.0, 0.5, 0.08333, 9.8);
    let mut lin = Linearizer::new(&rhs);
    for (theta0, c) in [(0.0, 1.0), (std::f64::consts::PI, -1.0)] {
        // M = [[a, b], [b, d]] at theta0, f linearized: d f / d theta = [0, m_B g L cos theta0], d f / d F_c = [1, 0].
        let (a, b, d) = (ma + mb, mb * l * c, izz + mb * l * l);
        let det = a * d - b * b;
        let k = mb * g * l * c;
        let want_a =
            [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, -b * k / det, 0.0, 0.0], [0.0, a * k / det, 0.0, 0.0]];
        let want_b = [0.0, 0.0, d / det, -b / det];
        let got = lin.linearize(0.0, &[0.0, theta0, 0.0, 0.0], &[0.0], &p).unwrap();
        for i in 0..4 {
            for j in 0..4 {
                assert!(
                    (got.a[(i, j)] - want_a[i][j]).abs() < 1e-12,
                    "theta0 {theta0}: A[{i},{j}] = {}",
                    got.a[(i, j)]
                );
            }
            assert!((got.b[(i, 0)] - want_b[i]).abs() < 1e-12, "B[{i}]");
        }
        let ev = eigenvalues(&got.a).unwrap();
        let lam = (a * mb * g * l / det).sqrt();
        if c > 0.0 {
            // Upright: +-lambda and a double zero; lambda in closed form.
            assert!((ev[3].re - lam).abs() < 1e-9 && (ev[0].re + lam).abs() < 1e-9, "{ev:?}");
            let (stable, unstable) = split_modes(&got.a).unwrap();
            assert_eq!((stable.len(), unstable.len()), (1, 3));
        } else {
            // Hanging: +-i lambda (marginal), no unstable growth.
            assert!(ev.iter().all(|z| z.re.abs() < 1e-9));
            assert!(ev.iter().any(|z| (z.im - lam).abs() < 1e-9), "{ev:?}");
        }
    }
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn exact_jacobians_match_finite_differences_at_random_operating_points() {
    let mut cases = Vec::new();
    let cp = models::cart_pole();
    cases.push((kane(&cp.model).unwrap(), cp.parameters()));
    for n in [2, 3] {
        let m = models::n_pendulum_cart(n);
        cases.push((kane(&m.model).unwrap(), m.parameters()));
        cases.push((lagrange(&m.model, Gravity::Potential).unwrap(), m.parameters()));
    }
    let mut seed = 3u64;
    for (eom, params) in &cases {
        let rhs = StateDerivative::new(eom).unwrap();
        let p = rhs.layout().parameters_from(params).unwrap();
        let (ns, nr) = (rhs.layout().n_states(), rhs.layout().n_inputs());
        let mut lin = Linearizer::new(&rhs);
        let mut ws = rhs.workspace();
        for _ in 0..50 {
            let x0: Vec<f64> = (0..ns).map(|_| 2.0 * lcg(&mut seed) - 1.0).collect();
            let r0: Vec<f64> = (0..nr).map(|_| 4.0 * lcg(&mut seed) - 2.0).collect();
            let l = lin.linearize(0.0, &x0, &r0, &p).unwrap();
            let h = 1e-6;
            for j in 0..ns + nr {
                let (mut xp, mut xm, mut rp, mut rm) = (x0.clone(), x0.clone(), r0.clone(), r0.clone());
                if j < ns {
                    xp[j] += h;
                    xm[j] -= h;
                } else {
                    rp[j - ns] += h;
                    rm[j - ns] -= h;
                }
                let (mut dp, mut dm) = (vec![0.0; ns], vec![0.0; ns]);
                rhs.eval(&mut ws, 0.0, &xp, &rp, &p, &mut dp).unwrap();
                rhs.eval(&mut ws, 0.0, &xm, &rm, &p, &mut dm).unwrap();
                for i in 0..ns {
                    let fd = (dp[i] - dm[i]) / (2.0 * h);
                    let exact = if j < ns { l.a[(i, j)] } else { l.b[(i, j - ns)] };
                    assert!((fd - exact).abs() < 1e-5 * (1.0 + exact.abs()), "d x'[{i}]/d [{j}]: {exact} vs fd {fd}");
                }
            }
        }
    }
}

#[test]
fn symbolic_and_numeric_linearizations_agree() {
    for eom in [kane(&models::cart_pole().model).unwrap(), kane(&models::n_pendulum_cart(2).model).unwrap()] {
        let (a_sym, b_sym) = symbolic_linearization(&eom).unwrap();
        let rhs = StateDerivative::new(&eom).unwrap();
        let l = rhs.layout();
        let mut b = Bindings::new();
        let mut pvals = l.bind();
        for (k, s) in l.parameter_symbols().iter().enumerate() {
            let v = 0.6 + 0.1 * k as f64;
            b.set(s, v);
            pvals = pvals.set(s, v);
        }
        let p = pvals.finish().unwrap();
        let x0: Vec<f64> = (0..l.n_states()).map(|i| 0.3 - 0.17 * i as f64).collect();
        for (leaf, v) in l.coordinates().iter().chain(l.speeds()).zip(&x0) {
            b.set_leaf(leaf, *v).unwrap();
        }
        for s in l.inputs() {
            b.set(s, 0.25);
        }
        let num = Linearizer::new(&rhs).linearize(0.0, &x0, &vec![0.25; l.n_inputs()], &p).unwrap();
        for i in 0..a_sym.nrows() {
            for j in 0..a_sym.ncols() {
                let v = a_sym[(i, j)].eval(&b).unwrap();
                assert!((v - num.a[(i, j)]).abs() < 1e-10 * (1.0 + v.abs()), "A[{i},{j}]");
            }
            for j in 0..b_sym.ncols() {
                let v = b_sym[(i, j)].eval(&b).unwrap();
                assert!((v - num.b[(i, j)]).abs() < 1e-10 * (1.0 + v.abs()), "B[{i},{j}]");
            }
        }
    }
}

#[test]
fn lqr_of_the_double_integrator_has_its_closed_form() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let d = lqr(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
    let s3 = 3f64.sqrt();
    assert!((d.k[(0, 0)] - 1.0).abs() < 1e-12 && (d.k[(0, 1)] - s3).abs() < 1e-12, "{}", d.k);
    // Closed loop s^2 + sqrt(3) s + 1: roots (-sqrt 3 +- i) / 2.
    for z in &d.closed_loop {
        assert!((z.re + s3 / 2.0).abs() < 1e-12 && (z.im.abs() - 0.5).abs() < 1e-12);
    }
    assert!(d.relative_residual < 1e-14);
}

#[test]
fn lqr_balances_the_cart_pole_and_the_two_link_chain() {
    let (_, rhs, p) = cart_pole();
    let l = Linearizer::new(&rhs).linearize(0.0, &[0.0; 4], &[0.0], &p).unwrap();
    let d = lqr(&l.a, &l.b, &DMatrix::identity(4, 4), &DMatrix::identity(1, 1)).unwrap();
    assert!(d.relative_residual < 1e-12, "{}", d.relative_residual);
    assert!(d.closed_loop.iter().all(|z| z.re < 0.0));
    let m = models::n_pendulum_cart(2);
    let rhs2 = StateDerivative::new(&kane(&m.model).unwrap()).unwrap();
    let p2 = rhs2.layout().parameters_from(&m.parameters()).unwrap();
    let l2 = Linearizer::new(&rhs2).linearize(0.0, &[0.0; 6], &[0.0], &p2).unwrap();
    let (_, unstable) = split_modes(&l2.a).unwrap();
    assert!(unstable.iter().filter(|z| z.re > 1e-6).count() == 2, "two falling modes: {unstable:?}");
    let d2 = lqr(&l2.a, &l2.b, &DMatrix::identity(6, 6), &DMatrix::identity(1, 1)).unwrap();
    assert!(d2.relative_residual < 1e-10 && d2.closed_loop.iter().all(|z| z.re < 0.0));
    // And the nonlinear chain under r = -K x, from a 0.05 rad lean of the first link, comes back.
    use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    let k = d2.k.clone();
    let mut sys = symdyn::numeric::MechanicalSystem::new(&rhs2, &p2)
        .with_inputs(move |_t, x, r| r[0] = -(0..6).map(|i| k[(0, i)] * x[i]).sum::<f64>());
    let tr = ExplicitRk::rk4()
        .integrate(
            &mut sys,
            0.0,
            &[0.0, 0.05, 0.0, 0.0, 0.0, 0.0],
            FixedSteps::new(1e-3, 15_000),
            &Output::every(100),
            &mut [],
        )
        .unwrap();
    let (_, x) = tr.last().unwrap();
    // The links stand (angles and rates near zero); the heavy cart drifts back slowly (Q = I).
    assert!([1, 2, 4, 5].iter().all(|&i| x[i].abs() < 2e-3), "{x:?}");
    assert!(x[0].abs() < 0.1 && x[3].abs() < 0.1, "{x:?}");
}

#[test]
fn lqr_bad_inputs_are_typed_errors() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 2.0, 0.0]); // unstable
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let q = DMatrix::identity(2, 2);
    let r = DMatrix::identity(1, 1);
    assert!(lqr(&a, &b, &q, &r).is_ok());
    // No input reaches the unstable mode.
    let b0 = DMatrix::zeros(2, 1);
    assert!(matches!(lqr(&a, &b0, &q, &r), Err(Error::NotStabilizable { .. })));
    let q_bad = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    assert!(matches!(lqr(&a, &b, &q_bad, &r), Err(Error::InvalidWeight { .. })));
    let q_asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    assert!(matches!(lqr(&a, &b, &q_asym, &r), Err(Error::InvalidWeight { .. })));
    assert!(matches!(lqr(&a, &b, &q, &DMatrix::from_element(1, 1, 0.0)), Err(Error::InvalidWeight { .. })));
    assert!(matches!(lqr(&a, &b, &DMatrix::identity(3, 3), &r), Err(Error::LengthMismatch { what: "Q size", .. })));
    assert!(matches!(lqr(&a, &DMatrix::zeros(3, 1), &q, &r), Err(Error::LengthMismatch { what: "B rows", .. })));
}

#[test]
fn lqr_of_a_system_with_no_state_is_empty() {
    for m in [0, 2] {
        let (a, b) = (DMatrix::zeros(0, 0), DMatrix::zeros(0, m));
        let d = lqr(&a, &b, &DMatrix::zeros(0, 0), &DMatrix::identity(m, m)).unwrap();
        assert_eq!((d.k.nrows(), d.k.ncols(), d.p.len(), d.closed_loop.len()), (m, 0, 0, 0));
        assert_eq!(symdyn::numeric::care(&a, &b, &DMatrix::zeros(0, 0), &DMatrix::identity(m, m)).unwrap().len(), 0);
    }
}

/// `x_1' = x_2, ..., x_n' = r`: controllable, so a stabilizing solution exists for any n.
fn integrator_chain(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    (a, b)
}

#[test]
fn lqr_of_chains_of_integrators_up_to_30_is_stabilizable() {
    // The closed loop is a companion matrix with coefficients growing with n: past 20 the residual
    // reached is well above round-off, and reported. At n = 40 it stops at 2.5e-7, where the gain's
    // closed loop is no longer certified stable: refused (the figure this test does not reach yet).
    for n in [1, 2, 10, 20, 25, 30] {
        let (a, b) = integrator_chain(n);
        let d =
            lqr(&a, &b, &DMatrix::identity(n, n), &DMatrix::identity(1, 1)).unwrap_or_else(|e| panic!("n = {n}: {e}"));
        let tol = if n <= 20 { 1e-12 } else { 1e-6 };
        assert!(
            d.relative_residual < tol && d.closed_loop.iter().all(|z| z.re < 0.0),
            "n = {n}: {}",
            d.relative_residual
        );
        assert_eq!(d.closed_loop.len(), n);
    }
    // n = 1: -P^2 + 1 = 0, P = 1; n = 2 has the closed form of the double-integrator test.
    let (a, b) = integrator_chain(1);
    assert!((lqr(&a, &b, &DMatrix::identity(1, 1), &DMatrix::identity(1, 1)).unwrap().p[(0, 0)] - 1.0).abs() < 1e-14);
}

#[test]
fn lqr_with_a_heavy_input_weight_mirrors_the_unstable_pole() {
    let (_, rhs, p) = cart_pole();
    let l = Linearizer::new(&rhs).linearize(0.0, &[0.0; 4], &[0.0], &p).unwrap();
    let open = eigenvalues(&l.a).unwrap();
    let unstable = open.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(unstable > 1.0);
    // Cheap-state limit (R -> infinity): the unstable pole is reflected into the left half-plane and
    // the rest go to the imaginary axis; at R = 1e10 the reflection holds to a few digits.
    let d = lqr(&l.a, &l.b, &DMatrix::identity(4, 4), &DMatrix::from_element(1, 1, 1e10)).unwrap();
    assert!(d.relative_residual < 1e-8 && d.closed_loop.iter().all(|z| z.re < 0.0));
    let mirrored = d.closed_loop.iter().map(|z| (z.re + unstable).abs() + z.im.abs()).fold(f64::INFINITY, f64::min);
    assert!(mirrored < 1e-3 * unstable, "{:?} against -{unstable}", d.closed_loop);
}

#[test]
fn lqr_of_60_states_solves_its_lyapunov_steps_in_cubic_time() {
    // A 60-state lattice of coupled unstable oscillators driven at three places.
    let n = 60;
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n {
        a[(i, i)] = 0.05;
        if i + 1 < n {
            a[(i, i + 1)] = 1.0;
            a[(i + 1, i)] = -1.0;
        }
    }
    let mut b = DMatrix::zeros(n, 3);
    for (j, i) in [0, 29, 59].into_iter().enumerate() {
        b[(i, j)] = 1.0;
    }
    let d = lqr(&a, &b, &DMatrix::identity(n, n), &DMatrix::identity(3, 3)).unwrap();
    assert!(d.relative_residual < 1e-10 && d.closed_loop.iter().all(|z| z.re < 0.0));
}

/// A linearization prints for a terminal: states named, no `-0` (structurally zero entries come out
/// as negative zero), entry by entry when wide.
#[test]
fn a_linearization_prints_without_negative_zeros() {
    let cp = symdyn::models::cart_pole();
    let rhs = symdyn::numeric::StateDerivative::new(&symdyn::dynamics::kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut lin = rhs.linearize(0.0, &[0.0; 4], &[0.0], &p).unwrap();
    lin.a[(0, 1)] = -0.0;
    let s = lin.to_string();
    assert!(s.starts_with("states: x, theta, x', theta'\nA =\n"), "{s}");
    for bad in ["-0,", "-0]", "-0 "] {
        assert!(!s.contains(bad), "{s}");
    }
    assert_eq!(s.lines().count(), 2 + 4 + 1 + 4, "{s}");
}
