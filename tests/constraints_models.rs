//! Constrained models against independent references: the bicycle against the published benchmark
//! (Meijaard et al. 2007), the rolling disc against a second formulation, Lagrange's equations with
//! multipliers, the closed-form critical spin rate and Newton's second law for the contact force, and
//! every constrained linearization against central differences of the constrained state derivative.

use nalgebra::Matrix2;
use symdyn::dynamics::{Gravity, kane, kane_reduced, lagrange};
use symdyn::models::{BenchmarkMatrices, bicycle, four_bar, rolling_disc, rolling_disc_rolling};
use symdyn::numeric::{Parameters, StateDerivative};
use symdyn::symbolic::{Bindings, Evaluator, linear_decompose};

fn published() -> BenchmarkMatrices {
    BenchmarkMatrices {
        m: Matrix2::new(80.81722, 2.31941332208709, 2.31941332208709, 0.29784188199686),
        c1: Matrix2::new(0.0, 33.86641391492494, -0.85035641456978, 1.68540397397560),
        k0: Matrix2::new(-80.95, -2.59951685249872, -2.59951685249872, -0.80329488458618),
        k2: Matrix2::new(0.0, 76.59734589573222, 0.0, 2.65431523794604),
    }
}

#[test]
fn bicycle_matches_the_published_benchmark_matrices() {
    let bike = bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&bike.benchmark()).unwrap();
    let got = bike.benchmark_matrices(&rhs, &p).unwrap();
    let want = published();
    for (name, a, b) in
        [("M", got.m, want.m), ("C1", got.c1, want.c1), ("K0", got.k0, want.k0), ("K2", got.k2, want.k2)]
    {
        let err = (a - b).abs().max();
        assert!(err < 1e-10, "{name}: {a} vs {b} ({err:e})");
    }
    // The published eigenvalues at v = 0 (table 2) and critical speeds (section 5), from the paper.
    let ev = got.eigenvalues(0.0, 9.81).unwrap();
    for (z, want) in ev.iter().zip([-5.53094371765393, -3.13164324790656, 3.13164324790656, 5.53094371765393]) {
        assert!((z.re - want).abs() < 1e-10 && z.im.abs() < 1e-12, "{z} vs {want}");
    }
    let weave = got.weave_speed(9.81, 3.0, 5.0).unwrap();
    let capsize = got.capsize_speed(9.81, 5.0, 8.0).unwrap();
    assert!((weave - 4.29238253634111).abs() < 1e-9, "weave {weave}");
    assert!((capsize - 6.02426201538837).abs() < 1e-9, "capsize {capsize}");
    // And the same speeds from the published matrices through the same root finding.
    assert!((want.weave_speed(9.81, 3.0, 5.0).unwrap() - weave).abs() < 1e-9);
    assert!((want.capsize_speed(9.81, 5.0, 8.0).unwrap() - capsize).abs() < 1e-9);
}

/// A small deterministic generator for states (no dependency on the order tests run in).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn max_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn bicycle_kane_and_lagrange_with_multipliers_agree_at_random_states() {
    let bike = bicycle();
    let k = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let l = StateDerivative::new(&lagrange(&bike.model, Gravity::Potential).unwrap()).unwrap();
    let mut rng = Lcg(11);
    for _ in 0..1000 {
        // Parameters within 10 % of the benchmark's (the geometry stays a bicycle).
        let mut b = symdyn::symbolic::Bindings::new();
        for (s, v) in bike.parameters.iter().zip(symdyn::models::BENCHMARK_PARAMETERS) {
            b.set(s, v * rng.next(0.9, 1.1));
        }
        let pk = k.layout().parameters_from(&b).unwrap();
        let pl = l.layout().parameters_from(&b).unwrap();
        let mut x: Vec<f64> = (0..16).map(|_| rng.next(-0.5, 0.5)).collect();
        x[4] = 0.0; // pitch: solved for
        x[8 + 6] = rng.next(-20.0, 0.0);
        let x = k.make_consistent(0.0, &x, &pk).unwrap();
        let r = [rng.next(-50.0, 50.0), rng.next(-10.0, 10.0)];
        let (mut dk, mut dl) = (vec![0.0; 16], vec![0.0; 16]);
        k.eval(&mut k.workspace(), 0.0, &x, &r, &pk, &mut dk).unwrap();
        l.eval(&mut l.workspace(), 0.0, &x, &r, &pl, &mut dl).unwrap();
        let scale = dk.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        assert!(max_gap(&dk, &dl) < 1e-10 * scale, "{:e} at {x:?}", max_gap(&dk, &dl));
    }
}

fn disc_state(rng: &mut Lcg) -> Vec<f64> {
    vec![
        rng.next(-3.0, 3.0),
        rng.next(-1.2, 1.2),
        rng.next(-3.0, 3.0),
        rng.next(-1.0, 1.0),
        rng.next(-1.0, 1.0),
        rng.next(-3.0, 3.0),
        rng.next(-10.0, 10.0),
        rng.next(-3.0, 3.0),
        0.0,
        0.0,
    ]
}

#[test]
fn rolling_disc_formulations_and_methods_agree() {
    let disc = rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let direct = rolling_disc_rolling();
    let drhs = StateDerivative::new(&kane(&direct.model).unwrap()).unwrap();
    let reduced = StateDerivative::new(&kane_reduced(&disc.model).unwrap()).unwrap();
    let lag = StateDerivative::new(&lagrange(&disc.model, Gravity::Potential).unwrap()).unwrap();
    let rates = symdyn::models::rolling_disc_in_rates();
    let in_rates = StateDerivative::new(&kane(&rates.model).unwrap()).unwrap();
    let mut rng = Lcg(3);
    for _ in 0..2000 {
        // Random mass, radius and gravity, bound by name for each formulation's layout.
        let (m, r, g) = (rng.next(0.5, 5.0), rng.next(0.1, 1.0), rng.next(1.0, 20.0));
        let bind = |d: &symdyn::models::RollingDisc| {
            let mut b = Bindings::new();
            b.set(&d.m, m).set(&d.r, r).set(&d.g, g);
            b
        };
        let p = rhs.layout().parameters_from(&bind(&disc)).unwrap();
        let dp = drhs.layout().parameters_from(&bind(&direct)).unwrap();
        let rp = reduced.layout().parameters_from(&bind(&disc)).unwrap();
        let lp = lag.layout().parameters_from(&bind(&disc)).unwrap();
        let qp = in_rates.layout().parameters_from(&bind(&rates)).unwrap();
        let x = rhs.make_consistent(0.0, &disc_state(&mut rng), &p).unwrap();
        let mut dx = vec![0.0; 10];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).unwrap();
        let scale = dx.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        // Rolling given directly: the same q1..q3 and u1..u3 derivatives.
        let xd = [x[0], x[1], x[2], x[5], x[6], x[7]];
        let mut dd = [0.0; 6];
        drhs.eval(&mut drhs.workspace(), 0.0, &xd, &[], &dp, &mut dd).unwrap();
        assert!(max_gap(&[dx[0], dx[1], dx[2], dx[5], dx[6], dx[7]], &dd) < 1e-11 * scale);
        // Kane's equations reduced symbolically: the state without the dependent speeds.
        let xr = [x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]];
        let mut dr = [0.0; 8];
        reduced.eval(&mut reduced.workspace(), 0.0, &xr, &[], &rp, &mut dr).unwrap();
        assert!(max_gap(&[dx[0], dx[1], dx[2], dx[3], dx[4], dx[5], dx[6], dx[7]], &dr) < 1e-11 * scale);
        // Lagrange's equations with multipliers are in the rates: at the same motion (q, q'), they
        // give what Kane's equations with the rates as speeds give, and the state is consistent for both.
        let xl: Vec<f64> = x[..5].iter().chain(&dx[..5]).copied().collect();
        let again = lag.make_consistent(0.0, &xl, &lp).unwrap();
        assert!(max_gap(&again, &xl) < 1e-12 * scale);
        let (mut dl, mut dq) = (vec![0.0; 10], vec![0.0; 10]);
        lag.eval(&mut lag.workspace(), 0.0, &xl, &[], &lp, &mut dl).unwrap();
        in_rates.eval(&mut in_rates.workspace(), 0.0, &xl, &[], &qp, &mut dq).unwrap();
        let scale_l = dl.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        assert!(max_gap(&dl, &dq) < 1e-11 * scale_l, "{:e}", max_gap(&dl, &dq));
    }
}

#[test]
fn rolling_disc_critical_spin_rate_is_the_closed_form() {
    let disc = symdyn::models::rolling_disc_in_rates();
    let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&disc.parameters()).unwrap();
    let omega = disc.critical_spin_rate(&rhs, &p, 0.1, 20.0).unwrap();
    // Speeds that turn with the disc are refused, not silently wrong.
    let spinning = rolling_disc();
    let srhs = StateDerivative::new(&kane(&spinning.model).unwrap()).unwrap();
    let sp = srhs.layout().parameters_from(&spinning.parameters()).unwrap();
    assert!(matches!(spinning.critical_spin_rate(&srhs, &sp, 0.1, 20.0), Err(symdyn::Error::InvalidOption { .. })));
    // Thin disc, I_axial = m r^2 / 2, I_diametral = m r^2 / 4: stable above sqrt(g / (3 r)).
    let want = (9.81f64 / (3.0 * 0.26)).sqrt();
    assert!((omega - want).abs() < 1e-9, "{omega} vs {want}");
}

#[test]
fn contact_force_from_auxiliary_speeds_is_newtons_second_law() {
    let disc = rolling_disc_rolling();
    let eom = kane(&disc.model).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let p = rhs.layout().parameters_from(&disc.parameters()).unwrap();
    let forces: Vec<_> = disc.contact_force.iter().map(|s| s.expr()).collect();
    let (rest, coeffs) = linear_decompose(eom.auxiliary_equations(), &forces).unwrap();
    // The mass center's acceleration, the auxiliary speeds set to zero, in Y's horizontal axes and n_z.
    let kin = disc.model.kinematics().unwrap();
    let zero: Vec<_> = disc
        .aux
        .iter()
        .flat_map(|a| [(a.dt_n(1), symdyn::symbolic::Expr::zero()), (a.expr(), symdyn::symbolic::Expr::zero())])
        .collect();
    let acc = kin.bodies[0].acceleration.subs(&zero);
    let y = disc.n.orient_axis("Ycheck", &disc.n.z(), &disc.q[0].expr()).unwrap();
    let comps = [acc.dot(&y.x()).unwrap(), acc.dot(&y.y()).unwrap(), acc.dot(&disc.n.z()).unwrap()];
    let mut roots = rest.clone();
    roots.extend(coeffs.iter().flatten().cloned());
    roots.extend(comps.iter().cloned());
    let ev = Evaluator::new(&roots);
    let mut rng = Lcg(5);
    for _ in 0..100 {
        let x: Vec<f64> = (0..6).map(|_| rng.next(-1.0, 1.0) * 3.0).collect();
        let mut dx = [0.0; 6];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).unwrap();
        let mut b = disc.parameters();
        for i in 0..3 {
            b.set(&disc.q[i], x[i]).set(&disc.u[i], x[3 + i]).set_derivative(&disc.u[i], 1, dx[3 + i]);
            b.set_derivative(&disc.q[i], 1, dx[i]);
        }
        let v = ev.eval(&b).unwrap();
        // rest + G F = 0 for the three contact force components.
        let g = nalgebra::Matrix3::from_fn(|r, c| v[3 + 3 * r + c]);
        let rhs_v = nalgebra::Vector3::new(-v[0], -v[1], -v[2]);
        let f = g.lu().solve(&rhs_v).unwrap();
        let (m, gr) = (3.43, 9.81);
        let newton = [m * v[12], m * v[13], m * v[14] + m * gr];
        for k in 0..3 {
            assert!(
                (f[k] - newton[k]).abs() < 1e-9 * (1.0 + newton[k].abs()),
                "component {k}: {} vs {}",
                f[k],
                newton[k]
            );
        }
    }
}

/// Central differences of the independent states' derivative with respect to the independent states
/// and the inputs, the dependent states following the constraints (by the same projection a simulation
/// uses).
fn fd_jacobians(
    rhs: &StateDerivative,
    p: &Parameters,
    x0: &[f64],
    r0: &[f64],
    states: &[usize],
) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    let f = |x: &[f64], r: &[f64]| -> Vec<f64> {
        let mut x = x.to_vec();
        rhs.project(&mut rhs.workspace(), 0.0, &mut x, p, 1e-14).unwrap();
        let mut dx = vec![0.0; x.len()];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, r, p, &mut dx).unwrap();
        states.iter().map(|&s| dx[s]).collect()
    };
    let ns = states.len();
    let mut a = nalgebra::DMatrix::zeros(ns, ns);
    for (c, &s) in states.iter().enumerate() {
        let h = 1e-6 * (1.0 + x0[s].abs());
        let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
        xp[s] += h;
        xm[s] -= h;
        let (fp, fm) = (f(&xp, r0), f(&xm, r0));
        for i in 0..ns {
            a[(i, c)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut b = nalgebra::DMatrix::zeros(ns, r0.len());
    for k in 0..r0.len() {
        let h = 1e-6 * (1.0 + r0[k].abs());
        let (mut rp, mut rm) = (r0.to_vec(), r0.to_vec());
        rp[k] += h;
        rm[k] -= h;
        let (fp, fm) = (f(x0, &rp), f(x0, &rm));
        for i in 0..ns {
            b[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    (a, b)
}

fn check_linearization(rhs: &StateDerivative, p: &Parameters, x0: &[f64], r0: &[f64]) {
    let lin = rhs.linearize(0.0, x0, r0, p).unwrap();
    let (fa, fb) = fd_jacobians(rhs, p, &lin.x0, r0, &lin.states);
    let scale = lin.a.abs().max().max(1.0);
    let err = (&lin.a - &fa).abs().max();
    assert!(err < 1e-6 * scale, "A differs from finite differences by {err:e} (scale {scale})");
    if !r0.is_empty() {
        let err = (&lin.b - &fb).abs().max();
        assert!(err < 1e-6 * lin.b.abs().max().max(1.0), "B differs from finite differences by {err:e}");
    }
}

#[test]
fn constrained_linearizations_match_finite_differences() {
    let disc = rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&disc.parameters()).unwrap();
    check_linearization(&rhs, &p, &disc.upright(5.0), &[]);
    let mut rng = Lcg(9);
    for _ in 0..5 {
        check_linearization(&rhs, &p, &disc_state(&mut rng), &[]);
    }
    let fb = four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    check_linearization(&rhs, &p, &fb.initial_guess(), &[]);
    let bike = bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&bike.benchmark()).unwrap();
    check_linearization(&rhs, &p, &bike.upright(4.0, &p).unwrap(), &[0.0, 0.0]);
    let mut x = bike.upright(3.0, &p).unwrap();
    x[3] = 0.1;
    x[5] = -0.2;
    x[8 + 3] = 0.3;
    check_linearization(&rhs, &p, &x, &[2.0, -0.5]);
    // Upright, the roll and steer torques enter as the benchmark's f: their columns of B in the roll
    // and steer accelerations are the inverse of the published mass matrix.
    let lin = rhs.linearize(0.0, &bike.upright(4.0, &p).unwrap(), &[0.0, 0.0], &p).unwrap();
    let rows =
        [lin.names.iter().position(|n| n == "phi'").unwrap(), lin.names.iter().position(|n| n == "delta'").unwrap()];
    let minv = published().m.try_inverse().unwrap();
    for i in 0..2 {
        for j in 0..2 {
            assert!(
                (lin.b[(rows[i], j)] - minv[(i, j)]).abs() < 1e-10,
                "B[{i}][{j}] = {} vs {}",
                lin.b[(rows[i], j)],
                minv[(i, j)]
            );
        }
    }
}

#[test]
fn bindings_for_parameters_are_shared_between_formulations() {
    // The same Bindings serve Kane's and Lagrange's layouts of a constrained model.
    let fb = four_bar();
    let b: Bindings = fb.parameters();
    let k = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let l = StateDerivative::new(&lagrange(&fb.model, Gravity::Load).unwrap()).unwrap();
    assert!(k.layout().parameters_from(&b).is_ok() && l.layout().parameters_from(&b).is_ok());
}

#[test]
fn constrained_partial_velocities_are_those_of_rolling_given_directly() {
    let a = rolling_disc();
    let b = rolling_disc_rolling();
    let pa = symdyn::dynamics::constrained_partial_velocities(&a.model).unwrap();
    let kb = b.model.kinematics().unwrap();
    // The same names, different symbols: B's in terms of A's.
    let mut pairs: Vec<(symdyn::symbolic::Expr, symdyn::symbolic::Expr)> =
        (0..3).map(|i| (b.q[i].expr(), a.q[i].expr())).collect();
    pairs.extend((0..3).map(|i| (b.u[i].expr(), a.u[i].expr())));
    pairs.extend([(b.r.expr(), a.r.expr()), (b.m.expr(), a.m.expr())]);
    for i in 0..3 {
        let va = pa[0].velocity[i].components_in(&a.l).unwrap();
        let vb = kb.bodies[0].partial_velocities[i].components_in(&b.l).unwrap();
        let wa = pa[0].angular[i].components_in(&a.l).unwrap();
        let wb = kb.bodies[0].partial_ang_vels[i].components_in(&b.l).unwrap();
        for k in 0..3 {
            assert!(va[k].is_equivalent(&vb[k].subs(&pairs)).unwrap(), "v_{i}[{k}]: {} vs {}", va[k], vb[k]);
            assert!(wa[k].is_equivalent(&wb[k].subs(&pairs)).unwrap(), "w_{i}[{k}]");
        }
    }
}

#[test]
fn lagrange_multipliers_are_the_contact_forces_kanes_auxiliary_speeds_give() {
    let a = rolling_disc();
    let ka = StateDerivative::new(&kane(&a.model).unwrap()).unwrap();
    let pa = ka.layout().parameters_from(&a.parameters()).unwrap();
    let lag = StateDerivative::new(&lagrange(&a.model, Gravity::Potential).unwrap()).unwrap();
    let pl = lag.layout().parameters_from(&a.parameters()).unwrap();
    let b = rolling_disc_rolling();
    let eom = kane(&b.model).unwrap();
    let kb = StateDerivative::new(&eom).unwrap();
    let pb = kb.layout().parameters_from(&b.parameters()).unwrap();
    let forces: Vec<_> = b.contact_force.iter().map(|s| s.expr()).collect();
    let (rest, coeffs) = linear_decompose(eom.auxiliary_equations(), &forces).unwrap();
    let mut roots = rest.clone();
    roots.extend(coeffs.iter().flatten().cloned());
    let ev = Evaluator::new(&roots);
    let mut rng = Lcg(21);
    for _ in 0..100 {
        let x = ka.make_consistent(0.0, &disc_state(&mut rng), &pa).unwrap();
        let mut dx = vec![0.0; 10];
        ka.eval(&mut ka.workspace(), 0.0, &x, &[], &pa, &mut dx).unwrap();
        // Lagrange's state: the coordinates and their rates.
        let xl: Vec<f64> = x[..5].iter().chain(&dx[..5]).copied().collect();
        let lambda = lag.multipliers(0.0, &xl, &[], &pl).unwrap();
        // Kane's auxiliary equations in the other formulation at the same motion.
        let xb = [x[0], x[1], x[2], x[5], x[6], x[7]];
        let mut db = [0.0; 6];
        kb.eval(&mut kb.workspace(), 0.0, &xb, &[], &pb, &mut db).unwrap();
        let mut bind = b.parameters();
        for i in 0..3 {
            bind.set(&b.q[i], xb[i]).set(&b.u[i], xb[3 + i]).set_derivative(&b.u[i], 1, db[3 + i]);
            bind.set_derivative(&b.q[i], 1, db[i]);
        }
        let v = ev.eval(&bind).unwrap();
        let g = nalgebra::Matrix3::from_fn(|r, c| v[3 + 3 * r + c]);
        let f = g.lu().solve(&nalgebra::Vector3::new(-v[0], -v[1], -v[2])).unwrap();
        for k in 0..2 {
            assert!((lambda[k] - f[k]).abs() < 1e-9 * (1.0 + f[k].abs()), "{k}: λ = {} vs F = {}", lambda[k], f[k]);
        }
    }
}

#[test]
fn the_motion_does_not_depend_on_the_choice_of_dependent_speeds() {
    // u2 (spin) and u4 instead of the contact speeds u4, u5; Lagrange's dependent rates chosen alone.
    let std = rolling_disc();
    let alt = symdyn::models::rolling_disc_with_dependent_speeds(&[1, 3]).unwrap();
    let a = StateDerivative::new(&kane(&std.model).unwrap()).unwrap();
    let b = StateDerivative::new(&kane(&alt.model).unwrap()).unwrap();
    let l = StateDerivative::new(&lagrange(&alt.model, Gravity::Load).unwrap()).unwrap();
    let pa = a.layout().parameters_from(&std.parameters()).unwrap();
    let pb = b.layout().parameters_from(&alt.parameters()).unwrap();
    let pl = l.layout().parameters_from(&alt.parameters()).unwrap();
    let rates = symdyn::models::rolling_disc_in_rates();
    let q = StateDerivative::new(&kane(&rates.model).unwrap()).unwrap();
    let pq = q.layout().parameters_from(&rates.parameters()).unwrap();
    let mut rng = Lcg(33);
    for _ in 0..500 {
        let x = a.make_consistent(0.0, &disc_state(&mut rng), &pa).unwrap();
        let (mut da, mut db, mut dl) = (vec![0.0; 10], vec![0.0; 10], vec![0.0; 10]);
        a.eval(&mut a.workspace(), 0.0, &x, &[], &pa, &mut da).unwrap();
        // The same state is consistent for the other split (the constraints are the same).
        assert!(b.residuals(0.0, &x, &pb).unwrap().velocity < 1e-12);
        b.eval(&mut b.workspace(), 0.0, &x, &[], &pb, &mut db).unwrap();
        let scale = da.iter().fold(1.0f64, |acc, v| acc.max(v.abs()));
        assert!(max_gap(&da, &db) < 1e-10 * scale, "{:e}", max_gap(&da, &db));
        // Lagrange's (dependent rates chosen alone) at the same motion: Kane's in the rates.
        let xl: Vec<f64> = x[..5].iter().chain(&da[..5]).copied().collect();
        l.eval(&mut l.workspace(), 0.0, &xl, &[], &pl, &mut dl).unwrap();
        let mut dq = vec![0.0; 10];
        q.eval(&mut q.workspace(), 0.0, &xl, &[], &pq, &mut dq).unwrap();
        let scale_l = dl.iter().fold(1.0f64, |acc, v| acc.max(v.abs()));
        assert!(max_gap(&dl, &dq) < 1e-10 * scale_l, "{:e}", max_gap(&dl, &dq));
    }
}

#[test]
fn rolling_disc_reproduces_sympys_published_state_derivatives() {
    // sympy's test_kane5.py (the same frames, contact coordinates, speeds in the disc's frame and
    // dependent contact speeds): x' = [q1'..q5', u1'..u5'] at two states, g = 9.81, r = 0.26, m = 3.43.
    let disc = rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let p = rhs.layout().bind().set("g", 9.81).set("r", 0.26).set("m", 3.43).finish().unwrap();
    let cases: [([f64; 5], [f64; 3], [f64; 10]); 2] = [
        (
            [0.3, 0.1, 1.97, -0.35, 2.27],
            [-0.2, 1.3, 0.15],
            [
                0.126603940595934,
                0.215942571601660,
                1.28736069604936,
                0.319764288376543,
                0.0989146857254898,
                -0.925848952664489,
                -0.0181350656532944,
                2.91695398184589,
                -0.00992793421754526,
                0.0412861634829171,
            ],
        ),
        (
            [3.97, -0.28, 8.2, -0.35, 2.27],
            [-0.25, -2.2, 0.62],
            [
                0.0259159090798597,
                0.668041660387416,
                -2.19283799213811,
                0.385441810852219,
                0.420109283790573,
                1.45030568179066,
                -0.0110924422400793,
                -8.35617840186040,
                -0.154098542632173,
                -0.146102664410010,
            ],
        ),
    ];
    for (q, u, want) in cases {
        let guess: Vec<f64> = q.iter().chain(&u).copied().chain([0.0, 0.0]).collect();
        let x = rhs.make_consistent(0.0, &guess, &p).unwrap();
        let mut dx = [0.0; 10];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).unwrap();
        assert!(max_gap(&dx, &want) < 1e-10, "{dx:?} vs {want:?}");
    }
}
