//! Canonicalizing constructors: numbers, symbols, sums, products, powers and functions.
//!
//! They flatten nested sums and products, order operands canonically, fold numbers, and collect like terms
//! (`x + x = 2x`) and like powers (`x*x = x^2`, `x/x = 1`). A number times a single sum distributes
//! (`2*(a + b) = 2a + 2b`), so a sum's coefficient is never hidden. Nothing else is expanded.

use super::expr::{Expr, Func, Node, intern};
use super::number::Number;
use super::order::cmp_expr;
use super::symbol::{MAX_DERIVATIVE_ORDER, Symbol, SymbolKind};

const DIV_ZERO: &str = "division by an exact zero";

impl Expr {
    /// A number.
    pub fn number(n: Number) -> Expr {
        intern(Node::Num(n))
    }
    /// An integer.
    pub fn int(n: i64) -> Expr {
        Expr::number(Number::int(n))
    }
    /// Zero (one shared node for the life of the process: no interning on every call).
    pub fn zero() -> Expr {
        static ZERO: std::sync::LazyLock<Expr> = std::sync::LazyLock::new(|| Expr::int(0));
        ZERO.clone()
    }
    /// One (shared, like [`Expr::zero`]).
    pub fn one() -> Expr {
        static ONE: std::sync::LazyLock<Expr> = std::sync::LazyLock::new(|| Expr::int(1));
        ONE.clone()
    }
    /// The exact rational `num/den` (undefined when `den` is zero).
    pub fn rational(num: i64, den: i64) -> Expr {
        match Number::rational(num, den) {
            Some(n) => Expr::number(n),
            None => Expr::undefined(DIV_ZERO),
        }
    }
    /// A floating constant.
    pub fn float(x: f64) -> Expr {
        Expr::number(Number::float(x))
    }
    /// The undefined value, with the reason evaluation will report.
    pub fn undefined(reason: &'static str) -> Expr {
        intern(Node::Undefined(reason))
    }
    /// A symbol (derivative order zero).
    pub fn symbol(s: &Symbol) -> Expr {
        intern(Node::Sym(s.clone(), 0))
    }
    /// The `order`-th time derivative of a symbol: zero for constants, one for time at order one.
    pub fn symbol_derivative(s: &Symbol, order: u32) -> Expr {
        match (s.kind(), order) {
            (_, 0) => Expr::symbol(s),
            (SymbolKind::Constant, _) => Expr::zero(),
            (SymbolKind::Time, 1) => Expr::one(),
            (SymbolKind::Time, _) => Expr::zero(),
            (_, k) if k > MAX_DERIVATIVE_ORDER => {
                Expr::undefined("a time derivative of order beyond MAX_DERIVATIVE_ORDER (64)")
            }
            _ => intern(Node::Sym(s.clone(), order)),
        }
    }

    /// The sum of any number of expressions, built in one canonical step.
    pub fn sum<'a>(items: impl IntoIterator<Item = &'a Expr>) -> Expr {
        let mut acc = SumBuilder::default();
        for e in items {
            acc.add(e, &Number::ONE);
        }
        acc.finish()
    }

    /// The product of any number of expressions, built in one canonical step.
    pub fn product<'a>(items: impl IntoIterator<Item = &'a Expr>) -> Expr {
        let mut acc = ProductBuilder::default();
        for e in items {
            acc.mul(e);
        }
        acc.finish()
    }

    /// `self + other`.
    pub fn add_expr(&self, other: &Expr) -> Expr {
        if self.is_zero() {
            return other.clone();
        }
        if other.is_zero() {
            return self.clone();
        }
        Expr::sum([self, other])
    }

    /// `self * other`.
    pub fn mul_expr(&self, other: &Expr) -> Expr {
        if self.is_one() {
            return other.clone();
        }
        if other.is_one() {
            return self.clone();
        }
        Expr::product([self, other])
    }

    /// `k * self` for a number `k`.
    pub fn scale(&self, k: &Number) -> Expr {
        if k.is_one() {
            return self.clone();
        }
        let mut acc = SumBuilder::default();
        acc.add(self, k);
        acc.finish()
    }

    /// `-self`.
    pub fn neg(&self) -> Expr {
        self.scale(&Number::MINUS_ONE)
    }

    /// `self - other`.
    pub fn sub_expr(&self, other: &Expr) -> Expr {
        self.add_expr(&other.neg())
    }

    /// `self / other` (undefined when `other` is an exact zero).
    pub fn div_expr(&self, other: &Expr) -> Expr {
        self.mul_expr(&other.pow(&Number::MINUS_ONE))
    }

    /// `self / other`, or an error for an exact zero divisor.
    ///
    /// ```
    /// use symdyn::symbolic::{Expr, Symbol};
    /// let x = Symbol::constant("x").expr();
    /// assert!(x.checked_div(&Expr::zero()).is_err());
    /// assert_eq!(x.checked_div(&x).unwrap(), Expr::one());
    /// ```
    pub fn checked_div(&self, other: &Expr) -> Result<Expr, crate::Error> {
        if other.is_zero() {
            return Err(crate::Error::DivisionByZero { numerator: self.brief(80) });
        }
        Ok(self.div_expr(other))
    }

    /// `self ^ e` for a numeric exponent (integer, rational or float).
    pub fn pow(&self, e: &Number) -> Expr {
        if e.is_zero() && e.is_exact() {
            return if self.is_undefined() { self.clone() } else { Expr::one() };
        }
        if e.is_one() {
            return self.clone();
        }
        match self.node() {
            Node::Undefined(_) => self.clone(),
            Node::Num(n) => pow_number(n, e),
            _ => {
                let mut acc = ProductBuilder::default();
                acc.push(self, e);
                acc.finish()
            }
        }
    }

    /// `self ^ n` for an integer `n`.
    pub fn powi(&self, n: i64) -> Expr {
        self.pow(&Number::int(n))
    }

    /// `self ^ (p/q)`.
    pub fn powr(&self, p: i64, q: i64) -> Expr {
        match Number::rational(p, q) {
            Some(e) => self.pow(&e),
            None => Expr::undefined(DIV_ZERO),
        }
    }

    /// `self ^ e` for an expression exponent: numbers give [`Expr::pow`]; any other exponent is written
    /// `exp(e * ln(self))`.
    pub fn pow_expr(&self, e: &Expr) -> Expr {
        match e.as_number() {
            Some(n) => self.pow(n),
            None => e.mul_expr(&self.ln()).exp(),
        }
    }

    /// Square root, `self ^ (1/2)`.
    pub fn sqrt(&self) -> Expr {
        self.powr(1, 2)
    }

    /// Sine.
    pub fn sin(&self) -> Expr {
        if let Some(n) = self.as_number() {
            if n.is_zero() && n.is_exact() {
                return Expr::zero();
            }
            if !n.is_exact() {
                return Expr::float(n.to_f64().sin());
            }
        }
        match negated_if_negative(self) {
            Some(m) => m.sin().neg(),
            None => fun(Func::Sin, vec![self.clone()]),
        }
    }

    /// Cosine.
    pub fn cos(&self) -> Expr {
        if let Some(n) = self.as_number() {
            if n.is_zero() && n.is_exact() {
                return Expr::one();
            }
            if !n.is_exact() {
                return Expr::float(n.to_f64().cos());
            }
        }
        match negated_if_negative(self) {
            Some(m) => m.cos(),
            None => fun(Func::Cos, vec![self.clone()]),
        }
    }

    /// Tangent.
    pub fn tan(&self) -> Expr {
        if let Some(n) = self.as_number() {
            if n.is_zero() && n.is_exact() {
                return Expr::zero();
            }
            if !n.is_exact() {
                return Expr::float(n.to_f64().tan());
            }
        }
        match negated_if_negative(self) {
            Some(m) => m.tan().neg(),
            None => fun(Func::Tan, vec![self.clone()]),
        }
    }

    /// Natural exponential; `exp(ln(a)) = a`.
    pub fn exp(&self) -> Expr {
        if let Some(n) = self.as_number() {
            if n.is_zero() && n.is_exact() {
                return Expr::one();
            }
            if !n.is_exact() {
                return Expr::float(n.to_f64().exp());
            }
        }
        if let Node::Fun(Func::Ln, args) = self.node() {
            return args[0].clone();
        }
        fun(Func::Exp, vec![self.clone()])
    }

    /// Natural logarithm; `ln(1) = 0`, `ln(exp(a)) = a`, `ln(0)` is undefined.
    pub fn ln(&self) -> Expr {
        if let Some(n) = self.as_number() {
            if n.is_zero() {
                return Expr::undefined("logarithm of zero");
            }
            if n.is_one() {
                return Expr::zero();
            }
            if !n.is_exact() {
                return Expr::float(n.to_f64().ln());
            }
        }
        if let Node::Fun(Func::Exp, args) = self.node() {
            return args[0].clone();
        }
        fun(Func::Ln, vec![self.clone()])
    }

    /// Absolute value.
    pub fn abs(&self) -> Expr {
        if let Some(n) = self.as_number() {
            return Expr::number(if n.is_negative() { n.neg() } else { n.clone() });
        }
        if let Node::Fun(Func::Abs, _) = self.node() {
            return self.clone();
        }
        match negated_if_negative(self) {
            Some(m) => m.abs(),
            None => fun(Func::Abs, vec![self.clone()]),
        }
    }

    /// Sign: -1, 0 or 1.
    pub fn sign(&self) -> Expr {
        if let Some(n) = self.as_number() {
            return Expr::int(if n.is_zero() {
                0
            } else if n.is_negative() {
                -1
            } else {
                1
            });
        }
        match negated_if_negative(self) {
            Some(m) => m.sign().neg(),
            None => fun(Func::Sign, vec![self.clone()]),
        }
    }

    /// Two-argument arctangent `atan2(self, x)` (self is `y`).
    pub fn atan2(&self, x: &Expr) -> Expr {
        if let (Some(y), Some(xn)) = (self.as_number(), x.as_number()) {
            if !y.is_exact() || !xn.is_exact() {
                return Expr::float(y.to_f64().atan2(xn.to_f64()));
            }
            if y.is_zero() && xn.is_zero() {
                return Expr::undefined("atan2(0, 0)");
            }
            if y.is_zero() && !xn.is_negative() {
                return Expr::zero();
            }
        }
        fun(Func::Atan2, vec![self.clone(), x.clone()])
    }

    /// Applies `f` to `args` through the canonicalizing constructor of `f`.
    pub fn apply(f: Func, args: &[Expr]) -> Expr {
        match (f, args) {
            (Func::Sin, [a]) => a.sin(),
            (Func::Cos, [a]) => a.cos(),
            (Func::Tan, [a]) => a.tan(),
            (Func::Exp, [a]) => a.exp(),
            (Func::Ln, [a]) => a.ln(),
            (Func::Abs, [a]) => a.abs(),
            (Func::Sign, [a]) => a.sign(),
            (Func::Atan2, [y, x]) => y.atan2(x),
            _ => Expr::undefined("function applied to the wrong number of arguments"),
        }
    }

    /// Rebuilds this node from new children (`map` gives the new child for each old one) through the
    /// canonical constructors. Returns `self` unchanged when every child maps to itself.
    pub(crate) fn rebuild(&self, mut map: impl FnMut(&Expr) -> Expr) -> Expr {
        match self.node() {
            Node::Add(c, ts) => {
                let new: Vec<Expr> = ts.iter().map(|(t, _)| map(t)).collect();
                if new.iter().zip(ts.iter()).all(|(n, (t, _))| n == t) {
                    return self.clone();
                }
                let mut acc = SumBuilder::with_constant(c.clone());
                for (n, (_, k)) in new.iter().zip(ts.iter()) {
                    acc.add(n, k);
                }
                acc.finish()
            }
            Node::Mul(c, fs) => {
                let new: Vec<Expr> = fs.iter().map(|(b, _)| map(b)).collect();
                if new.iter().zip(fs.iter()).all(|(n, (b, _))| n == b) {
                    return self.clone();
                }
                let mut acc = ProductBuilder::with_coeff(c.clone());
                for (n, (_, k)) in new.iter().zip(fs.iter()) {
                    acc.push(n, k);
                }
                acc.finish()
            }
            Node::Fun(f, args) => {
                let new: Vec<Expr> = args.iter().map(&mut map).collect();
                if new.iter().zip(args.iter()).all(|(n, a)| n == a) {
                    return self.clone();
                }
                Expr::apply(*f, &new)
            }
            _ => self.clone(),
        }
    }

    /// `-self` when `self` reads as negative (a negative number, a product with a negative coefficient,
    /// or a sum whose first term has one); exactly one of `e` and `-e` reads as negative, unless zero.
    pub fn negated_if_negative(&self) -> Option<Expr> {
        negated_if_negative(self)
    }

    /// `(coefficient, rest)` with `self = coefficient * rest` and `rest` free of a numeric coefficient.
    pub fn split_coefficient(&self) -> (Number, Expr) {
        match self.node() {
            Node::Num(n) => (n.clone(), Expr::one()),
            Node::Mul(c, fs) if !c.is_one() => (c.clone(), intern_mul(Number::ONE, fs.to_vec())),
            _ => (Number::ONE, self.clone()),
        }
    }
}

/// If `e` reads as negative (a negative number, a product with a negative coefficient, or a sum whose first
/// term has a negative coefficient), returns `-e`. Exactly one of `e` and `-e` reads as negative (or
/// neither, for zero), which keeps odd and even function rules canonical.
pub(crate) fn negated_if_negative(e: &Expr) -> Option<Expr> {
    let negative = match e.node() {
        Node::Num(n) => n.is_negative(),
        Node::Mul(c, _) => c.is_negative(),
        Node::Add(c, ts) => ts.first().map(|(_, k)| k.is_negative()).unwrap_or(c.is_negative()),
        _ => false,
    };
    negative.then(|| e.neg())
}

fn fun(f: Func, args: Vec<Expr>) -> Expr {
    if let Some(u) = args.iter().find(|a| a.is_undefined()) {
        return u.clone();
    }
    intern(Node::Fun(f, args.into_boxed_slice()))
}

fn intern_mul(c: Number, fs: Vec<(Expr, Number)>) -> Expr {
    if c.is_one() && fs.len() == 1 && fs[0].1.is_one() {
        return fs[0].0.clone();
    }
    if fs.is_empty() {
        return Expr::number(c);
    }
    intern(Node::Mul(c, fs.into_boxed_slice()))
}

/// The most bits an exact power may take (numerator and denominator together).
pub(crate) const MAX_EXACT_POWER_BITS: u64 = 1 << 16;
/// The reason an exact power past [`MAX_EXACT_POWER_BITS`] is undefined.
pub(crate) const POWER_TOO_LARGE: &str = "an exact power of more than 65,536 bits (use a float base)";

fn pow_number(n: &Number, e: &Number) -> Expr {
    if !n.is_exact() || !e.is_exact() {
        return Expr::float(n.to_f64().powf(e.to_f64()));
    }
    if let Some(k) = e.as_i64() {
        // 1^k and (-1)^k for any k, i64::MIN included; 0^k; then a size limit before any big arithmetic.
        if n.is_one() {
            return Expr::one();
        }
        if n.is_minus_one() {
            return if k % 2 == 0 { Expr::one() } else { Expr::int(-1) };
        }
        if n.is_zero() {
            return match k.cmp(&0) {
                std::cmp::Ordering::Less => Expr::undefined(DIV_ZERO),
                std::cmp::Ordering::Equal => Expr::one(),
                std::cmp::Ordering::Greater => Expr::zero(),
            };
        }
        if (n.bit_size() as u128) * (k.unsigned_abs() as u128) > MAX_EXACT_POWER_BITS as u128 {
            return Expr::undefined(POWER_TOO_LARGE);
        }
        return match n.powi(k) {
            Some(v) => Expr::number(v),
            None => Expr::undefined(DIV_ZERO),
        };
    }
    if n.is_zero() {
        return if e.is_negative() { Expr::undefined(DIV_ZERO) } else { Expr::zero() };
    }
    // A rational power p/q: exact when n is a perfect q-th power.
    if let Some((p, q)) = e.as_small_rational()
        && let Ok(q32) = u32::try_from(q)
        && let Some(r) = n.exact_root(q32)
    {
        return pow_number(&r, &Number::int(p));
    }
    if n.is_one() {
        return Expr::one();
    }
    intern(Node::Mul(Number::ONE, vec![(Expr::number(n.clone()), e.clone())].into_boxed_slice()))
}

/// Merges adjacent equal expressions of a sorted list in place, adding their numbers.
fn merge_sorted(v: &mut Vec<(Expr, Number)>) {
    let mut w = 0;
    for i in 0..v.len() {
        if w > 0 && v[w - 1].0 == v[i].0 {
            let k = v[i].1.clone();
            v[w - 1].1 = v[w - 1].1.add(&k);
        } else {
            v.swap(w, i);
            w += 1;
        }
    }
    v.truncate(w);
}

/// Accumulates `constant + sum(k * term)` with terms kept monic, then canonicalizes once.
#[derive(Default)]
pub(crate) struct SumBuilder {
    pub(crate) constant: Number,
    terms: Vec<(Expr, Number)>,
    undefined: Option<Expr>,
}

impl SumBuilder {
    /// A builder starting from the constant `c`.
    pub(crate) fn with_constant(c: Number) -> SumBuilder {
        SumBuilder { constant: c, ..Default::default() }
    }

    /// Adds `k * e`.
    pub(crate) fn add(&mut self, e: &Expr, k: &Number) {
        match e.node() {
            Node::Num(n) => self.constant = self.constant.add(&n.mul(k)),
            Node::Add(c, ts) => {
                self.constant = self.constant.add(&c.mul(k));
                for (t, j) in ts.iter() {
                    self.terms.push((t.clone(), j.mul(k)));
                }
            }
            Node::Mul(c, fs) if !c.is_one() => {
                let rest = intern_mul(Number::ONE, fs.to_vec());
                self.add(&rest, &c.mul(k));
            }
            Node::Undefined(_) => self.undefined = Some(e.clone()),
            _ => self.terms.push((e.clone(), k.clone())),
        }
    }

    pub(crate) fn finish(mut self) -> Expr {
        if let Some(u) = self.undefined {
            return u;
        }
        let mut terms = std::mem::take(&mut self.terms);
        if terms.len() > 1 {
            terms.sort_by(|a, b| cmp_expr(&a.0, &b.0));
        }
        merge_sorted(&mut terms);
        terms.retain(|(_, k)| !k.is_zero());
        let mut merged = terms;
        let c = self.constant;
        match (merged.len(), c.is_zero()) {
            (0, _) => Expr::number(c),
            (1, true) => {
                let (t, k) = merged.pop().expect("one term");
                if k.is_one() {
                    t
                } else {
                    match t.node() {
                        Node::Mul(_, fs) => intern_mul(k, fs.to_vec()),
                        _ => intern_mul(k, vec![(t, Number::ONE)]),
                    }
                }
            }
            _ => intern(Node::Add(c, merged.into_boxed_slice())),
        }
    }
}

/// Accumulates `coeff * prod(base ^ exp)`, then canonicalizes once.
pub(crate) struct ProductBuilder {
    pub(crate) coeff: Number,
    factors: Vec<(Expr, Number)>,
    undefined: Option<Expr>,
    /// The longest run of `factors` pushed from one canonical product (already sorted): `(start, len)`.
    run: (usize, usize),
}

impl Default for ProductBuilder {
    fn default() -> ProductBuilder {
        ProductBuilder { coeff: Number::ONE, factors: Vec::new(), undefined: None, run: (0, 0) }
    }
}

impl ProductBuilder {
    /// A builder starting from the coefficient `c`.
    pub(crate) fn with_coeff(c: Number) -> ProductBuilder {
        ProductBuilder { coeff: c, ..Default::default() }
    }

    /// Multiplies by `e`.
    pub(crate) fn mul(&mut self, e: &Expr) {
        self.push(e, &Number::ONE)
    }

    /// Multiplies by `base ^ exp`; a product raised to an integer distributes over its factors.
    pub(crate) fn push(&mut self, base: &Expr, exp: &Number) {
        match base.node() {
            Node::Undefined(_) => self.undefined = Some(base.clone()),
            Node::Num(n) if exp.is_one() => self.coeff = self.coeff.mul(n),
            Node::Mul(c, fs) if exp.is_integer() => {
                match exp.as_i64().and_then(|k| c.powi(k)) {
                    Some(v) => self.coeff = self.coeff.mul(&v),
                    None => self.undefined = Some(Expr::undefined(DIV_ZERO)),
                }
                let start = self.factors.len();
                for (b, k) in fs.iter() {
                    self.factors.push((b.clone(), k.mul(exp)));
                }
                if fs.len() > self.run.1 {
                    self.run = (start, fs.len());
                }
            }
            // A sum raised to an integer is made monic in its leading term, the leading coefficient going to
            // the product's coefficient: (2a + 2b) c = 2 (a + b) c and (1 - a) c = -(a - 1) c, whatever the
            // order the factors were multiplied in.
            Node::Add(_, ts) if exp.is_integer() && !ts[0].1.is_one() && ts[0].1.is_exact() => {
                let lead = ts[0].1.clone();
                match (lead.recip(), exp.as_i64().and_then(|k| lead.powi(k))) {
                    (Some(inv), Some(lk)) => {
                        self.coeff = self.coeff.mul(&lk);
                        self.factors.push((base.scale(&inv), exp.clone()));
                    }
                    _ => self.factors.push((base.clone(), exp.clone())),
                }
            }
            _ => self.factors.push((base.clone(), exp.clone())),
        }
    }

    pub(crate) fn finish(mut self) -> Expr {
        if let Some(u) = self.undefined {
            return u;
        }
        let mut fs = std::mem::take(&mut self.factors);
        let (start, len) = self.run;
        if len > 16 && fs.len() - len <= 8 {
            // One long canonical product times a few factors (the chain rule's `cos(u) * du`): insert the
            // few into the sorted run by binary search instead of sorting everything, so that an n-deep
            // chain costs O(n log n) comparisons rather than O(n^2) deep ones.
            let mut run: Vec<(Expr, Number)> = fs.drain(start..start + len).collect();
            fs.sort_by(|a, b| cmp_expr(&a.0, &b.0));
            for f in fs.drain(..) {
                let at = run.partition_point(|g| cmp_expr(&g.0, &f.0) == std::cmp::Ordering::Less);
                run.insert(at, f);
            }
            fs = run;
        } else if fs.len() > 1 {
            fs.sort_by(|a, b| cmp_expr(&a.0, &b.0));
        }
        merge_sorted(&mut fs);
        let mut coeff = self.coeff;
        let mut undefined = false;
        fs.retain(|(b, k)| {
            if k.is_zero() && k.is_exact() {
                return false;
            }
            match b.node() {
                // A number to a power folds into the coefficient when the result is exact.
                Node::Num(n) => match pow_number(n, k).node() {
                    Node::Num(v) => {
                        coeff = coeff.mul(v);
                        false
                    }
                    Node::Undefined(_) => {
                        undefined = true;
                        false
                    }
                    _ => true,
                },
                _ => true,
            }
        });
        if undefined {
            return Expr::undefined(DIV_ZERO);
        }
        let out = fs;
        if coeff.is_zero() {
            return Expr::number(coeff);
        }
        // A number times one sum distributes.
        if out.len() == 1 && out[0].1.is_one() && matches!(out[0].0.node(), Node::Add(..)) {
            return out[0].0.scale(&coeff);
        }
        intern_mul(coeff, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sym(n: &str) -> Expr {
        Symbol::constant(n).expr()
    }

    #[test]
    fn sums_flatten_order_and_collect() {
        let (a, b, c) = (sym("a"), sym("b"), sym("c"));
        assert_eq!(a.add_expr(&b).add_expr(&c), a.add_expr(&b.add_expr(&c)));
        assert_eq!(a.add_expr(&b), b.add_expr(&a));
        assert_eq!(a.add_expr(&a), a.scale(&Number::int(2)));
        assert_eq!(a.sub_expr(&a), Expr::zero());
        assert_eq!(a.add_expr(&Expr::int(2)).add_expr(&Expr::int(3)).to_string(), "a + 5");
        assert_eq!(Expr::sum([&a, &b, &a.neg()]), b);
    }

    #[test]
    fn products_flatten_order_and_collect_powers() {
        let (a, b) = (sym("a"), sym("b"));
        assert_eq!(a.mul_expr(&b), b.mul_expr(&a));
        assert_eq!(a.mul_expr(&a), a.powi(2));
        assert_eq!(a.div_expr(&a), Expr::one());
        assert_eq!(a.mul_expr(&Expr::zero()), Expr::zero());
        assert_eq!(a.powi(2).powi(3), a.powi(6));
        assert_eq!(a.mul_expr(&b).powi(2), a.powi(2).mul_expr(&b.powi(2)));
        assert_eq!(a.sqrt().powi(2), a);
        assert_eq!(Expr::int(4).sqrt(), Expr::int(2));
        assert_eq!(Expr::int(2).sqrt().powi(2), Expr::int(2));
        assert_eq!(
            Expr::int(2).mul_expr(&a.add_expr(&b)),
            a.scale(&Number::int(2)).add_expr(&b.scale(&Number::int(2)))
        );
    }

    #[test]
    fn division_by_exact_zero_is_undefined_and_absorbing() {
        let a = sym("a");
        let u = a.div_expr(&Expr::zero());
        assert!(u.is_undefined());
        assert!(u.add_expr(&a).is_undefined());
        assert!(u.sin().is_undefined());
        assert!(Expr::zero().ln().is_undefined());
        assert!(Expr::rational(1, 0).is_undefined());
    }

    #[test]
    fn odd_and_even_functions() {
        let a = sym("a");
        assert_eq!(a.neg().sin(), a.sin().neg());
        assert_eq!(a.neg().cos(), a.cos());
        assert_eq!(a.neg().tan(), a.tan().neg());
        assert_eq!(a.neg().abs(), a.abs());
        let b = sym("b");
        let d = a.sub_expr(&b);
        assert_eq!(d.neg().cos(), d.cos());
        assert_eq!(d.neg().sin(), d.sin().neg());
        assert_eq!(Expr::zero().sin(), Expr::zero());
        assert_eq!(Expr::zero().cos(), Expr::one());
        assert_eq!(a.exp().ln(), a);
        assert_eq!(a.ln().exp(), a);
    }

    #[test]
    fn numbers_fold() {
        assert_eq!(Expr::rational(1, 2).add_expr(&Expr::rational(1, 3)), Expr::rational(5, 6));
        assert_eq!(Expr::int(3).mul_expr(&Expr::rational(1, 3)), Expr::one());
        assert_eq!(Expr::float(0.5).add_expr(&Expr::rational(1, 2)), Expr::float(1.0));
    }
}
