//! Substitution of symbols or subexpressions by expressions, and free-symbol listing.

use super::expr::{Expr, IdMap, Node};
use super::order::cmp_expr;
use super::traverse::{postorder, rewrite};

impl Expr {
    /// Replaces every occurrence of each `from` node by its `to` expression, simultaneously, and rebuilds
    /// canonically. A `from` may be any node (a symbol, a derivative leaf such as `x'`, or a subexpression);
    /// since expressions are canonical and shared, a subexpression matches where that same node occurs
    /// (`a + b` does not match inside the flattened sum `a + b + c`).
    ///
    /// ```
    /// use symdyn::symbolic::{Expr, Symbol};
    /// let x = Symbol::coordinate("x");
    /// let e = x.expr().sin() * x.dt_n(1);
    /// let r = e.subs(&[(x.expr(), Expr::zero())]);
    /// assert_eq!(r, Expr::zero());
    /// ```
    pub fn subs(&self, pairs: &[(Expr, Expr)]) -> Expr {
        subs_many(std::slice::from_ref(self), pairs).pop().expect("one result")
    }

    /// The distinct symbol leaves (symbols and their derivatives) in canonical order.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let (a, x) = (Symbol::constant("a"), Symbol::coordinate("x"));
    /// let e = a.expr() * x.dt_n(1) + x.expr().cos();
    /// let names: Vec<String> = e.free_symbols().iter().map(|s| s.to_string()).collect();
    /// assert_eq!(names, ["a", "x", "x'"]);
    /// ```
    pub fn free_symbols(&self) -> Vec<Expr> {
        free_symbols_many(std::slice::from_ref(self))
    }

    /// True when `leaf` (a symbol or derivative leaf) occurs in the expression.
    pub fn contains(&self, leaf: &Expr) -> bool {
        match leaf.as_symbol() {
            Some((s, k)) => self.may_contain(s, k) && postorder(&[self], |e| e.may_contain(s, k)).contains(leaf),
            None => postorder(&[self], |_| true).contains(leaf),
        }
    }
}

/// Substitutes in several expressions at once, sharing the work.
pub fn subs_many(exprs: &[Expr], pairs: &[(Expr, Expr)]) -> Vec<Expr> {
    let table: IdMap<Expr> = pairs.iter().map(|(f, t)| (f.id(), t.clone())).collect();
    let roots: Vec<&Expr> = exprs.iter().collect();
    rewrite(&roots, |e| table.get(&e.id()).cloned())
}

/// The distinct symbol leaves of several expressions, in canonical order.
pub fn free_symbols_many(exprs: &[Expr]) -> Vec<Expr> {
    let roots: Vec<&Expr> = exprs.iter().collect();
    let mut leaves: Vec<Expr> =
        postorder(&roots, |_| true).into_iter().filter(|e| matches!(e.node(), Node::Sym(..))).collect();
    leaves.sort_by(cmp_expr);
    leaves
}
