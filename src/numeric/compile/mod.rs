//! Compiling expressions to tapes: the [`Tape`] (a flat instruction list and its interpreter), the passes
//! that build one from expressions (`lower`: sharing and Horner steps; `direct`: a node per subexpression),
//! forward-mode derivatives of a tape (`tangent`), and the number types a tape runs on ([`crate::numeric::Scalar`]: `f64`,
//! [`crate::numeric::Dual`], [`crate::numeric::HyperDual`]).
//!
//! The passes build a tape through `tape::Builder`, which knows no pass; the entry point that runs them,
//! [`Tape::compile`], lives here, so `tape` does not depend on the passes that use it.

pub(crate) mod direct;
pub(crate) mod hyperdual;
pub(crate) mod lower;
pub(crate) mod scalar;
pub(crate) mod tangent;
pub(crate) mod tape;

use crate::Error;
use crate::symbolic::Expr;
pub use hyperdual::HyperDual;
pub use lower::TapeOptions;
pub use scalar::{Dual, Scalar};
pub use tape::{Instr, Tape, Workspace};

impl Tape {
    /// Compiles `roots` to a tape whose inputs are the symbol leaves `leaves`, in that order.
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] for a leaf of `roots` that is not in `leaves`; [`Error::NotASymbol`] when
    /// an entry of `leaves` is not a symbol leaf; [`Error::Undefined`] for an undefined expression.
    pub fn compile(roots: &[Expr], leaves: &[Expr]) -> Result<Tape, Error> {
        Tape::compile_with(roots, leaves, &lower::TapeOptions::default())
    }

    /// [`Tape::compile`] with explicit [`TapeOptions`].
    ///
    /// # Errors
    /// As for [`Tape::compile`].
    pub fn compile_with(roots: &[Expr], leaves: &[Expr], options: &lower::TapeOptions) -> Result<Tape, Error> {
        if let Some(bad) = leaves.iter().find(|l| l.as_symbol().is_none()) {
            return Err(Error::NotASymbol { expr: bad.to_string() });
        }
        let resolve =
            |e: &Expr| leaves.iter().position(|l| l == e).ok_or_else(|| Error::UnboundSymbol { name: e.to_string() });
        lower::lower(roots, leaves.len(), &resolve, options)
    }
}
