//! Partial derivatives with respect to a symbol leaf, and total time derivatives.
//!
//! Both are memoized over shared nodes (one derivative per distinct node), and skip subexpressions that
//! cannot contain the variable (a per-node bloom filter of the leaves below it).

use super::construct::{ProductBuilder, SumBuilder};
use super::expr::{Expr, Func, IdMap, Node};
use super::number::Number;
use super::symbol::Symbol;
use super::traverse::map_dag;
use crate::Error;

impl Expr {
    /// The partial derivative with respect to `var`, which must be a symbol or a symbol's time derivative
    /// (`x`, `x'`, `m_A`, ...).
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let theta = Symbol::coordinate("theta");
    /// let l = Symbol::constant("L").expr();
    /// let e = &l * theta.expr().sin() * theta.dt_n(1);
    /// assert_eq!(e.diff(&theta.expr()).unwrap().to_string(), "L*cos(theta)*theta'");
    /// assert_eq!(e.diff(&theta.dt_n(1)).unwrap().to_string(), "L*sin(theta)");
    /// assert!(e.diff(&(&l + 1)).is_err());
    /// ```
    ///
    /// # Errors
    /// [`Error::NotASymbol`] when `var` is not a symbol leaf.
    pub fn diff(&self, var: &Expr) -> Result<Expr, Error> {
        match var.as_symbol() {
            Some((s, k)) => Ok(self.diff_symbol(s, k)),
            None => Err(Error::NotASymbol { expr: var.brief(80) }),
        }
    }

    /// The partial derivative with respect to the `order`-th time derivative of `s`.
    pub fn diff_symbol(&self, s: &Symbol, order: u32) -> Expr {
        diff_many(std::slice::from_ref(self), s, order).pop().expect("one result")
    }

    /// The total time derivative: coordinates, speeds and inputs gain one order (`x -> x'`), constants give
    /// zero, time gives one, and the chain rule goes through every function.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let x = Symbol::coordinate("x");
    /// let e = x.expr().sin();
    /// assert_eq!(e.dt().to_string(), "cos(x)*x'");
    /// assert_eq!(e.dt().dt().to_string(), "-sin(x)*x'^2 + cos(x)*x''");
    /// ```
    pub fn dt(&self) -> Expr {
        dt_many(std::slice::from_ref(self)).pop().expect("one result")
    }
}

/// Partial derivatives of several expressions with respect to one leaf, sharing one memo.
pub fn diff_many(exprs: &[Expr], s: &Symbol, order: u32) -> Vec<Expr> {
    let roots: Vec<&Expr> = exprs.iter().collect();
    let memo = map_dag(
        &roots,
        |e| match e.node() {
            Node::Undefined(_) => Some(e.clone()),
            _ if !e.may_contain(s, order) => Some(Expr::zero()),
            Node::Sym(t, k) => Some(if t == s && *k == order { Expr::one() } else { Expr::zero() }),
            Node::Num(_) => Some(Expr::zero()),
            _ => None,
        },
        chain_rule,
    );
    exprs.iter().map(|e| memo[&e.id()].clone()).collect()
}

/// Total time derivatives of several expressions, sharing one memo.
pub fn dt_many(exprs: &[Expr]) -> Vec<Expr> {
    let roots: Vec<&Expr> = exprs.iter().collect();
    let memo = map_dag(
        &roots,
        |e| match e.node() {
            Node::Undefined(_) => Some(e.clone()),
            _ if !e.is_time_dependent() => Some(Expr::zero()),
            Node::Sym(s, k) => Some(Expr::symbol_derivative(s, k.saturating_add(1))),
            Node::Num(_) => Some(Expr::zero()),
            _ => None,
        },
        chain_rule,
    );
    exprs.iter().map(|e| memo[&e.id()].clone()).collect()
}

/// The derivative of a composite node from the derivatives of its children (in `memo`).
/// The partial derivatives of the scalar `e` with respect to each of `vars` (symbol leaves), in one
/// reverse pass over the DAG: each node's adjoint (the derivative of `e` with respect to it) is formed
/// once and handed to its children, so the derivatives share their common factors where a forward pass
/// per variable forms each again. `None` where `e` holds an undefined value, or a variable is not a
/// leaf: then differentiate per variable.
///
/// ```
/// use symdyn::symbolic::{Symbol, gradient};
/// let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
/// let e = &x * &x * y.sin();
/// let g = gradient(&e, &[x.clone(), y.clone()]).unwrap();
/// assert_eq!(g[0], e.diff(&x).unwrap());
/// assert!(g[1].is_equivalent(&e.diff(&y).unwrap()).unwrap());
/// ```
pub fn gradient(e: &Expr, vars: &[Expr]) -> Option<Vec<Expr>> {
    let leaves: Vec<(&Symbol, u32)> = vars.iter().map(Expr::as_symbol).collect::<Option<_>>()?;
    let may = |x: &Expr| leaves.iter().any(|(s, k)| x.may_contain(s, *k));
    let order = super::traverse::postorder(&[e], may);
    if order.iter().any(Expr::is_undefined) {
        return None;
    }
    let mut adjoint: IdMap<Vec<Expr>> = IdMap::default();
    adjoint.insert(e.id(), vec![Expr::one()]);
    let mut found: IdMap<Expr> = IdMap::default();
    for node in order.iter().rev() {
        let Some(parts) = adjoint.remove(&node.id()) else { continue };
        let a = Expr::sum(&parts);
        if a.is_zero() {
            continue;
        }
        let mut give = |child: &Expr, local: Expr| {
            if may(child) && !local.is_zero() {
                adjoint.entry(child.id()).or_default().push(a.mul_expr(&local));
            }
        };
        match node.node() {
            Node::Sym(..) => {
                found.insert(node.id(), a);
            }
            Node::Add(_, ts) => {
                for (t, k) in ts.iter() {
                    give(t, Expr::number(k.clone()));
                }
            }
            Node::Mul(c, fs) => {
                for (i, (b, _)) in fs.iter().enumerate() {
                    if may(b) {
                        give(b, factor_partial(c, fs, i).finish());
                    }
                }
            }
            Node::Fun(f, args) => match f {
                Func::Atan2 => {
                    // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
                    let (y, x) = (&args[0], &args[1]);
                    let den = x.powi(2).add_expr(&y.powi(2));
                    give(y, x.div_expr(&den));
                    give(x, y.neg().div_expr(&den));
                }
                _ => {
                    let a0 = &args[0];
                    let outer = outer_derivative(*f, a0, node).unwrap_or_else(Expr::zero);
                    give(a0, outer);
                }
            },
            _ => {}
        }
    }
    Some(vars.iter().map(|v| found.get(&v.id()).cloned().unwrap_or_else(Expr::zero)).collect())
}

/// `d (c prod b_j^k_j) / d b_i`, as a product still open for more factors.
fn factor_partial(c: &Number, fs: &[(Expr, Number)], i: usize) -> ProductBuilder {
    let (b, k) = &fs[i];
    let mut p = ProductBuilder::with_coeff(c.mul(k));
    for (j, (bj, kj)) in fs.iter().enumerate() {
        if j != i {
            p.push(bj, kj);
        }
    }
    p.push(b, &k.add(&Number::MINUS_ONE));
    p
}

/// The derivative of a one-argument function `f` at `a` (`node` is `f(a)` itself); `None` for
/// `atan2`, whose two arguments each have their own.
fn outer_derivative(f: Func, a: &Expr, node: &Expr) -> Option<Expr> {
    Some(match f {
        Func::Sin => a.cos(),
        Func::Cos => a.sin().neg(),
        Func::Tan => Expr::one().add_expr(&a.tan().powi(2)),
        Func::Exp => node.clone(),
        Func::Ln => a.powi(-1),
        Func::Abs => a.sign(),
        Func::Sign => Expr::zero(),
        Func::Atan2 => return None,
    })
}

fn chain_rule(e: &Expr, memo: &IdMap<Expr>) -> Expr {
    let d = |c: &Expr| memo[&c.id()].clone();
    match e.node() {
        Node::Add(_, ts) => {
            let mut acc = SumBuilder::default();
            for (t, k) in ts.iter() {
                acc.add(&d(t), k);
            }
            acc.finish()
        }
        Node::Mul(c, fs) => {
            let mut acc = SumBuilder::default();
            for (i, (b, _)) in fs.iter().enumerate() {
                let db = d(b);
                if db.is_zero() {
                    continue;
                }
                let mut p = factor_partial(c, fs, i);
                p.mul(&db);
                acc.add(&p.finish(), &Number::ONE);
            }
            acc.finish()
        }
        Node::Fun(f, args) => {
            let a = &args[0];
            let da = d(a);
            let Some(outer) = outer_derivative(*f, a, e) else {
                // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
                let (y, x) = (&args[0], &args[1]);
                let (dy, dx) = (d(y), d(x));
                let num = x.mul_expr(&dy).sub_expr(&y.mul_expr(&dx));
                let den = x.powi(2).add_expr(&y.powi(2));
                return num.div_expr(&den);
            };
            if da.is_zero() { Expr::zero() } else { outer.mul_expr(&da) }
        }
        _ => Expr::zero(),
    }
}
