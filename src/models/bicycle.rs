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
//! steer and rear wheel rates independent.

use crate::dynamics::{Body, Model, ModelBuilder};
use crate::kinematics::{Dyadic, Frame, Point, Vector};
use crate::symbolic::{Bindings, Expr, Symbol};

/// The bicycle with its parameter symbols and model.
#[derive(Clone, Debug)]
pub struct Bicycle {
    /// `q_x, q_y, psi, phi, theta, delta, theta_R, theta_F`.
    pub q: Vec<Symbol>,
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

    let rates: Vec<Expr> = q.iter().map(|s| s.dt_n(1)).collect();
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&q)
        .bodies(bodies)
        .gravity(n.z() * p("g"))
        .constants(&parameters)
        .configuration_constraints(&[height])
        .dependent_coordinates(&[q[4].clone()])
        .velocity_constraints(&velocity)
        .dependent_speeds(&[rates[0].clone(), rates[1].clone(), rates[2].clone(), rates[4].clone(), rates[7].clone()])
        .build()
        .expect("the bicycle is a well-formed model");
    Bicycle { q, parameters, n, model }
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
    pub fn upright(&self, v: f64) -> Vec<f64> {
        let mut x = vec![0.0; 16];
        x[8 + 6] = -v / BENCHMARK_PARAMETERS[4];
        x
    }
}
