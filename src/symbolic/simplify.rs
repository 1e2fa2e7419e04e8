//! Simplification on request: expansion, the trigonometric normal form, numerator/denominator splitting and
//! linear-coefficient extraction.
//!
//! Every pass is deterministic (it works on canonical forms in canonical order) and bounded: it stops with
//! [`Error::LimitExceeded`] instead of building more than [`Limits::max_terms`] terms at any one node.

use super::construct::ProductBuilder;
use super::expr::{Expr, Func, IdMap, Node};
use super::number::Number;
use super::traverse::map_dag;
use crate::Error;

/// Bounds on the work a simplification pass may do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The most terms any single expanded node may have.
    pub max_terms: usize,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits { max_terms: 200_000 }
    }
}

/// The parts `constant, k_1 t_1, ...` of a sum (or the expression itself), each as an expression.
fn addends(e: &Expr) -> Vec<Expr> {
    match e.node() {
        Node::Add(c, ts) => {
            let mut v: Vec<Expr> = ts.iter().map(|(t, k)| t.scale(k)).collect();
            if !c.is_zero() {
                v.push(Expr::number(c.clone()));
            }
            v
        }
        _ => vec![e.clone()],
    }
}

/// Multiplies out `c * prod(b_i ^ e_i)` where sum bases with positive integer exponents are distributed.
fn distribute(c: &Number, factors: &[(Expr, Number)], limits: &Limits) -> Result<Expr, Error> {
    let mut plain = ProductBuilder::with_coeff(c.clone());
    let mut sums: Vec<&Expr> = Vec::new();
    // The multiplied-out size is known before anything is built: refuse a power that would pass the limit
    // rather than allocate for it ((a + b)^(2^40) would otherwise ask for terabytes).
    let mut size: usize = 1;
    for (b, k) in factors {
        match (b.node(), k.as_i64()) {
            (Node::Add(_, ts), Some(n)) if n > 0 => {
                let parts = ts.len() + usize::from(!matches!(b.node(), Node::Add(c, _) if c.is_zero()));
                let n32 = u32::try_from(n).unwrap_or(u32::MAX);
                size = size.saturating_mul(parts.saturating_pow(n32));
                if size > limits.max_terms {
                    return Err(Error::LimitExceeded { pass: "expand", limit: limits.max_terms });
                }
                sums.extend(std::iter::repeat_n(b, n as usize));
            }
            _ => plain.push(b, k),
        }
    }
    let mut terms = vec![plain.finish()];
    for s in sums {
        let parts = addends(s);
        if terms.len().saturating_mul(parts.len()) > limits.max_terms {
            return Err(Error::LimitExceeded { pass: "expand", limit: limits.max_terms });
        }
        let mut next = Vec::with_capacity(terms.len() * parts.len());
        for t in &terms {
            for p in &parts {
                next.push(t.mul_expr(p));
            }
        }
        terms = next;
    }
    Ok(Expr::sum(&terms))
}

/// Runs a bottom-up pass whose node rule may fail; the first error wins.
fn fallible_pass(e: &Expr, mut rule: impl FnMut(&Expr, &IdMap<Expr>) -> Result<Expr, Error>) -> Result<Expr, Error> {
    let mut err: Option<Error> = None;
    let memo = map_dag(
        &[e],
        |x| matches!(x.node(), Node::Num(_) | Node::Sym(..) | Node::Undefined(_)).then(|| x.clone()),
        |x, memo| {
            if err.is_some() {
                return Expr::zero();
            }
            match rule(x, memo) {
                Ok(v) => v,
                Err(e) => {
                    err = Some(e);
                    Expr::zero()
                }
            }
        },
    );
    match err {
        Some(e) => Err(e),
        None => Ok(memo[&e.id()].clone()),
    }
}

fn mapped_factors(fs: &[(Expr, Number)], memo: &IdMap<Expr>) -> Vec<(Expr, Number)> {
    fs.iter().map(|(b, k)| (memo[&b.id()].clone(), k.clone())).collect()
}

/// The number of top-level terms (a size measure for choosing between equivalent forms).
fn term_count(e: &Expr) -> usize {
    match e.node() {
        Node::Add(c, ts) => ts.len() + usize::from(!c.is_zero()),
        _ => 1,
    }
}

/// Replaces `f(a)^p` (p >= 2) by `f(a)^(p mod 2) * (1 - g(a)^2)^(p div 2)` in one monomial, where `(f, g)`
/// is `(sin, cos)` or `(cos, sin)`. Returns `None` when the monomial has no such power.
fn reduce_monomial(m: &Expr, from: Func, limits: &Limits) -> Result<Option<Expr>, Error> {
    let Node::Mul(c, fs) = m.node() else { return Ok(None) };
    let to = if from == Func::Sin { Func::Cos } else { Func::Sin };
    let mut changed = false;
    let mut out: Vec<(Expr, Number)> = Vec::with_capacity(fs.len());
    for (b, k) in fs.iter() {
        match (b.node(), k.as_i64()) {
            (Node::Fun(f, args), Some(p)) if *f == from && p >= 2 => {
                changed = true;
                if p % 2 == 1 {
                    out.push((b.clone(), Number::ONE));
                }
                let other = Expr::apply(to, &args[..1]).powi(2);
                out.push((Expr::one().sub_expr(&other), Number::int(p / 2)));
            }
            _ => out.push((b.clone(), k.clone())),
        }
    }
    if !changed {
        return Ok(None);
    }
    Ok(Some(distribute(c, &out, limits)?))
}

/// Applies [`reduce_monomial`] to every term of an expanded sum, to a fixed point.
fn reduce_sum(e: &Expr, from: Func, limits: &Limits) -> Result<Expr, Error> {
    let mut cur = e.clone();
    loop {
        let mut changed = false;
        let mut parts = Vec::new();
        for t in addends(&cur) {
            match reduce_monomial(&t, from, limits)? {
                Some(r) => {
                    changed = true;
                    parts.push(r);
                }
                None => parts.push(t),
            }
        }
        if parts.len() > limits.max_terms {
            return Err(Error::LimitExceeded { pass: "trig_reduce", limit: limits.max_terms });
        }
        cur = Expr::sum(&parts);
        if !changed {
            return Ok(cur);
        }
    }
}

impl Expr {
    /// Multiplies out products of sums and positive integer powers of sums, everywhere (inside function
    /// arguments and denominators too), within the default [`Limits`].
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let (a, b) = (Symbol::constant("a").expr(), Symbol::constant("b").expr());
    /// let e = (&a + &b).powi(2);
    /// assert_eq!(e.expand().unwrap().to_string(), "a^2 + 2*a*b + b^2");
    /// ```
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a node would expand to more terms than the limit.
    pub fn expand(&self) -> Result<Expr, Error> {
        self.expand_with(&Limits::default())
    }

    /// [`Expr::expand`] with explicit limits.
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a node would expand to more terms than the limit.
    pub fn expand_with(&self, limits: &Limits) -> Result<Expr, Error> {
        fallible_pass(self, |x, memo| match x.node() {
            Node::Mul(c, fs) => distribute(c, &mapped_factors(fs, memo), limits),
            _ => Ok(x.rebuild(|ch| memo[&ch.id()].clone())),
        })
    }

    /// The trigonometric normal form: expands, then reduces every polynomial in `sin(a)` and `cos(a)` of
    /// the same argument with `sin(a)^2 + cos(a)^2 = 1`, so that no `sin(a)` appears squared (arguments and
    /// denominators are reduced first). Of that form and the one with no `cos(a)` squared, the one with
    /// fewer terms is returned (the first on a tie): both are canonical, so equal inputs still give equal
    /// outputs. Different arguments (`q1`, `q1 + q2`) are treated as independent.
    ///
    /// ```
    /// use symdyn::symbolic::{Expr, Symbol};
    /// let t = Symbol::coordinate("theta").expr();
    /// let one = t.sin().powi(2) + t.cos().powi(2);
    /// assert_eq!(one.trig_reduce().unwrap(), Expr::one());
    /// let l = Symbol::constant("L").expr();
    /// let e = (&l * t.cos()).powi(2) + (&l * t.sin()).powi(2);
    /// assert_eq!(e.trig_reduce().unwrap().to_string(), "L^2");
    /// ```
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a node would grow past the limits.
    pub fn trig_reduce(&self) -> Result<Expr, Error> {
        self.trig_reduce_with(&Limits::default())
    }

    /// [`Expr::trig_reduce`] with explicit limits.
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a node would grow past the limits.
    pub fn trig_reduce_with(&self, limits: &Limits) -> Result<Expr, Error> {
        let sin_free = trig_normal(self, limits)?;
        smaller_form(&sin_free, limits)
    }

    /// Splits into `(numerator, denominator)` over a common denominator, without expanding.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let (a, b) = (Symbol::constant("a").expr(), Symbol::constant("b").expr());
    /// let (n, d) = (&a / &b + 1).numer_denom();
    /// assert_eq!((n.to_string(), d.to_string()), ("a + b".to_string(), "b".to_string()));
    /// ```
    pub fn numer_denom(&self) -> (Expr, Expr) {
        let memo = map_dag(
            &[self],
            |x| match x.node() {
                Node::Num(n) => Some(match n.as_small_rational() {
                    Some((p, q)) => (Expr::int(p), Expr::int(q)),
                    None => (x.clone(), Expr::one()),
                }),
                Node::Sym(..) | Node::Undefined(_) | Node::Fun(..) => Some((x.clone(), Expr::one())),
                _ => None,
            },
            |x, memo: &IdMap<(Expr, Expr)>| match x.node() {
                Node::Mul(c, fs) => {
                    let (cn, cd) = memo_number(c);
                    let mut num = ProductBuilder::default();
                    let mut den = ProductBuilder::default();
                    num.mul(&cn);
                    den.mul(&cd);
                    for (b, k) in fs.iter() {
                        let (nb, db) = &memo[&b.id()];
                        if k.is_negative() {
                            let pk = k.neg();
                            num.push(db, &pk);
                            den.push(nb, &pk);
                        } else {
                            num.push(nb, k);
                            den.push(db, k);
                        }
                    }
                    (num.finish(), den.finish())
                }
                Node::Add(c, ts) => {
                    // Group terms by denominator, then combine the groups.
                    let mut groups: Vec<(Expr, Vec<Expr>)> = Vec::new();
                    let (cn, cd) = memo_number(c);
                    let mut push = |n: Expr, d: Expr| match groups.iter_mut().find(|(g, _)| *g == d) {
                        Some((_, ns)) => ns.push(n),
                        None => groups.push((d, vec![n])),
                    };
                    if !c.is_zero() {
                        push(cn, cd);
                    }
                    for (t, k) in ts.iter() {
                        let (nt, dt) = &memo[&t.id()];
                        let (kn, kd) = memo_number(k);
                        push(nt.mul_expr(&kn), dt.mul_expr(&kd));
                    }
                    let den = Expr::product(groups.iter().map(|(d, _)| d));
                    let parts: Vec<Expr> = (0..groups.len())
                        .map(|i| {
                            let others = groups.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, (d, _))| d);
                            Expr::sum(&groups[i].1).mul_expr(&Expr::product(others))
                        })
                        .collect();
                    (Expr::sum(&parts), den)
                }
                _ => (x.clone(), Expr::one()),
            },
        );
        memo[&self.id()].clone()
    }

    /// A simplified form: over a common denominator, numerator and denominator in trigonometric normal
    /// form, with their common monomial factors cancelled, and the quotient reduced to a polynomial when
    /// the numerator is that monomial times the denominator (`u A / A = u`). Zero when the expression is
    /// identically zero in the sense of [`Expr::trig_reduce`].
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let (q, u) = (Symbol::coordinate("q").expr(), Symbol::speed("u").expr());
    /// let a = q.cos().powi(2) + q.sin() * 3;
    /// let e = (&u * &a) / (a.clone() * q.cos());
    /// assert_eq!(e.simplify().unwrap(), &u / q.cos());
    /// ```
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a pass would grow past the default limits.
    pub fn simplify(&self) -> Result<Expr, Error> {
        self.simplify_with(&Limits::default())
    }

    /// [`Expr::simplify`] with explicit limits.
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a pass would grow past the limits.
    pub fn simplify_with(&self, limits: &Limits) -> Result<Expr, Error> {
        let limits = *limits;
        let (n, d) = self.numer_denom();
        let n = trig_normal(&n, &limits)?;
        if n.is_zero() {
            return Ok(n);
        }
        let d = trig_normal(&d, &limits)?;
        let (n, d) = cancel(&n, &d);
        // A factor such as sin(q)^4 is a monomial only in the form without cos(q)^2: cancel there too.
        let (nc, dc) = (reduce_sum(&n, Func::Cos, &limits)?, reduce_sum(&d, Func::Cos, &limits)?);
        let (nc, dc) = cancel(&nc, &dc);
        let (n, d) = (trig_normal(&nc, &limits)?, trig_normal(&dc, &limits)?);
        Ok(smaller_form(&n, &limits)?.div_expr(&smaller_form(&d, &limits)?))
    }

    /// True when `self - other` simplifies to zero (a sufficient test of equality: rational functions of
    /// symbols and of sines and cosines with `sin^2 + cos^2 = 1`).
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a pass would grow past the default limits.
    pub fn is_equivalent(&self, other: &Expr) -> Result<bool, Error> {
        let (n, _) = self.sub_expr(other).numer_denom();
        Ok(n.trig_reduce()?.is_zero())
    }

    /// Splits an expression linear in `var` as `(a, b)` with `self = a * var + b`, exactly and without
    /// expansion (`a` is the partial derivative, `b` is `self` at `var = 0`). Used for mass matrices, where
    /// `var` is a speed derivative.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let (m, x) = (Symbol::constant("m").expr(), Symbol::coordinate("x"));
    /// let e = &m * x.dt_n(2) + x.expr().sin();
    /// let (a, b) = e.linear_coefficients(&x.dt_n(2)).unwrap();
    /// assert_eq!((a, b), (m, x.expr().sin()));
    /// ```
    ///
    /// # Errors
    /// [`Error::NotASymbol`] when `var` is not a leaf; [`Error::NotLinear`] when `a` still contains `var`.
    pub fn linear_coefficients(&self, var: &Expr) -> Result<(Expr, Expr), Error> {
        let a = self.diff(var)?;
        if a.contains(var) {
            return Err(Error::NotLinear { var: var.brief(80) });
        }
        Ok((a, self.subs(&[(var.clone(), Expr::zero())])))
    }
}

/// The form with no `sin(a)^2` (the canonical trigonometric normal form), after expansion.
fn trig_normal(e: &Expr, limits: &Limits) -> Result<Expr, Error> {
    fallible_pass(e, |x, memo| match x.node() {
        Node::Mul(c, fs) => reduce_sum(&distribute(c, &mapped_factors(fs, memo), limits)?, Func::Sin, limits),
        _ => Ok(x.rebuild(|ch| memo[&ch.id()].clone())),
    })
}

/// Of a sin-free normal form and the corresponding cos-free form, the one with fewer terms.
fn smaller_form(sin_free: &Expr, limits: &Limits) -> Result<Expr, Error> {
    let cos_free = reduce_sum(sin_free, Func::Cos, limits)?;
    Ok(if term_count(&cos_free) < term_count(sin_free) { cos_free } else { sin_free.clone() })
}

/// The common monomial factor of the terms of `e` (integer powers with the smallest exponent that every
/// term has), without numeric coefficient.
fn monomial_content(e: &Expr) -> Vec<(Expr, i64)> {
    let factors_of = |t: &Expr| -> Vec<(Expr, i64)> {
        match t.node() {
            Node::Mul(_, fs) => {
                fs.iter().filter_map(|(b, k)| k.as_i64().filter(|k| *k > 0).map(|k| (b.clone(), k))).collect()
            }
            Node::Num(_) => Vec::new(),
            _ => vec![(t.clone(), 1)],
        }
    };
    let terms = addends(e);
    let mut content = match terms.first() {
        Some(t) => factors_of(t),
        None => return Vec::new(),
    };
    for t in &terms[1..] {
        let f = factors_of(t);
        content.retain_mut(|(b, k)| match f.iter().find(|(c, _)| c == b) {
            Some((_, j)) => {
                *k = (*k).min(*j);
                true
            }
            None => false,
        });
        if content.is_empty() {
            break;
        }
    }
    content
}

fn divide_by(e: &Expr, content: &[(Expr, i64)]) -> Expr {
    if content.is_empty() {
        return e.clone();
    }
    let inv = Expr::product(&content.iter().map(|(b, k)| b.powi(-k)).collect::<Vec<_>>());
    Expr::sum(&addends(e).iter().map(|t| t.mul_expr(&inv)).collect::<Vec<_>>())
}

/// Cancels the common monomial factors of `n / d` (both expanded), and the whole quotient when the
/// remaining polynomials are proportional.
fn cancel(n: &Expr, d: &Expr) -> (Expr, Expr) {
    let (cn, cd) = (monomial_content(n), monomial_content(d));
    let (n1, d1) = (divide_by(n, &cn), divide_by(d, &cd));
    let mono = |c: &[(Expr, i64)]| Expr::product(&c.iter().map(|(b, k)| b.powi(*k)).collect::<Vec<_>>());
    let (mn, md) = (mono(&cn), mono(&cd));
    // Proportional remainders: n1 = k d1 with k their ratio of leading coefficients.
    let lead = |e: &Expr| match e.node() {
        Node::Add(c, ts) => ts.first().map(|(_, k)| k.clone()).unwrap_or(c.clone()),
        _ => e.split_coefficient().0,
    };
    let (ln, ld) = (lead(&n1), lead(&d1));
    if let Some(inv) = ld.recip()
        && !ln.is_zero()
        && n1.scale(&ln.recip().unwrap_or(Number::ONE)) == d1.scale(&inv)
    {
        return (mn.scale(&ln.mul(&inv)), md);
    }
    // Otherwise cancel only the shared monomial part.
    let shared: Vec<(Expr, i64)> = cn
        .iter()
        .filter_map(|(b, k)| cd.iter().find(|(c, _)| c == b).map(|(_, j)| (b.clone(), (*k).min(*j))))
        .collect();
    (divide_by(n, &shared), divide_by(d, &shared))
}

fn memo_number(c: &Number) -> (Expr, Expr) {
    match c.as_small_rational() {
        Some((p, q)) => (Expr::int(p), Expr::int(q)),
        None => (Expr::number(c.clone()), Expr::one()),
    }
}

impl Expr {
    /// [`Expr::simplify`], then the trigonometric recombination sympy's `trigsimp` does: in every sum,
    /// `k cos a cos b R ∓ k sin a sin b R` becomes `k cos(a ± b) R` and `k sin a cos b R ± k cos a sin b R`
    /// becomes `k sin(a ± b) R`, repeatedly, so that a chain's entries come back as `cos(q1 + q2)`
    /// rather than as the products simplification expanded them into.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let (a, b) = (Symbol::coordinate("a").expr(), Symbol::coordinate("b").expr());
    /// let l = Symbol::constant("l").expr();
    /// let e = &l * (a.cos() * b.cos() - a.sin() * b.sin()) + 2 * (a.sin() * b.cos() - a.cos() * b.sin());
    /// assert_eq!(e.trigsimp().unwrap().to_string(), "2*sin(a - b) + l*cos(a + b)");
    /// ```
    ///
    /// # Errors
    /// As for [`Expr::simplify`].
    pub fn trigsimp(&self) -> Result<Expr, Error> {
        let s = self.simplify()?;
        fallible_pass(&s, |x, memo| {
            let x = x.rebuild(|ch| memo[&ch.id()].clone());
            Ok(match x.node() {
                Node::Add(..) => recombine_sum(&x),
                _ => x,
            })
        })
    }
}

/// The terms of a sum: each as `(expression without its coefficient, coefficient)`, the constant apart.
fn sum_terms(e: &Expr) -> (Number, Vec<(Expr, Number)>) {
    match e.node() {
        Node::Add(c, ts) => (c.clone(), ts.to_vec()),
        _ => (Number::ZERO, vec![(e.clone(), Number::ONE)]),
    }
}

/// The sine and cosine factors of a term (to the first power), by position in its product.
fn trig_factors(t: &Expr) -> Vec<(Func, Expr, Expr)> {
    let one = |f: &Expr| match f.node() {
        Node::Fun(g @ (Func::Sin | Func::Cos), args) => Some((*g, args[0].clone(), f.clone())),
        _ => None,
    };
    match t.node() {
        Node::Mul(_, fs) => fs.iter().filter(|(_, k)| k.is_one()).filter_map(|(b, _)| one(b)).collect(),
        _ => one(t).into_iter().collect(),
    }
}

/// One sum with its pairs of terms recombined by the angle-sum formulas, until none is left.
fn recombine_sum(e: &Expr) -> Expr {
    // Sums beyond this many terms are left: the pairing is quadratic in the trigonometric factors.
    const MAX_TERMS: usize = 512;
    let (c, mut terms) = sum_terms(e);
    if terms.len() < 2 || terms.len() > MAX_TERMS {
        return e.clone();
    }
    let mut changed = false;
    'again: loop {
        let index: std::collections::HashMap<u64, usize> =
            terms.iter().enumerate().map(|(i, (t, _))| (t.id(), i)).collect();
        for i in 0..terms.len() {
            let (ti, ki) = terms[i].clone();
            let trig = trig_factors(&ti);
            for x in 0..trig.len() {
                for y in 0..trig.len() {
                    if x == y {
                        continue;
                    }
                    let ((f1, a, fa), (f2, b, fb)) = (&trig[x], &trig[y]);
                    if a == b {
                        continue;
                    }
                    // cos a cos b (visited once: x before y) and sin a cos b.
                    let partner_factors = match (f1, f2) {
                        (Func::Cos, Func::Cos) if x < y => (a.sin(), b.sin()),
                        (Func::Sin, Func::Cos) => (a.cos(), b.sin()),
                        _ => continue,
                    };
                    let rest = ti.div_expr(&fa.mul_expr(fb));
                    let partner = rest.mul_expr(&partner_factors.0).mul_expr(&partner_factors.1);
                    let Some(&j) = index.get(&partner.id()) else { continue };
                    if j == i {
                        continue;
                    }
                    let kj = &terms[j].1;
                    let plus = *kj == ki;
                    if !plus && *kj != ki.neg() {
                        continue;
                    }
                    let combined = match (f1, plus) {
                        (Func::Cos, false) => a.add_expr(b).cos(),
                        (Func::Cos, true) => a.sub_expr(b).cos(),
                        (_, true) => a.add_expr(b).sin(),
                        (_, false) => a.sub_expr(b).sin(),
                    };
                    let new = (rest.mul_expr(&combined), ki.clone());
                    let (lo, hi) = (i.min(j), i.max(j));
                    terms.remove(hi);
                    terms.remove(lo);
                    terms.push(new);
                    changed = true;
                    continue 'again;
                }
            }
        }
        break;
    }
    if !changed {
        return e.clone();
    }
    let mut parts: Vec<Expr> = terms.iter().map(|(t, k)| t.scale(k)).collect();
    parts.push(Expr::number(c));
    Expr::sum(&parts)
}
