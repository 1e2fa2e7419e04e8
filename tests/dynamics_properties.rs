//! Property tests of the formulations, for every model: at 1,000 random states and parameter sets each,
//! the accelerations from Kane (over the tree, and body by body), from Lagrange and from Newton-Euler
//! agree to a relative 1e-9; the mass
//! matrix is symmetric positive definite; with no inputs, the total energy is conserved (its time
//! derivative along the motion is zero).

use nalgebra::DVector;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::sync::LazyLock;
use symdyn::dynamics::{Gravity, Model, NewtonEuler, PreparedFreeBody, kane, kane_by_bodies, lagrange};
use symdyn::models;
use symdyn::numeric::{Parameters, StateDerivative};
use symdyn::symbolic::{Bindings, Evaluator, Expr, Symbol};

/// A model derived once, ready for numeric checks.
struct Derived {
    coords: Vec<Symbol>,
    constants: Vec<Symbol>,
    inputs: Vec<Symbol>,
    kane: StateDerivative,
    kane_by_bodies: StateDerivative,
    lagrange: StateDerivative,
    newton_euler: PreparedFreeBody,
    /// dE/dt as an expression in q, q', q'' and the constants.
    energy_rate: Evaluator,
    /// K and V, for scale.
    energy: Evaluator,
    /// Ranges for each coordinate (some 3D models have singular angles).
    q_range: Vec<(f64, f64)>,
}

fn derive(model: &Model, ne: NewtonEuler<'_>, q_range: Vec<(f64, f64)>) -> Derived {
    let k = kane(model).unwrap();
    let l = lagrange(model, Gravity::Potential).unwrap();
    let e_dot = model.total_energy().unwrap().dt();
    let energy = Evaluator::new(&[model.kinetic_energy().unwrap(), model.potential_energy().unwrap()]);
    Derived {
        coords: model.coordinate_symbols().to_vec(),
        constants: k.constants().to_vec(),
        inputs: k.inputs().to_vec(),
        kane: StateDerivative::new(&k).unwrap(),
        kane_by_bodies: StateDerivative::new(&kane_by_bodies(model).unwrap()).unwrap(),
        lagrange: StateDerivative::new(&l).unwrap(),
        newton_euler: ne.prepare().unwrap(),
        energy_rate: Evaluator::new(&[e_dot]),
        energy,
        q_range,
    }
}

const PI: f64 = std::f64::consts::PI;

static CART_POLE: LazyLock<(models::CartPole, ())> = LazyLock::new(|| (models::cart_pole(), ()));
static CP: LazyLock<Derived> =
    LazyLock::new(|| derive(&CART_POLE.0.model, CART_POLE.0.newton_euler(), vec![(-2.0, 2.0), (-PI, PI)]));

static NPC: LazyLock<Vec<models::NPendulumCart>> = LazyLock::new(|| (1..=4).map(models::n_pendulum_cart).collect());
static NP: LazyLock<Vec<Derived>> = LazyLock::new(|| {
    NPC.iter()
        .map(|p| {
            let mut r = vec![(-2.0, 2.0)];
            r.extend(std::iter::repeat_n((-PI, PI), p.n_links));
            derive(&p.model, p.newton_euler(), r)
        })
        .collect()
});

static DOUBLE: LazyLock<models::DoublePendulum> = LazyLock::new(models::double_pendulum);
static DP: LazyLock<Derived> = LazyLock::new(|| derive(&DOUBLE.model, DOUBLE.newton_euler(), vec![(-PI, PI); 2]));

static TOP: LazyLock<models::SpinningTop> = LazyLock::new(models::spinning_top);
// 3-1-3 angles are singular at theta = 0 and pi: stay away from them.
static ST: LazyLock<Derived> =
    LazyLock::new(|| derive(&TOP.model, TOP.newton_euler(), vec![(-PI, PI), (0.3, PI - 0.3), (-PI, PI)]));

/// Random values in [0, 1) from the proptest-drawn seed material.
struct Draw<'a>(&'a [f64], usize);
impl Draw<'_> {
    fn next(&mut self) -> f64 {
        let v = self.0[self.1 % self.0.len()];
        self.1 += 1;
        v
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// Binds positive physical parameters: masses, lengths and gravity in [0.5, 2] x [1, 10]; a full inertia
/// dyadic (for the top) as a random symmetric positive-definite matrix.
fn parameters(d: &Derived, draw: &mut Draw<'_>) -> (Bindings, Vec<f64>) {
    let mut b = Bindings::new();
    let mut p = Vec::new();
    let inertia = {
        let l: Vec<f64> = (0..6).map(|_| draw.range(-1.0, 1.0)).collect();
        // I = A A^T + 0.2 I, A lower triangular [[l0, 0, 0], [l1, l2, 0], [l3, l4, l5]].
        let a = nalgebra::Matrix3::new(l[0], 0.0, 0.0, l[1], l[2], 0.0, l[3], l[4], l[5]);
        a * a.transpose() + nalgebra::Matrix3::identity() * 0.2
    };
    for s in &d.constants {
        let v = match s.name() {
            "g" => draw.range(1.0, 10.0),
            "I_xx" => inertia[(0, 0)],
            "I_yy" => inertia[(1, 1)],
            "I_zz" if d.constants.iter().any(|c| c.name() == "I_xx") => inertia[(2, 2)],
            "I_xy" => inertia[(0, 1)],
            "I_yz" => inertia[(1, 2)],
            "I_zx" => inertia[(2, 0)],
            _ => draw.range(0.5, 2.0),
        };
        b.set(s, v);
        p.push(v);
    }
    (b, p)
}

struct State {
    q: Vec<f64>,
    u: Vec<f64>,
    r: Vec<f64>,
    bindings: Bindings,
    p: Vec<f64>,
}

fn state(d: &Derived, seed: &[f64], with_inputs: bool) -> State {
    let mut draw = Draw(seed, 0);
    let (mut bindings, p) = parameters(d, &mut draw);
    let q: Vec<f64> = d.q_range.iter().map(|(a, b)| draw.range(*a, *b)).collect();
    let u: Vec<f64> = d.coords.iter().map(|_| draw.range(-2.0, 2.0)).collect();
    let r: Vec<f64> = d.inputs.iter().map(|_| if with_inputs { draw.range(-5.0, 5.0) } else { 0.0 }).collect();
    for (i, s) in d.coords.iter().enumerate() {
        bindings.set(s, q[i]).set_derivative(s, 1, u[i]);
    }
    for (s, v) in d.inputs.iter().zip(&r) {
        bindings.set(s, *v);
    }
    State { q, u, r, bindings, p }
}

/// The accelerations `u'` from a compiled state derivative, parameters bound by symbol.
fn accelerations(rhs: &StateDerivative, d: &Derived, s: &State) -> DVector<f64> {
    let mut x = s.q.clone();
    x.extend_from_slice(&s.u);
    let mut dx = vec![0.0; x.len()];
    rhs.eval(&mut rhs.workspace(), 0.0, &x, &s.r, &bound(rhs, d, s), &mut dx).unwrap();
    DVector::from_column_slice(&dx[s.q.len()..])
}

fn bound(rhs: &StateDerivative, d: &Derived, s: &State) -> Parameters {
    d.constants.iter().zip(&s.p).fold(rhs.layout().bind(), |b, (c, v)| b.set(c, *v)).finish().unwrap()
}

fn close(a: &DVector<f64>, b: &[f64]) -> bool {
    let scale = 1.0 + a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * scale)
}

fn check_agreement(d: &Derived, seed: &[f64]) -> Result<(), TestCaseError> {
    let s = state(d, seed, true);
    let ak = accelerations(&d.kane, d, &s);
    let al = accelerations(&d.lagrange, d, &s);
    let ab = accelerations(&d.kane_by_bodies, d, &s);
    let ne = d.newton_euler.solve(&s.bindings).unwrap();
    prop_assert!(close(&ak, ab.as_slice()), "Kane over the tree {ak} vs body by body {ab}");
    prop_assert!(close(&ak, al.as_slice()), "Kane {ak} vs Lagrange {al}");
    prop_assert!(close(&ak, &ne[..ak.len()]), "Kane {ak} vs Newton-Euler {ne:?}");
    Ok(())
}

fn check_mass_matrix(d: &Derived, seed: &[f64]) -> Result<(), TestCaseError> {
    let s = state(d, seed, true);
    for eom in [&d.kane, &d.kane_by_bodies, &d.lagrange] {
        let mut x = s.q.clone();
        x.extend_from_slice(&s.u);
        let (m, _, _) = eom.mass_matrix_and_forcing(0.0, &x, &s.r, &bound(eom, d, &s)).unwrap();
        let n = s.q.len();
        let m = nalgebra::DMatrix::from_row_slice(n, n, &m);
        let asym = (&m - m.transpose()).abs().max();
        prop_assert!(asym <= 1e-12 * (1.0 + m.abs().max()), "not symmetric: {m}");
        prop_assert!(m.clone().cholesky().is_some(), "not positive definite: {m}");
    }
    Ok(())
}

fn check_energy(d: &Derived, seed: &[f64]) -> Result<(), TestCaseError> {
    let mut s = state(d, seed, false);
    let a = accelerations(&d.kane, d, &s);
    for (i, c) in d.coords.iter().enumerate() {
        s.bindings.set_derivative(c, 2, a[i]);
    }
    let rate = d.energy_rate.eval(&s.bindings).unwrap()[0];
    let kv = d.energy.eval(&s.bindings).unwrap();
    let speed = 1.0 + s.u.iter().chain(a.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
    prop_assert!(rate.abs() <= 1e-10 * (1.0 + kv[0].abs() + kv[1].abs()) * speed, "dE/dt = {rate}");
    Ok(())
}

fn config() -> Config {
    Config { cases: 1000, rng_seed: RngSeed::Fixed(0x5eed_0004), failure_persistence: None, ..Config::default() }
}

fn seed() -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(0.0f64..1.0, 64)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn cart_pole_methods_agree(s in seed()) { check_agreement(&CP, &s)?; check_mass_matrix(&CP, &s)?; check_energy(&CP, &s)?; }

    #[test]
    fn n_pendulum_cart_1_methods_agree(s in seed()) { let d = &NP[0]; check_agreement(d, &s)?; check_mass_matrix(d, &s)?; check_energy(d, &s)?; }

    #[test]
    fn n_pendulum_cart_2_methods_agree(s in seed()) { let d = &NP[1]; check_agreement(d, &s)?; check_mass_matrix(d, &s)?; check_energy(d, &s)?; }

    #[test]
    fn n_pendulum_cart_3_methods_agree(s in seed()) { let d = &NP[2]; check_agreement(d, &s)?; check_mass_matrix(d, &s)?; check_energy(d, &s)?; }

    #[test]
    fn n_pendulum_cart_4_methods_agree(s in seed()) { let d = &NP[3]; check_agreement(d, &s)?; check_mass_matrix(d, &s)?; check_energy(d, &s)?; }

    #[test]
    fn double_pendulum_methods_agree(s in seed()) { check_agreement(&DP, &s)?; check_mass_matrix(&DP, &s)?; check_energy(&DP, &s)?; }

    #[test]
    fn spinning_top_methods_agree(s in seed()) { check_agreement(&ST, &s)?; check_mass_matrix(&ST, &s)?; check_energy(&ST, &s)?; }
}

/// The free body with speeds that are body-frame angular velocity measure numbers: Kane's equations are
/// Euler's equations `I u' = -(w x I w)` (derived by hand), whatever the orientation.
#[test]
fn free_body_kane_gives_eulers_equations() {
    let fb = models::free_body();
    let eom = kane(&fb.model).unwrap();
    let i = fb.inertia.clone().map(|s| s.expr());
    let [ixx, iyy, izz, ixy, iyz, izx] = &i;
    let want = [[ixx, ixy, izx], [ixy, iyy, iyz], [izx, iyz, izz]];
    for r in 0..3 {
        for c in 0..3 {
            assert!(
                eom.mass_matrix()[(r, c)].is_equivalent(want[r][c]).unwrap(),
                "M[{r},{c}] = {}",
                eom.mass_matrix()[(r, c)]
            );
        }
    }
    let u = fb.speeds.clone().map(|s| s.expr());
    let iw: Vec<Expr> =
        (0..3).map(|r| Expr::sum(&[want[r][0] * &u[0], want[r][1] * &u[1], want[r][2] * &u[2]])).collect();
    let wxiw = [&u[1] * &iw[2] - &u[2] * &iw[1], &u[2] * &iw[0] - &u[0] * &iw[2], &u[0] * &iw[1] - &u[1] * &iw[0]];
    for r in 0..3 {
        assert!(eom.forcing()[r].is_equivalent(&-&wxiw[r]).unwrap(), "f[{r}] = {}", eom.forcing()[r]);
    }
    // The kinematic differential equations invert w = W(q) q': check numerically against the definition.
    let n = &fb.frames[0];
    let w_def = fb.frames[1].ang_vel_in(n).unwrap().components_in(&fb.frames[1]).unwrap();
    let mut b = Bindings::new();
    for (k, s) in fb.angles.iter().enumerate() {
        b.set(s, [0.3, -0.4, 1.1][k]);
    }
    for (k, s) in fb.speeds.iter().enumerate() {
        b.set(s, [0.7, -1.3, 0.2][k]);
    }
    let qd: Vec<f64> = eom.kinematic_equations().iter().map(|e| e.eval(&b).unwrap()).collect();
    for (k, s) in fb.angles.iter().enumerate() {
        b.set_derivative(s, 1, qd[k]);
    }
    for k in 0..3 {
        assert!((w_def[k].eval(&b).unwrap() - [0.7, -1.3, 0.2][k]).abs() < 1e-12);
    }
}
