//! The one error type of the crate: every variant names the offending thing and, where there is one, the fix.

use thiserror::Error;

/// Everything that can go wrong with user input, as a typed value (never a panic).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A symbol leaf had no value at evaluation.
    #[error("symbol `{name}` has no value: bind it before evaluating")]
    UnboundSymbol {
        /// The leaf as printed (`x'` for a derivative).
        name: String,
    },
    /// An exact division by zero was asked for.
    #[error("division of `{numerator}` by an exact zero")]
    DivisionByZero {
        /// The numerator as printed.
        numerator: String,
    },
    /// An undefined expression was evaluated.
    #[error("undefined expression: {reason}")]
    Undefined {
        /// Why it is undefined.
        reason: &'static str,
    },
    /// Evaluation produced NaN or an infinity.
    #[error("evaluation gave a non-finite value ({value}) for `{expr}`")]
    NonFinite {
        /// The value.
        value: f64,
        /// The expression as printed (abbreviated).
        expr: String,
    },
    /// A derivative or binding was asked for with respect to something that is not a symbol leaf.
    #[error("`{expr}` is not a symbol or a symbol's time derivative")]
    NotASymbol {
        /// The expression as printed.
        expr: String,
    },
    /// A linear-coefficient extraction met an expression that is not linear in the variable.
    #[error("expression is not linear in `{var}`")]
    NotLinear {
        /// The variable as printed.
        var: String,
    },
    /// A bounded simplification pass hit its limit.
    #[error("{pass} stopped at its limit of {limit} terms")]
    LimitExceeded {
        /// The pass.
        pass: &'static str,
        /// The limit that was hit.
        limit: usize,
    },
    /// A slice or list had the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    LengthMismatch {
        /// What was measured.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
}
