//! Bodies, loads, models, and the formulations that turn a model into equations of motion: Kane's
//! method, Lagrange's method, and Newton-Euler free-body equations as the independent check.

mod body;
mod composite;
mod constraints;
mod eom;
mod eom_text;
mod generalized;
mod kane;
mod lagrange;
mod load;
mod model;
mod newton_euler;
mod reduced;
pub(crate) mod tree_form;

pub use body::{Body, Particle, RigidBody};
pub use constraints::Constraints;
pub use eom::{Eom, Method};
pub use generalized::{generalized_active_forces, generalized_effective_forces};
pub use kane::{kane, kane_by_bodies};
pub use lagrange::{Gravity, lagrange};
pub use load::Load;
pub(crate) use model::solve_speed_definitions;
pub use model::{BodyKinematics, LoadKinematics, Model, ModelBuilder, SpeedKinematics};
pub use newton_euler::{FreeBodyEquation, FreeBodySystem, NewtonEuler, PreparedFreeBody};
pub use reduced::{
    ConstrainedPartials, SpeedElimination, constrained_partial_velocities, eliminate_dependent_speeds, kane_reduced,
};
