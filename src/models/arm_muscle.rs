//! A forearm (uniform rod) hinged at the elbow, lifted by a biceps: one musculotendon (De Groote's
//! curves, rigid tendon, fibre damping) from a point above the elbow on the upper arm to a point on
//! the forearm, with first-order activation dynamics, under gravity `-g n_y`. The activation is a
//! state beside the elbow's angle and speed, driven by the excitation input `e_biceps`. With a
//! realistic activation time constant (10 ms) it is a stiff model: its activation and fibre time
//! scales are milliseconds where the arm moves over tenths of a second.

use crate::Error;
use crate::dynamics::Model;
use crate::symbolic::{Bindings, Symbol};
use crate::system::{FirstOrderActivation, Inertia, Joint, JointId, Musculotendon, Pathway, System, xyz};

/// The arm with its symbols, system and model.
#[derive(Clone, Debug)]
pub struct ArmMuscle {
    /// Forearm mass, length, gravity, the muscle origin's height above the elbow, and the insertion's
    /// distance from the elbow along the forearm.
    pub m: Symbol,
    /// Forearm length.
    pub l: Symbol,
    /// Gravitational acceleration.
    pub g: Symbol,
    /// Height of the muscle's origin above the elbow.
    pub h: Symbol,
    /// Distance of the insertion from the elbow.
    pub d: Symbol,
    /// Maximal isometric force, optimal fibre length, tendon slack length, maximal fibre velocity.
    pub muscle: [Symbol; 4],
    /// The activation dynamics (`activation.tau_a` is its activation time constant).
    pub activation: FirstOrderActivation,
    /// The elbow.
    pub elbow: JointId,
    /// The system (its pathways hold the biceps and its tension).
    pub system: System,
    /// The model.
    pub model: Model,
}

/// Builds the arm with activation time constant `tau_a` (seconds; De Groote's is 0.015) and fibre
/// damping `beta` (0.1 by default in [`Musculotendon`]).
///
/// ```
/// let arm = symdyn::models::arm_muscle(0.010, 0.1)?;
/// let rhs = symdyn::numeric::StateDerivative::new(&symdyn::dynamics::kane(&arm.model)?)?;
/// // The activation is a first-order state, among the coordinates.
/// assert_eq!(rhs.layout().state_names(), ["q_elbow", "a_biceps", "u_elbow"]);
/// # Ok::<(), symdyn::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidElement`] for a time constant or damping that is not a finite positive (or, for
/// the damping, non-negative) number.
pub fn arm_muscle(tau_a: f64, beta: f64) -> Result<ArmMuscle, Error> {
    let [m, l, g, h, d] = ["m", "l", "g", "h", "d"].map(Symbol::constant);
    let muscle = ["F_max", "l_M_opt", "l_T_slack", "v_M_max"].map(Symbol::constant);
    let [f_max, l_opt, l_slack, v_max] = muscle.clone();
    let mut sys = System::new();
    let rod = &m * &l * &l / 12;
    let forearm = sys.rigid_body("forearm", &m, Inertia::principal(0, rod.clone(), rod))?;
    let elbow =
        sys.join(Joint::pin("elbow", sys.ground(), forearm).axis(xyz(0, 0, 1)).child_point(xyz(-&l / 2, 0, 0)))?;
    let origin = sys.origin().locate("origin", sys.newtonian().y() * &h);
    let insertion = sys.point(forearm, "insertion", xyz(&d - &l / 2, 0, 0))?;
    let mut activation = FirstOrderActivation::de_groote_2016("biceps");
    activation.tau_a = tau_a.into();
    let path = Pathway::linear(&origin, &insertion)?;
    let biceps = Musculotendon::new(path, activation.activation.expr(), &f_max, &l_opt, &l_slack)
        .max_fiber_velocity(&v_max)
        .fiber_damping(beta);
    sys.add(&biceps)?;
    activation.add_to(&mut sys)?;
    let down = -(sys.newtonian().y() * &g);
    sys.gravity(down);
    let model = sys.build()?;
    Ok(ArmMuscle { m, l, g, h, d, muscle, activation, elbow, system: sys, model })
}

impl ArmMuscle {
    /// The example's values: a 1.5 kg, 0.3 m forearm; the origin 0.3 m above the elbow, the insertion
    /// 0.05 m from it; 500 N, 0.1 m optimal fibre, 0.2 m tendon slack, 1 m/s maximal fibre velocity.
    pub fn parameters(&self) -> Bindings {
        let mut b = Bindings::new();
        let [f_max, l_opt, l_slack, v_max] = &self.muscle;
        for (s, v) in [
            (&self.m, 1.5),
            (&self.l, 0.3),
            (&self.g, 9.81),
            (&self.h, 0.3),
            (&self.d, 0.05),
            (f_max, 500.0),
            (l_opt, 0.1),
            (l_slack, 0.2),
            (v_max, 1.0),
        ] {
            b.set(s, v);
        }
        b
    }
}
