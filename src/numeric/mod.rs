//! The numeric layer: equations compiled to flat straight-line programs and evaluated fast, with
//! explicit layouts. It knows the symbolic and dynamics layers; nothing below it knows it.
//!
//! - [`Layout`]: where each state, input and parameter sits; [`Parameters`] are bound by name or symbol.
//! - [`Tape`]: any list of expressions as one instruction list, every shared subexpression once, after a
//!   sharing pass (contained sums, Horner steps, common coefficients) that keeps flattened sums cheap.
//! - [`StateDerivative`]: `x' = [q'; u']` of any [`crate::dynamics::Eom`], `M u' = f` solved in place,
//!   no allocation per call, generic over [`Scalar`] (`f64` and [`Dual`]); for a constrained system
//!   Kane's equations in the independent speeds, with projection onto the constraints, residuals and
//!   multipliers.
//! - [`emit_rust`]: the same program as Rust source to include in another crate
//!   ([`StateDerivative::emit_rust_batch`]: for [`BATCH_LANES`] states side by side);
//!   [`StateDerivative::emit_c`]: as C99 ([`EmittedC`], a header and a source) for a controller.
//! - `jit` (cargo feature `jit`): the same program compiled to machine code at run time by Cranelift.
//! - [`MechanicalSystem`]: the state derivative as an [`crate::integrate::OdeSystem`] with inputs as
//!   functions of time and state and [`DriftControl`] for constraints; [`Energy`]: the model's energy
//!   along a trajectory.
//! - [`Linearizer`] and [`symbolic_linearization`]: `A` and `B` about an operating point, exact;
//!   [`eigenvalues`], [`split_modes`]; [`lqr`] and [`care`]: the Riccati equation and the LQR gain.

mod batch;
mod constrained;
mod direct;
mod eigen;
mod emit;
mod emit_batch;
mod emit_c;
mod hyperdual;
#[cfg(feature = "jit")]
mod jit;
mod layout;
mod linearize;
mod lower;
mod lqr;
mod rhs;
mod scalar;
mod solve;
mod system;
mod tangent;
mod tape;

pub use batch::{BatchWorkspace, LANES, Lanes};
pub use constrained::Residuals;
pub use eigen::eigenvalues;
pub use emit::{EmitOptions, emit_rust};
pub use emit_batch::BATCH_LANES;
pub use emit_c::EmittedC;
pub use hyperdual::HyperDual;
#[cfg(feature = "jit")]
pub use jit::JitFunction;
pub use layout::{Layout, ParameterBinder, ParameterKey, Parameters};
pub use linearize::{Linearization, Linearizer, Modes, ParameterJacobians, split_modes, symbolic_linearization};
pub use lower::TapeOptions;
pub use lqr::{Lqr, care, lqr};
pub use rhs::{DEFAULT_CONDITION_LIMIT, Evaluated, RhsWorkspace, StateDerivative};
pub use scalar::{Dual, Scalar};
pub use solve::{Factorization, SolveInfo};
pub use system::{DriftControl, Energy, InputFn, MechanicalSystem};
pub use tape::{Instr, Tape, Workspace};
