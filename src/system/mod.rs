//! Mechanisms described by bodies, joints and force elements, built into a
//! [`crate::dynamics::Model`]: the layer above `dynamics` that sympy calls joints, `System`,
//! actuators and pathways.
//!
//! A [`System`] starts from the ground (the Newtonian frame `N`, origin `O`). Bodies are added with
//! their mass and central inertia; each [`Joint`] attaches a child to its parent, creating the child's
//! frame, mass centre, coordinates and speeds; force elements ([`LinearSpring`], [`LinearDamper`],
//! [`DuffingSpring`], [`Actuator`], [`TorqueActuator`], [`CoulombFriction`]) act along a [`Pathway`]
//! or on a joint coordinate; [`Contact`] (Hunt-Crossley with friction) and [`JointLimit`] give
//! the gaps of their onsets and releases ([`System::gaps`]); muscles ([`Musculotendon`], [`FirstOrderActivation`]) add activation
//! states. [`System::build`] gives the model, for Kane's method, Lagrange's and
//! Newton-Euler alike. `docs/joints.md` sets out the conventions.
//!
//! ```
//! use symdyn::dynamics::{Gravity, kane, lagrange};
//! use symdyn::symbolic::Symbol;
//! use symdyn::system::{Inertia, Joint, LinearDamper, LinearSpring, System, xyz};
//! let [m, l, k, c, g] = ["m", "l", "k", "c", "g"].map(Symbol::constant);
//! let mut sys = System::new();
//! let rod = sys.rigid_body("rod", &m, Inertia::principal(0, 0, &m * &l * &l / 12))?;
//! let hinge = sys.join(Joint::pin("hinge", sys.ground(), rod).axis(xyz(0, 0, 1)).child_point(xyz(0, &l / 2, 0)))?;
//! sys.add(&LinearSpring::new(&k, 0, hinge))?.add(&LinearDamper::new(&c, hinge))?;
//! sys.gravity(-(sys.newtonian().y() * &g));
//! let model = sys.build()?;
//! let (ek, el) = (kane(&model)?, lagrange(&model, Gravity::Potential)?);
//! assert_eq!(ek.mass_matrix()[(0, 0)].to_string(), el.mass_matrix()[(0, 0)].to_string());
//! # Ok::<(), symdyn::Error>(())
//! ```

mod body;
mod builder;
mod contact;
mod elements;
mod joints;
mod limits;
mod muscles;
mod pathways;
mod reactions;

pub use body::{BodyId, Inertia};
pub use builder::System;
pub use contact::{Collider, Contact, Friction, HuntCrossley, Plane};
pub use elements::{
    Actuator, Applied, CoulombFriction, DuffingSpring, ForceElement, FrictionSign, LinearDamper, LinearSpring, Site,
    TorqueActuator,
};
pub use joints::{Joint, JointFrame, JointId, JointKind, JointPoint, JointSpeeds};
pub use limits::JointLimit;
pub use muscles::{
    FirstOrderActivation, Musculotendon, fiber_force_length_active, fiber_force_length_passive, fiber_force_velocity,
    tendon_force_length,
};
pub use pathways::Pathway;

use crate::symbolic::Expr;

/// Three measure numbers from anything that converts to expressions: `xyz(0, &l, 0)`.
pub fn xyz(x: impl Into<Expr>, y: impl Into<Expr>, z: impl Into<Expr>) -> [Expr; 3] {
    [x.into(), y.into(), z.into()]
}
