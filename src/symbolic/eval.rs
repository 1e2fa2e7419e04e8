//! Evaluation to `f64` with an explicit binding of every symbol leaf.
//!
//! [`Evaluator`] flattens a set of expressions into a list of operations, children before parents and
//! every shared node once, so repeated evaluation at many points costs one pass over the distinct nodes.
//! [`Expr::eval`] is the one-shot form.

use super::expr::{Expr, Func, Node};
use super::symbol::Symbol;
use super::traverse::postorder;
use crate::Error;
use std::collections::HashMap;

/// Values for symbol leaves: a symbol at a derivative order (`x` and `x'` are bound separately).
///
/// ```
/// use symdyn::symbolic::{Bindings, Symbol};
/// let x = Symbol::coordinate("x");
/// let mut b = Bindings::new();
/// b.set(&x, 0.5).set_derivative(&x, 1, 2.0);
/// let e = x.expr() * x.dt_n(1);
/// assert_eq!(e.eval(&b).unwrap(), 1.0);
/// ```
#[derive(Clone, Debug, Default)]
pub struct Bindings {
    values: HashMap<(u64, u32), f64>,
}

impl Bindings {
    /// No bindings.
    pub fn new() -> Bindings {
        Bindings::default()
    }
    /// Binds `s` (order zero).
    pub fn set(&mut self, s: &Symbol, v: f64) -> &mut Bindings {
        self.set_derivative(s, 0, v)
    }
    /// Binds the `order`-th time derivative of `s`.
    pub fn set_derivative(&mut self, s: &Symbol, order: u32, v: f64) -> &mut Bindings {
        self.values.insert((s.id(), order), v);
        self
    }
    /// Binds a leaf expression (a symbol or a symbol's derivative).
    ///
    /// # Errors
    /// [`Error::NotASymbol`] when `leaf` is not a symbol leaf.
    pub fn set_leaf(&mut self, leaf: &Expr, v: f64) -> Result<&mut Bindings, Error> {
        match leaf.as_symbol() {
            Some((s, k)) => Ok(self.set_derivative(s, k, v)),
            None => Err(Error::NotASymbol { expr: leaf.brief(80) }),
        }
    }
    /// The value bound to the `order`-th derivative of `s`, if any.
    pub fn get(&self, s: &Symbol, order: u32) -> Option<f64> {
        self.values.get(&(s.id(), order)).copied()
    }
}

#[derive(Clone, Debug)]
enum Op {
    Const(f64),
    Leaf(usize),
    Add(f64, Vec<(usize, f64)>),
    Mul(f64, Vec<(usize, Pw)>),
    Fun(Func, usize, usize),
    Undefined(&'static str),
}

#[derive(Clone, Copy, Debug)]
enum Pw {
    Int(i32),
    Half,
    Real(f64),
}

/// A set of expressions prepared for repeated evaluation.
///
/// ```
/// use symdyn::symbolic::{Bindings, Evaluator, Symbol};
/// let (a, x) = (Symbol::constant("a"), Symbol::coordinate("x"));
/// let ev = Evaluator::new(&[a.expr() * x.expr().sin(), a.expr().powi(2)]);
/// let mut b = Bindings::new();
/// b.set(&a, 2.0).set(&x, 0.0);
/// assert_eq!(ev.eval(&b).unwrap(), vec![0.0, 4.0]);
/// ```
#[derive(Clone, Debug)]
pub struct Evaluator {
    ops: Vec<Op>,
    leaves: Vec<Expr>,
    outputs: Vec<usize>,
    roots: Vec<Expr>,
}

impl Evaluator {
    /// Values for its leaves at a generic point (spread over `[0.31, 0.84)` by the golden ratio,
    /// moved by `shift`): where an identity that holds only by accident is unlikely to hold.
    pub(crate) fn generic_point(&self, shift: f64) -> Vec<f64> {
        (0..self.leaves().len()).map(|i| 0.31 + shift + 0.53 * ((i as f64 + 1.0) * 0.618_033_988_75).fract()).collect()
    }

    /// Prepares `roots` for evaluation.
    pub fn new(roots: &[Expr]) -> Evaluator {
        let refs: Vec<&Expr> = roots.iter().collect();
        let order = postorder(&refs, |_| true);
        let mut slot: super::expr::IdMap<usize> = super::expr::IdMap::default();
        let mut ops = Vec::with_capacity(order.len());
        let mut leaves = Vec::new();
        for e in &order {
            let s = |c: &Expr| slot[&c.id()];
            let op = match e.node() {
                Node::Num(n) => Op::Const(n.to_f64()),
                Node::Sym(..) => {
                    leaves.push(e.clone());
                    Op::Leaf(leaves.len() - 1)
                }
                Node::Add(c, ts) => Op::Add(c.to_f64(), ts.iter().map(|(t, k)| (s(t), k.to_f64())).collect()),
                Node::Mul(c, fs) => Op::Mul(
                    c.to_f64(),
                    fs.iter()
                        .map(|(b, k)| {
                            let p = match (k.as_i64(), k.as_small_rational()) {
                                (Some(i), _) if i.unsigned_abs() < i32::MAX as u64 => Pw::Int(i as i32),
                                (_, Some((1, 2))) => Pw::Half,
                                _ => Pw::Real(k.to_f64()),
                            };
                            (s(b), p)
                        })
                        .collect(),
                ),
                Node::Fun(f, args) => Op::Fun(*f, s(&args[0]), args.get(1).map(s).unwrap_or(0)),
                Node::Undefined(r) => Op::Undefined(r),
            };
            slot.insert(e.id(), ops.len());
            ops.push(op);
        }
        let outputs = roots.iter().map(|r| slot[&r.id()]).collect();
        Evaluator { ops, leaves, outputs, roots: roots.to_vec() }
    }

    /// The symbol leaves the expressions depend on, in the order [`Evaluator::eval_leaves`] takes them.
    pub fn leaves(&self) -> &[Expr] {
        &self.leaves
    }

    /// The number of distinct operations.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// True when there is nothing to evaluate.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Evaluates with every leaf taken from `bindings`.
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] naming the first leaf without a value; [`Error::Undefined`] when an
    /// expression is undefined; [`Error::NonFinite`] when a result is NaN or infinite.
    pub fn eval(&self, bindings: &Bindings) -> Result<Vec<f64>, Error> {
        let mut values = Vec::with_capacity(self.leaves.len());
        for l in &self.leaves {
            let (s, k) = l.as_symbol().expect("leaves are symbols");
            match bindings.get(s, k) {
                Some(v) => values.push(v),
                None => return Err(Error::UnboundSymbol { name: l.to_string() }),
            }
        }
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_leaves(&values, &mut out)?;
        Ok(out)
    }

    /// Evaluates with the leaf values given in the order of [`Evaluator::leaves`], writing into `out`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for wrong slice lengths, and the errors of [`Evaluator::eval`].
    pub fn eval_leaves(&self, leaf_values: &[f64], out: &mut [f64]) -> Result<(), Error> {
        if leaf_values.len() != self.leaves.len() {
            return Err(Error::LengthMismatch {
                what: "leaf values",
                expected: self.leaves.len(),
                got: leaf_values.len(),
            });
        }
        if out.len() != self.outputs.len() {
            return Err(Error::LengthMismatch { what: "outputs", expected: self.outputs.len(), got: out.len() });
        }
        let mut v = vec![0.0f64; self.ops.len()];
        for (i, op) in self.ops.iter().enumerate() {
            v[i] = match op {
                Op::Const(c) => *c,
                Op::Leaf(j) => leaf_values[*j],
                Op::Add(c, ts) => ts.iter().fold(*c, |acc, (j, k)| acc + k * v[*j]),
                Op::Mul(c, fs) => fs.iter().fold(*c, |acc, (j, p)| {
                    acc * match p {
                        Pw::Int(1) => v[*j],
                        Pw::Int(n) => v[*j].powi(*n),
                        Pw::Half => v[*j].sqrt(),
                        Pw::Real(r) => v[*j].powf(*r),
                    }
                }),
                Op::Fun(f, a, b) => apply(*f, v[*a], v[*b]),
                Op::Undefined(reason) => return Err(Error::Undefined { reason }),
            };
        }
        for (k, (o, &slot)) in out.iter_mut().zip(&self.outputs).enumerate() {
            *o = v[slot];
            if !o.is_finite() {
                return Err(Error::NonFinite { value: *o, expr: self.roots[k].brief(80) });
            }
        }
        Ok(())
    }
}

pub(crate) fn apply(f: Func, a: f64, b: f64) -> f64 {
    match f {
        Func::Sin => a.sin(),
        Func::Cos => a.cos(),
        Func::Tan => a.tan(),
        Func::Exp => a.exp(),
        Func::Ln => a.ln(),
        Func::Abs => a.abs(),
        Func::Sign => sign(a),
        Func::Atan2 => a.atan2(b),
    }
}

/// The sign function of [`Func::Sign`]: -1, 0 or 1, and NaN for NaN (`f64::signum` gives 1 for 0).
pub(crate) fn sign(a: f64) -> f64 {
    if a > 0.0 {
        1.0
    } else if a < 0.0 {
        -1.0
    } else if a == 0.0 {
        0.0
    } else {
        f64::NAN
    }
}

impl Expr {
    /// Evaluates to `f64` with every leaf taken from `bindings`.
    ///
    /// ```
    /// use symdyn::{Error, symbolic::{Bindings, Symbol}};
    /// let (a, b) = (Symbol::constant("a"), Symbol::constant("b"));
    /// let e = a.expr() + b.expr();
    /// let mut vals = Bindings::new();
    /// vals.set(&a, 1.0);
    /// assert!(matches!(e.eval(&vals), Err(Error::UnboundSymbol { name }) if name == "b"));
    /// ```
    ///
    /// # Errors
    /// See [`Evaluator::eval`].
    pub fn eval(&self, bindings: &Bindings) -> Result<f64, Error> {
        Ok(Evaluator::new(std::slice::from_ref(self)).eval(bindings)?[0])
    }
}
