//! The scalar layer: symbols, canonical shared expressions, calculus, substitution, evaluation,
//! simplification and printing. It knows nothing of frames or bodies.
//!
//! ```
//! use symdyn::symbolic::{Bindings, Symbol};
//! let theta = Symbol::coordinate("theta");
//! let (m, l, g) = (Symbol::constant("m"), Symbol::constant("L"), Symbol::constant("g"));
//! // Potential energy of a pendulum, its derivative, and a value.
//! let v = m.expr() * g.expr() * l.expr() * theta.expr().cos();
//! let dv = v.diff(&theta.expr()).unwrap();
//! assert_eq!(dv.to_string(), "-g*L*m*sin(theta)");
//! let mut b = Bindings::new();
//! b.set(&m, 1.0).set(&g, 9.8).set(&l, 0.5).set(&theta, 0.0);
//! assert_eq!(v.eval(&b).unwrap(), 4.9);
//! ```

mod construct;
mod diff;
mod eval;
mod expr;
mod linear;
mod linsolve;
mod number;
mod ops;
mod order;
pub(crate) mod print;
mod simplify;
mod subs;
mod symbol;
mod traverse;
pub use traverse::postorder;

pub use diff::{diff_many, dt_many, gradient};
pub(crate) use eval::sign;
pub use eval::{Bindings, Evaluator};
pub use expr::{Expr, Func, Node, interned_count, interned_slots};
pub use linear::linear_decompose;
pub use linsolve::solve_linear;
pub(crate) use linsolve::solve_linear_detailed;
pub use number::Number;
pub use order::cmp_expr;
pub use print::{format_matrix, format_number};
pub use simplify::Limits;
pub use subs::{free_symbols_many, subs_many};
pub use symbol::{MAX_DERIVATIVE_ORDER, Symbol, SymbolKind};
