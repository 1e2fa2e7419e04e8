//! The Carvallo-Whipple bicycle, built from its four rigid bodies and its rolling constraints, in the
//! geometry and with the parameters of the benchmark of Meijaard, Papadopoulos, Ruina and Schwab (2007):
//! `x` forward, `y` to the right, `z` down; wheelbase `w`, trail `c`, steer axis tilt `lambda` from the
//! vertical; rear wheel `R`, rear frame `B` (with the rider), front frame `H` (fork and handlebar) and
//! front wheel `F`, the front frame's and the rear frame's mass centers and inertias given in the upright
//! reference configuration.
//!
//! Coordinates: the rear contact point's `q_x, q_y` in `N`, yaw `psi`, roll `phi`, pitch `theta` of the
//! rear frame (a 3-1-2 sequence), steer `delta` about the steer axis, and the wheels' rotations
//! `theta_R, theta_F` relative to their frames. The speeds are the rates. The front wheel touches the
//! ground (one configuration constraint, solved for the pitch) and both wheels roll without slip (four
//! velocity constraints); the dependent speeds are `q_x', q_y', psi', theta', theta_F'`, leaving roll,
//! steer and rear wheel rates independent. Inputs: the benchmark's roll torque `T_phi` on the rear frame
//! about the roll axis, and steer torque `T_delta` between the frames about the steer axis.

use super::bisect;
use crate::Error;
use crate::dynamics::{Body, Load, Model, ModelBuilder};
use crate::kinematics::{Dyadic, Frame, Point, Vector};
use crate::numeric::{Parameters, StateDerivative, eigenvalues};
use crate::symbolic::{Bindings, Expr, Symbol};
use nalgebra::{Complex, DMatrix, Matrix2};

/// The bicycle with its parameter symbols and model.
#[derive(Clone, Debug)]
pub struct Bicycle {
    /// `q_x, q_y, psi, phi, theta, delta, theta_R, theta_F`.
    pub q: Vec<Symbol>,
    /// Inputs: roll torque `T_phi` and steer torque `T_delta`.
    pub inputs: [Symbol; 2],
    /// The parameters in the benchmark's order: `w, c, lambda, g, r_R, m_R, I_Rxx, I_Ryy, x_B, z_B,
    /// m_B, I_Bxx, I_Byy, I_Bzz, I_Bxz, x_H, z_H, m_H, I_Hxx, I_Hyy, I_Hzz, I_Hxz, r_F, m_F, I_Fxx,
    /// I_Fyy`.
    pub parameters: Vec<Symbol>,
    /// The Newtonian frame (`z` down).
    pub n: Frame,
    /// The model.
    pub model: Model,
}

/// The benchmark's parameter values (Meijaard et al. 2007, table 1), in [`Bicycle::parameters`] order.
pub const BENCHMARK_PARAMETERS: [f64; 26] = [
    1.02,                        // w
    0.08,                        // c
    std::f64::consts::PI / 10.0, // lambda
    9.81,                        // g
    0.3,                         // r_R
    2.0,                         // m_R
    0.0603,                      // I_Rxx
    0.12,                        // I_Ryy
    0.3,                         // x_B
    -0.9,                        // z_B
    85.0,                        // m_B
    9.2,                         // I_Bxx
    11.0,                        // I_Byy
    2.8,                         // I_Bzz
    2.4,                         // I_Bxz
    0.9,                         // x_H
    -0.7,                        // z_H
    4.0,                         // m_H
    0.05892,                     // I_Hxx
    0.06,                        // I_Hyy
    0.00708,                     // I_Hzz
    -0.00756,                    // I_Hxz
    0.35,                        // r_F
    3.0,                         // m_F
    0.1405,                      // I_Fxx
    0.28,                        // I_Fyy
];

const NAMES: [&str; 26] = [
    "w", "c", "lambda", "g", "r_R", "m_R", "I_Rxx", "I_Ryy", "x_B", "z_B", "m_B", "I_Bxx", "I_Byy", "I_Bzz", "I_Bxz",
    "x_H", "z_H", "m_H", "I_Hxx", "I_Hyy", "I_Hzz", "I_Hxz", "r_F", "m_F", "I_Fxx", "I_Fyy",
];

/// Builds the Whipple bicycle.
///
/// ```
/// let bike = symdyn::models::bicycle();
/// let eom = symdyn::dynamics::kane(&bike.model).unwrap();
/// let c = eom.constraints().unwrap();
/// assert_eq!((c.configuration().len(), c.len()), (1, 5));
/// assert_eq!(c.independent_speeds(8), vec![3, 5, 6]); // roll, steer and rear wheel rates
/// ```
pub fn bicycle() -> Bicycle {
    let q: Vec<Symbol> = ["q_x", "q_y", "psi", "phi", "theta", "delta", "theta_R", "theta_F"]
        .iter()
        .map(|s| Symbol::coordinate(*s))
        .collect();
    let parameters: Vec<Symbol> = NAMES.iter().map(|s| Symbol::constant(*s)).collect();
    let p = |name: &str| parameters[NAMES.iter().position(|n| *n == name).expect("a parameter")].expr();
    let qe = |i: usize| q[i].expr();
    let connected = "the bicycle's frames are connected";

    let n = Frame::newtonian("N");
    let yaw = n.orient_axis("A", &n.z(), &qe(2)).expect(connected);
    let roll = yaw.orient_axis("B1", &yaw.x(), &qe(3)).expect(connected);
    let rear = roll.orient_axis("B", &roll.y(), &qe(4)).expect(connected);
    let rear_wheel = rear.orient_axis("R", &rear.y(), &qe(6)).expect(connected);
    // The steer axis is the z axis of the rear frame tilted back by lambda; the front frame turns about
    // it, and `H` (fixed in it) lines up with the rear frame when the steer angle is zero.
    let head = rear.orient_axis("B2", &rear.y(), &p("lambda")).expect(connected);
    let steered = head.orient_axis("H2", &head.z(), &qe(5)).expect(connected);
    let front = steered.orient_axis("H", &steered.y(), &-p("lambda")).expect(connected);
    let front_wheel = front.orient_axis("F", &front.y(), &qe(7)).expect(connected);

    let o = Point::fixed_in("O", &n);
    let contact = o.locate("P", &(n.x() * qe(0)) + &(n.y() * qe(1)));
    let rear_center = contact.locate("Rc", roll.z() * -p("r_R"));
    let rear_cm = rear_center.locate("Bcm", &(rear.x() * p("x_B")) + &(rear.z() * (p("z_B") + p("r_R"))));
    // The steer axis meets the ground `w + c` ahead of the rear contact in the reference configuration.
    let axis_foot = rear_center.locate("S", &(rear.x() * (p("w") + p("c"))) + &(rear.z() * p("r_R")));
    let front_center = axis_foot.locate("Fc", &(front.x() * -p("c")) + &(front.z() * -p("r_F")));
    let front_cm = axis_foot.locate("Hcm", &(front.x() * (p("x_H") - p("w") - p("c"))) + &(front.z() * p("z_H")));

    let axisym = |frame: &Frame, ixx: Expr, iyy: Expr| {
        Dyadic::inertia(frame, [ixx.clone(), iyy, ixx, Expr::zero(), Expr::zero(), Expr::zero()])
    };
    let general = |frame: &Frame, pre: &str| {
        Dyadic::inertia(
            frame,
            [
                p(&format!("I_{pre}xx")),
                p(&format!("I_{pre}yy")),
                p(&format!("I_{pre}zz")),
                Expr::zero(),
                Expr::zero(),
                p(&format!("I_{pre}xz")),
            ],
        )
    };
    let bodies = [
        Body::rigid("R", &rear_wheel, &rear_center, p("m_R"), axisym(&rear, p("I_Rxx"), p("I_Ryy"))),
        Body::rigid("B", &rear, &rear_cm, p("m_B"), general(&rear, "B")),
        Body::rigid("H", &front, &front_cm, p("m_H"), general(&front, "H")),
        Body::rigid("F", &front_wheel, &front_center, p("m_F"), axisym(&front, p("I_Fxx"), p("I_Fyy"))),
    ];

    // The front wheel's lowest point: from its center along the wheel plane's steepest downward
    // direction, e = (n_z - (a.n_z) a) / |a x n_z| for the axle a. Its height is the holonomic constraint.
    let axle_down = front.y().dot(&n.z()).expect(connected);
    let lateral = (Expr::one() - axle_down.powi(2)).sqrt();
    let height = front_center.pos_from(&o).expect(connected).dot(&n.z()).expect(connected) + p("r_F") * &lateral;
    let e = (&n.z() + &(front.y() * -axle_down.clone())).scale(&lateral.powi(-1));
    // Rolling: each wheel's material point at its contact has no horizontal velocity.
    let rear_slip = &rear_center.vel(&n).expect(connected)
        + &rear_wheel.ang_vel_in(&n).expect(connected).cross(&(roll.z() * p("r_R"))).expect(connected);
    let front_slip = &front_center.vel(&n).expect(connected)
        + &front_wheel.ang_vel_in(&n).expect(connected).cross(&e.scale(&p("r_F"))).expect(connected);
    let horizontal = |v: &Vector| [v.dot(&yaw.x()).expect(connected), v.dot(&yaw.y()).expect(connected)];
    let mut velocity = horizontal(&rear_slip).to_vec();
    velocity.extend(horizontal(&front_slip));

    let inputs = [Symbol::input("T_phi"), Symbol::input("T_delta")];
    let steer_axis = head.z();
    let loads = [
        Load::torque(&rear, yaw.x() * inputs[0].expr()),
        Load::torque(&front, steer_axis.clone() * inputs[1].expr()),
        Load::torque(&rear, steer_axis * -inputs[1].expr()),
    ];
    let rates: Vec<Expr> = q.iter().map(|s| s.dt_n(1)).collect();
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .bodies(bodies)
        .load(loads[0].clone())
        .load(loads[1].clone())
        .load(loads[2].clone())
        .inputs(&inputs)
        .gravity(n.z() * p("g"))
        .constants(&parameters)
        .configuration_constraints(&[height])
        .dependent_coordinates(&[q[4].clone()])
        .velocity_constraints(&velocity)
        .dependent_speeds(&[rates[0].clone(), rates[1].clone(), rates[2].clone(), rates[4].clone(), rates[7].clone()])
        .build()
        .expect("the bicycle is a well-formed model");
    Bicycle { q, inputs, parameters, n, model }
}

impl Bicycle {
    /// The benchmark parameter values as bindings.
    pub fn benchmark(&self) -> Bindings {
        let mut b = Bindings::new();
        for (s, v) in self.parameters.iter().zip(BENCHMARK_PARAMETERS) {
            b.set(s, v);
        }
        b
    }

    /// Upright straight running at forward speed `v`: every coordinate and speed zero but the rear
    /// wheel's rate, `-v / r_R` (the dependent speeds then follow from the constraints).
    ///
    /// # Errors
    /// Parameters without `r_R`.
    pub fn upright(&self, v: f64, p: &Parameters) -> Result<Vec<f64>, Error> {
        let mut x = vec![0.0; 16];
        x[8 + 6] = -v / p.get("r_R")?;
        Ok(x)
    }

    /// The benchmark's linearized matrices of this model, read off its exact constrained linearization
    /// about upright straight running: with `M` the reduced mass matrix there and `A` the state
    /// matrix in the independent states, `K = -M A_{u',q}` and `C = -M A_{u',u}` in roll and steer;
    /// `K0 = K(v = 0) / g`, `K2 = K(1) - g K0`, `C1 = C(1)`.
    ///
    /// # Errors
    /// As for [`crate::numeric::Linearizer::linearize`]; parameters without `g` or `r_R`.
    pub fn benchmark_matrices(&self, rhs: &StateDerivative, p: &Parameters) -> Result<BenchmarkMatrices, Error> {
        let g = p.get("g")?;
        let names = rhs.layout().state_names();
        let dof = rhs.layout().dof();
        // At speed v: the reduced mass matrix, K and C in roll and steer.
        type Blocks = (Matrix2<f64>, Matrix2<f64>, Matrix2<f64>);
        let at = |v: f64| -> Result<Blocks, Error> {
            let lin = rhs.linearize(0.0, &self.upright(v, p)?, &[0.0, 0.0], p)?;
            let (mt, _) = rhs.reduced(0.0, &lin.x0, &[0.0, 0.0], p)?;
            let idx = |name: &str| lin.names.iter().position(|n| n == name).expect("roll and steer are independent");
            let ui: Vec<usize> = rhs.independent_speeds().iter().map(|&s| idx(&names[dof + s])).collect();
            // -(M A) in the roll and steer rows; M spans every independent speed.
            let pick = |cols: [usize; 2]| {
                Matrix2::from_fn(|i, j| -(0..ui.len()).map(|k| mt[(i, k)] * lin.a[(ui[k], cols[j])]).sum::<f64>())
            };
            let (q, u) = ([idx("phi"), idx("delta")], [idx("phi'"), idx("delta'")]);
            Ok((Matrix2::from_fn(|i, j| mt[(i, j)]), pick(q), pick(u)))
        };
        let (m, k_0, _) = at(0.0)?;
        let (_, k_1, c_1) = at(1.0)?;
        Ok(BenchmarkMatrices { m, c1: c_1, k0: k_0 / g, k2: k_1 - k_0 })
    }
}

/// The benchmark's form of the linearized roll and steer equations,
/// `M q'' + v C1 q' + (g K0 + v² K2) q = f` with `q = (phi, delta)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchmarkMatrices {
    /// Mass matrix.
    pub m: Matrix2<f64>,
    /// Damping-like matrix, per unit speed.
    pub c1: Matrix2<f64>,
    /// Stiffness per unit gravity.
    pub k0: Matrix2<f64>,
    /// Stiffness per unit speed squared.
    pub k2: Matrix2<f64>,
}

impl BenchmarkMatrices {
    /// The state matrix of `x = (phi, delta, phi', delta')` at speed `v` and gravity `g`.
    ///
    /// # Errors
    /// [`Error::SingularMassMatrix`] for a singular `M`.
    pub fn state_matrix(&self, v: f64, g: f64) -> Result<DMatrix<f64>, Error> {
        let minv = self.m.try_inverse().ok_or_else(|| Error::SingularMassMatrix { state: format!("v = {v}") })?;
        let k = minv * (self.k0 * g + self.k2 * (v * v));
        let c = minv * (self.c1 * v);
        let mut a = DMatrix::zeros(4, 4);
        a[(0, 2)] = 1.0;
        a[(1, 3)] = 1.0;
        for i in 0..2 {
            for j in 0..2 {
                a[(2 + i, j)] = -k[(i, j)];
                a[(2 + i, 2 + j)] = -c[(i, j)];
            }
        }
        Ok(a)
    }

    /// The four eigenvalues at speed `v` and gravity `g`, sorted by real part.
    ///
    /// # Errors
    /// As for [`BenchmarkMatrices::state_matrix`] and [`crate::numeric::eigenvalues`].
    pub fn eigenvalues(&self, v: f64, g: f64) -> Result<Vec<Complex<f64>>, Error> {
        eigenvalues(&self.state_matrix(v, g)?)
    }

    /// The weave speed (the oscillatory pair's real part crosses zero) in `[lo, hi]`, by bisection to
    /// the last bit.
    ///
    /// # Errors
    /// As for [`BenchmarkMatrices::eigenvalues`]; [`Error::NoConvergence`] when `[lo, hi]` brackets no
    /// crossing.
    pub fn weave_speed(&self, g: f64, lo: f64, hi: f64) -> Result<f64, Error> {
        bisect(
            |v| Ok(self.eigenvalues(v, g)?.iter().filter(|z| z.im.abs() > 1e-9).map(|z| z.re).fold(f64::MIN, f64::max)),
            lo,
            hi,
        )
    }

    /// The capsize speed (the real eigenvalue nearest zero crosses it) in `[lo, hi]`.
    ///
    /// # Errors
    /// As for [`BenchmarkMatrices::weave_speed`].
    pub fn capsize_speed(&self, g: f64, lo: f64, hi: f64) -> Result<f64, Error> {
        bisect(
            |v| {
                Ok(self.eigenvalues(v, g)?.iter().filter(|z| z.im.abs() <= 1e-9).map(|z| z.re).fold(f64::MIN, f64::max))
            },
            lo,
            hi,
        )
    }
}
