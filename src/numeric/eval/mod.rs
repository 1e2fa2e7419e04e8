//! Evaluating what a model's tapes compute: the [`crate::numeric::Layout`] that binds states, inputs and parameters to
//! tape inputs; the state derivative `x' = [q'; u']` ([`crate::numeric::StateDerivative`]) with its linear solve
//! (`solve`), constraint projection (`constrained`) and batches (`batch`); and the state derivative as
//! an ODE with inputs as functions of time and state ([`crate::numeric::MechanicalSystem`]).

pub(crate) mod batch;
pub(crate) mod constrained;
pub(crate) mod layout;
pub(crate) mod outputs;
pub(crate) mod recursive;
pub(crate) mod rhs;
pub(crate) mod solve;
pub(crate) mod system;
