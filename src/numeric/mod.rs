//! The numeric layer: equations compiled to flat straight-line programs and evaluated fast, with
//! explicit layouts. It knows the symbolic and dynamics layers; nothing below it knows it. Its rooms
//! follow the flow from expressions to numbers:
//!
//! - [`compile`]: expressions to a [`Tape`] (every shared subexpression once, after a sharing pass of
//!   contained sums, Horner steps and common coefficients), its interpreter, forward-mode tangents, and
//!   the number types it runs on ([`Scalar`]: `f64`, [`Dual`], [`HyperDual`]).
//! - [`eval`]: a model's tapes bound to a [`Layout`] and evaluated: [`StateDerivative`] (`x' = [q'; u']`
//!   of any [`crate::dynamics::Eom`], `M u' = f` solved in place, no allocation per call; for a
//!   constrained system Kane's equations in the independent speeds, with projection, residuals and
//!   multipliers), batches, and [`MechanicalSystem`] (an [`crate::integrate::OdeSystem`] with inputs as
//!   functions of time and state, [`DriftControl`], [`Energy`]).
//! - [`emit`]: the same programs as code: Rust source ([`emit_rust`], [`BATCH_LANES`] states side by
//!   side), C99 ([`EmittedC`]), and machine code at run time (cargo feature `jit`).
//! - [`analysis`]: [`Linearizer`] and [`symbolic_linearization`] (`A` and `B` about an operating point,
//!   exact), [`eigenvalues`], [`split_modes`], [`lqr`] and [`care`].

pub mod analysis;
pub mod compile;
pub mod emit;
pub mod eval;

pub use analysis::eigen::eigenvalues;
pub use analysis::linearize::{
    Linearization, Linearizer, Modes, ParameterJacobians, split_modes, symbolic_linearization,
};
pub use analysis::lqr::{Lqr, care, lqr};
pub use compile::hyperdual::HyperDual;
pub use compile::lower::TapeOptions;
pub use compile::scalar::{Dual, Scalar};
pub use compile::tape::{Instr, Tape, Workspace};
pub use emit::c::EmittedC;
#[cfg(feature = "jit")]
pub use emit::jit::{JitFunction, JitOutputs};
pub use emit::rust::{EmitOptions, emit_rust};
pub use emit::rust_batch::BATCH_LANES;
pub use eval::batch::{BatchWorkspace, LANES, Lanes};
pub use eval::constrained::Residuals;
pub use eval::layout::{Layout, ParameterBinder, ParameterKey, Parameters};
pub use eval::outputs::{Outputs, OutputsWorkspace};
pub use eval::recursive::Form;
pub use eval::rhs::{DEFAULT_CONDITION_LIMIT, Evaluated, RhsWorkspace, StateDerivative};
pub use eval::solve::{Factorization, SolveInfo};
pub use eval::system::{DriftControl, Energy, InputFn, MechanicalSystem};
