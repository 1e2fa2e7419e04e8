//! Lowering expressions to a [`Tape`]: the sharing pass that makes compiled equations short.
//!
//! The DAG of an `Eom` already shares equal subexpressions, but its sums are flattened: the mass matrix
//! of an n-link chain repeats the same products in entry after entry. This pass
//! 1. expands every root into a polynomial over *atoms* (symbol leaves, function calls, sums raised to a
//!    power, real powers), with exact rational coefficients;
//! 2. registers every polynomial once, normalized so that its first coefficient is one (so `2 p` and `p`
//!    are one entry);
//! 3. decomposes each polynomial, smallest first and round after round, in one of three ways:
//!    - *contained sum*: the largest registered polynomial `Q` with `P ⊇ λ Q` term by term gives
//!      `P = λ Q + R` (this is what shares the nested suffix sums of chain mass matrices);
//!    - *Horner step*: the atom `a` found in most terms gives `P = a Q + R`;
//!    - *common coefficient*: a coefficient shared by several terms gives `P = k Q + R`;
//!
//!    every new `Q` and `R` is registered in turn, so it can itself be found inside others;
//! 4. emits the decompositions bottom-up into the tape builder, which shares equal instructions and
//!    folds constants.
//!
//! Every traversal is iterative: a chain of 10^4 nested functions lowers without recursion.

use super::tape::{Builder, Tape, Val};
use crate::Error;
use crate::symbolic::{Expr, Func, Node, Number};

/// A fast hasher for the pass's integer and small-vector keys (`rustc-hash`'s: SipHash's resistance
/// to chosen keys buys nothing here, and hashing was a fifth of the time of large compilations).
type HashMap<K, V> = rustc_hash::FxHashMap<K, V>;

/// Terms beyond which a product of sums is not expanded (its sums stay atoms).
const EXPAND_LIMIT: usize = 4096;

/// The size of all expansions of one compilation together, counted as terms times (1 + monomial
/// length): past it the sharing pass gives up for direct lowering. Each product's own limit does not
/// bound a DAG whose every node multiplies two sums (`e_k = (e_{k-1} + a)(e_{k-2} + b)`: each node
/// carried a 4,096-term polynomial of degree k, 42 s and 11.5 GB at depth 1,600); this does. Measured
/// on the n-link chain's Kane equations: 6.7 M at n = 30, 25 M at n = 40 (17 s, 21,131 operations),
/// beyond it at n = 60 (direct lowering then, in seconds, to a tape some 30 times longer); Lagrange's
/// at n = 20 use 11.4 M.
const EXPANSION_BUDGET: usize = 1 << 25;

type Poly = Vec<(u32, Number)>;

#[derive(Clone, Debug)]
enum Atom {
    Leaf(usize),
    /// A function of its arguments' expressions; the last field is the node's own id.
    Fun(Func, Vec<u64>, u64),
    Opaque(u64),
    RealPow(u64, Number),
    /// A decimal constant as the user wrote it (its magnitude; the sign is the coefficient's).
    Const(f64),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum AtomKey {
    Node(u64),
    RealPow(u64, u64, i64),
    /// A decimal constant by its bits: the same bits are the same constant, and nothing else is.
    Const(u64),
}

#[derive(Clone, Debug)]
enum Part {
    Poly(u32),
    AtomPoly(u32, u32),
    Mono(u32),
}

struct PolyRec {
    terms: Poly,
    decomp: Option<Vec<(Number, Part)>>,
}

/// What an expression's value is made of: zero, or a scaled registered polynomial.
#[derive(Clone, Debug)]
enum ExprVal {
    Zero,
    Scaled(Number, u32),
}

#[derive(Default)]
struct Lowerer {
    atoms: Vec<Atom>,
    atom_ids: HashMap<AtomKey, u32>,
    monos: Vec<Box<[(u32, i64)]>>,
    mono_ids: HashMap<Box<[(u32, i64)]>, u32>,
    polys: Vec<PolyRec>,
    poly_ids: HashMap<Poly, u32>,
    /// Each registered polynomial `(size, id)`, listed under one of its monomials only: the one listed
    /// under least when it was registered (its anchor). Every polynomial contained in another has its
    /// anchor there, so the contained-sum search finds it by scanning the lists of that one's
    /// monomials; listing each under all of its monomials made the search quartic in a chain's length
    /// (a common monomial listed in 5,000 polynomials at n = 100: 3 x 10^8 postings scanned).
    index: HashMap<u32, Vec<(u32, u32)>>,
    expansion: HashMap<u64, Poly>,
    values: HashMap<u64, ExprVal>,
    /// `sin(A + B)` and `cos(A + B)` nodes computed from `[sin A, cos A, sin B, cos B]`.
    trig: HashMap<u64, [Expr; 4]>,
    /// The size of the expansions so far (bounded by [`EXPANSION_BUDGET`]).
    expanded: usize,
    /// Whether products of sums are multiplied out (otherwise a sum inside a product is an atom, lowered
    /// once on its own).
    distribute: bool,
}

/// Choices of the lowering.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TapeOptions {
    /// Compute `sin` and `cos` of a sum `A + b` from those of `A` and `b` by the addition formulas
    /// (4 multiplications and 2 additions for the pair) instead of two calls, recursively: a chain's
    /// `n (n + 1) / 2` angle sums then cost `2 n` calls. Faster by far (a call costs as much as a dozen
    /// multiplications), at a few more counted operations. On by default.
    pub expand_trig_sums: bool,
}

impl Default for TapeOptions {
    fn default() -> TapeOptions {
        TapeOptions { expand_trig_sums: true }
    }
}

/// Sums with at most this many terms try every split of a trigonometric call...
const MAX_SPLIT_TRIES: usize = 64;
/// ...longer ones only this many, from their last terms.
const LONG_SUM_TRIES: usize = 8;

/// The trigonometric calls on sums reachable from `roots`, each with the four values its addition
/// formula needs (found iteratively: `A` may be a sum again).
fn trig_splits(roots: &[Expr]) -> Vec<(u64, [Expr; 4])> {
    let refs: Vec<&Expr> = roots.iter().collect();
    let calls: Vec<Expr> = crate::symbolic::postorder(&refs, |_| true)
        .into_iter()
        .filter(|e| matches!(e.node(), Node::Fun(Func::Sin | Func::Cos, _)))
        .collect();
    // Arguments already needed (of any call, a sum or not): splitting `A + b` so that `A` is one of
    // them shares its sine and cosine.
    let mut known: std::collections::HashSet<u64> = calls
        .iter()
        .filter_map(|e| match e.node() {
            Node::Fun(_, args) => Some(args[0].id()),
            _ => None,
        })
        .collect();
    let mut work: Vec<Expr> = calls
        .into_iter()
        .filter(|e| matches!(e.node(), Node::Fun(_, args) if matches!(args[0].node(), Node::Add(..))))
        .collect();
    let mut out: Vec<(u64, [Expr; 4])> = Vec::new();
    let mut done: std::collections::HashSet<u64> = std::collections::HashSet::new();
    let mut by_arg: HashMap<u64, [Expr; 4]> = HashMap::default();
    while let Some(e) = work.pop() {
        if !done.insert(e.id()) {
            continue;
        }
        let Node::Fun(_, args) = e.node() else { continue };
        let arg = &args[0];
        let four = match by_arg.get(&arg.id()) {
            Some(f) => f.clone(),
            None => {
                let Node::Add(_, ts) = arg.node() else { continue };
                let split = |(t, k): &(Expr, Number)| {
                    let b = t.scale(k);
                    (arg.sub_expr(&b), b)
                };
                // Only a split whose rest `A` is needed anyway saves calls; splitting a lone sum of N
                // terms would cost 2N calls where 2 do (and trying every term of every nested sum
                // was cubic in N): such a call stays a call. Long sums try their last terms only.
                let tries = if ts.len() <= MAX_SPLIT_TRIES { ts.len() } else { LONG_SUM_TRIES };
                let Some((a, b)) = ts.iter().rev().take(tries).map(split).find(|(a, _)| known.contains(&a.id())) else {
                    continue;
                };
                known.insert(a.id());
                let f = [a.sin(), a.cos(), b.sin(), b.cos()];
                for x in &f {
                    if let Node::Fun(Func::Sin | Func::Cos, xs) = x.node()
                        && matches!(xs[0].node(), Node::Add(..))
                    {
                        work.push(x.clone());
                    }
                }
                by_arg.insert(arg.id(), f.clone());
                f
            }
        };
        out.push((e.id(), four));
    }
    out
}

/// Tapes of at most this many operations, found with sums kept whole inside products, are also tried
/// with products of sums multiplied out, and the shorter tape is kept.
const DISTRIBUTE_BELOW: usize = 4096;

/// Expansion allowed per operation of the tape found without multiplying out, when trying to beat it.
const DISTRIBUTE_BUDGET_PER_OP: usize = 512;

/// Compiles `roots` with the symbol leaves resolved to input slots by `leaf`, by the sharing pass.
///
/// The pass first keeps every sum that is a factor of a product whole (an atom of the polynomials it
/// decomposes, lowered once on its own): linear in the input's sums, and the right form for equations
/// derived in nested form (Kane's by accumulation over a tree, Lagrange's), where multiplying out
/// `cos q_k (cos q_(k+1) (...))` grows exponentially with depth. Where that tape is short, products of
/// sums are also multiplied out (within a budget in proportion to it), which finds the shared suffix
/// sums of equations written flat (the chapter's form, from every body's partial velocities), and the
/// shorter tape is kept. When even the first expansion exceeds [`EXPANSION_BUDGET`], direct lowering
/// (linear in the DAG) takes over, so that compilation stays in proportion to its input whatever the
/// input.
pub(crate) fn lower(
    roots: &[Expr],
    n_inputs: usize,
    leaf: &dyn Fn(&Expr) -> Result<usize, Error>,
    options: &TapeOptions,
) -> Result<Tape, Error> {
    let Some(kept) = lower_shared(roots, n_inputs, leaf, options, false, EXPANSION_BUDGET)? else {
        return super::direct::lower_direct(roots, n_inputs, leaf);
    };
    let ops = kept.operation_count();
    if ops > DISTRIBUTE_BELOW {
        return Ok(kept);
    }
    let budget = (ops * DISTRIBUTE_BUDGET_PER_OP).min(EXPANSION_BUDGET);
    match lower_shared(roots, n_inputs, leaf, options, true, budget)? {
        Some(t) if t.operation_count() < ops => Ok(t),
        _ => Ok(kept),
    }
}

/// The sharing pass; `None` when its expansion exceeds the budget.
pub(crate) fn lower_shared(
    roots: &[Expr],
    n_inputs: usize,
    leaf: &dyn Fn(&Expr) -> Result<usize, Error>,
    options: &TapeOptions,
    distribute: bool,
    budget: usize,
) -> Result<Option<Tape>, Error> {
    let mut lw = Lowerer { distribute, ..Lowerer::default() };
    let mut all: Vec<Expr> = roots.to_vec();
    if options.expand_trig_sums {
        // In the order found, never a hash map's: the tape must not depend on hashing seeds.
        for (id, four) in trig_splits(roots) {
            all.extend(four.iter().cloned());
            lw.trig.insert(id, four);
        }
    }
    let refs: Vec<&Expr> = all.iter().collect();
    let order = crate::symbolic::postorder(&refs, |_| true);
    for e in &order {
        let p = lw.expand(e, leaf)?;
        lw.expanded += p.iter().map(|(m, _)| 1 + lw.monos[*m as usize].len()).sum::<usize>();
        if lw.expanded > budget {
            return Ok(None);
        }
        lw.expansion.insert(e.id(), p);
    }
    // The expressions whose values the tape needs: the roots and every atom's inner expressions.
    let mut needed: Vec<u64> = all.iter().map(Expr::id).collect();
    for a in &lw.atoms {
        match a {
            Atom::Leaf(_) | Atom::Const(_) => {}
            Atom::Fun(_, args, _) => needed.extend(args.iter().copied()),
            Atom::Opaque(e) | Atom::RealPow(e, _) => needed.push(*e),
        }
    }
    for id in needed {
        if lw.values.contains_key(&id) {
            continue;
        }
        let p = lw.expansion[&id].clone();
        let v = if p.is_empty() {
            ExprVal::Zero
        } else {
            let (pid, s) = lw.register(p);
            ExprVal::Scaled(s, pid)
        };
        lw.values.insert(id, v);
    }
    lw.expansion.clear();
    lw.decompose_all();
    let mut b = Builder::new(n_inputs);
    let outs = lw.emit(&mut b, roots);
    drop(all);
    Ok(Some(b.finish(&outs)))
}

fn mono_mul(a: &[(u32, i64)], b: &[(u32, i64)]) -> Vec<(u32, i64)> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || b[j].0 < a[i].0 {
            out.push(b[j]);
            j += 1;
        } else {
            let e = a[i].1 + b[j].1;
            if e != 0 {
                out.push((a[i].0, e));
            }
            i += 1;
            j += 1;
        }
    }
    out
}

impl Lowerer {
    fn mono(&mut self, m: Vec<(u32, i64)>) -> u32 {
        let m = m.into_boxed_slice();
        if let Some(&i) = self.mono_ids.get(&m) {
            return i;
        }
        let i = self.monos.len() as u32;
        self.monos.push(m.clone());
        self.mono_ids.insert(m, i);
        i
    }

    fn atom(&mut self, key: AtomKey, make: impl FnOnce() -> Atom) -> u32 {
        if let Some(&i) = self.atom_ids.get(&key) {
            return i;
        }
        let i = self.atoms.len() as u32;
        self.atoms.push(make());
        self.atom_ids.insert(key, i);
        i
    }

    fn atom_poly(&mut self, a: u32, e: i64) -> Poly {
        let m = self.mono(vec![(a, e)]);
        vec![(m, Number::ONE)]
    }

    fn opaque(&mut self, b: &Expr) -> u32 {
        let id = b.id();
        self.atom(AtomKey::Node(id), || Atom::Opaque(id))
    }

    /// A number as a polynomial: an exact one (or a float that is a short dyadic rational, `0.5`) as
    /// the constant term; any other float as a constant atom of its magnitude, with the sign for
    /// coefficient. A decimal such as `0.089159` is then to the pass what a parameter symbol is:
    /// its products are monomials, not rationals whose digits grow with every expansion (the UR5's
    /// 812 operations took 7-21 s to compile, 85 % in big-number arithmetic), and it reaches the tape
    /// with the bits the user wrote (normalizing by an exact `4.9e-12` had put `1/4.9e-12` into the
    /// code, to be multiplied back).
    fn number(&mut self, n: &Number) -> Poly {
        if n.is_zero() {
            return Vec::new();
        }
        match n {
            Number::Float(x) if !short_dyadic(*x) => {
                let v = x.abs();
                let a = self.atom(AtomKey::Const(v.to_bits()), || Atom::Const(v));
                let m = self.mono(vec![(a, 1)]);
                vec![(m, if *x < 0.0 { Number::MINUS_ONE } else { Number::ONE })]
            }
            _ => {
                let m = self.mono(Vec::new());
                vec![(m, exact(n))]
            }
        }
    }

    fn expand(&mut self, e: &Expr, leaf: &dyn Fn(&Expr) -> Result<usize, Error>) -> Result<Poly, Error> {
        Ok(match e.node() {
            Node::Num(n) => self.number(n),
            Node::Sym(..) => {
                let slot = leaf(e)?;
                let a = self.atom(AtomKey::Node(e.id()), || Atom::Leaf(slot));
                self.atom_poly(a, 1)
            }
            Node::Fun(f, args) => {
                let ids: Vec<u64> = args.iter().map(Expr::id).collect();
                let (f, id) = (*f, e.id());
                let a = self.atom(AtomKey::Node(id), || Atom::Fun(f, ids, id));
                self.atom_poly(a, 1)
            }
            Node::Undefined(reason) => return Err(Error::Undefined { reason }),
            Node::Add(c, ts) => {
                let mut acc: HashMap<u32, Number> = HashMap::default();
                for (m, k) in self.number(c) {
                    add_term(&mut acc, m, &k);
                }
                for (t, k) in ts.iter() {
                    let kp = self.number(k);
                    let [(km, k)] = kp.as_slice() else { continue };
                    let t = &self.expansion[&t.id()];
                    if self.monos[*km as usize].is_empty() {
                        for (m, c) in t {
                            add_term(&mut acc, *m, &k.mul(c));
                        }
                    } else {
                        let scaled: Vec<(Vec<(u32, i64)>, Number)> = t
                            .iter()
                            .map(|(m, c)| (mono_mul(&self.monos[*m as usize], &self.monos[*km as usize]), k.mul(c)))
                            .collect();
                        for (m, c) in scaled {
                            let m = self.mono(m);
                            add_term(&mut acc, m, &c);
                        }
                    }
                }
                finish(acc)
            }
            Node::Mul(c, fs) => {
                let mut acc: Poly = self.number(c);
                for (b, k) in fs.iter() {
                    let k = &exact(k);
                    let int = k.as_i64().filter(|i| i.unsigned_abs() <= i32::MAX as u64);
                    let factor: Poly = match (int, b.node()) {
                        (Some(1), Node::Add(..)) => {
                            let p = &self.expansion[&b.id()];
                            if self.distribute && p.len() * acc.len() <= EXPAND_LIMIT {
                                p.clone()
                            } else {
                                let a = self.opaque(b);
                                self.atom_poly(a, 1)
                            }
                        }
                        (Some(i), Node::Add(..)) => {
                            let a = self.opaque(b);
                            self.atom_poly(a, i)
                        }
                        (Some(i), Node::Sym(..) | Node::Fun(..)) => {
                            let mut p = self.expansion[&b.id()].clone();
                            if let [(m, _)] = p.as_slice() {
                                let (a, _) = self.monos[*m as usize][0];
                                p = self.atom_poly(a, i);
                            }
                            p
                        }
                        _ => {
                            let (bid, kk) = (b.id(), k.clone());
                            let key = match k.as_small_rational() {
                                Some((p, q)) => AtomKey::RealPow(bid, p as u64, q),
                                None => AtomKey::RealPow(bid, k.to_f64().to_bits(), 0),
                            };
                            let a = self.atom(key, || Atom::RealPow(bid, kk));
                            self.atom_poly(a, 1)
                        }
                    };
                    acc = self.poly_mul(&acc, &factor);
                }
                acc
            }
        })
    }

    fn poly_mul(&mut self, a: &Poly, b: &Poly) -> Poly {
        let mut acc: HashMap<u32, Number> = HashMap::with_capacity_and_hasher(a.len() * b.len(), Default::default());
        for (ma, ca) in a {
            for (mb, cb) in b {
                let m = mono_mul(&self.monos[*ma as usize], &self.monos[*mb as usize]);
                let m = self.mono(m);
                add_term(&mut acc, m, &ca.mul(cb));
            }
        }
        finish(acc)
    }

    /// Registers `p` (non-empty) normalized; returns its id and the scale with `p = scale * entry`.
    fn register(&mut self, p: Poly) -> (u32, Number) {
        // Normalizing is exact, but the tape computes `scale * (normalized sum)` in floating point: a
        // ratio of coefficients beyond the normal doubles (0.4 x - 1.8e308 normalized to
        // 1 - 2.4e-309 x) would lose its digits or overflow. Such polynomials stay as given. (The
        // range test is on the doubles, conservative where a coefficient is beyond them.)
        let first = p[0].1.to_f64();
        let representable = |v: f64| (1e-250..=1e250).contains(&v.abs());
        let normalize = representable(first) && p.iter().all(|(_, c)| representable(c.to_f64() / first));
        let (scale, norm): (Number, Poly) = if normalize {
            let scale = p[0].1.clone();
            let inv = scale.recip().unwrap_or(Number::ONE);
            (scale, p.into_iter().map(|(m, c)| (m, c.mul(&inv))).collect())
        } else {
            (Number::ONE, p)
        };
        if let Some(&id) = self.poly_ids.get(&norm) {
            return (id, scale);
        }
        let id = self.polys.len() as u32;
        let anchor = norm.iter().map(|(m, _)| *m).min_by_key(|m| (self.index.get(m).map_or(0, Vec::len), *m));
        if let Some(a) = anchor {
            self.index.entry(a).or_default().push((norm.len() as u32, id));
        }
        self.poly_ids.insert(norm.clone(), id);
        self.polys.push(PolyRec { terms: norm, decomp: None });
        (id, scale)
    }

    fn decompose_all(&mut self) {
        loop {
            let mut pending: Vec<u32> =
                (0..self.polys.len() as u32).filter(|&p| self.polys[p as usize].decomp.is_none()).collect();
            if pending.is_empty() {
                return;
            }
            pending.sort_by_key(|&p| (self.polys[p as usize].terms.len(), p));
            for p in pending {
                let d = self.decompose(p);
                self.polys[p as usize].decomp = Some(d);
            }
        }
    }

    fn part_of(&mut self, terms: Poly) -> (Number, Part) {
        if let [(m, c)] = terms.as_slice() {
            return (c.clone(), Part::Mono(*m));
        }
        let (id, s) = self.register(terms);
        (s, Part::Poly(id))
    }

    fn decompose(&mut self, p: u32) -> Vec<(Number, Part)> {
        let terms = self.polys[p as usize].terms.clone();
        if terms.len() == 1 {
            return vec![(terms[0].1.clone(), Part::Mono(terms[0].0))];
        }
        // 1. The largest registered polynomial contained in this one, up to a common factor: the
        //    candidates are those anchored at one of this one's monomials, checked exactly, largest first.
        let mut candidates: Vec<(usize, u32)> = Vec::new();
        for (m, _) in &terms {
            if let Some(list) = self.index.get(m) {
                candidates.extend(
                    list.iter().filter(|(n, _)| *n >= 2 && (*n as usize) < terms.len()).map(|(n, q)| (*n as usize, *q)),
                );
            }
        }
        candidates.sort_by_key(|(n, q)| (std::cmp::Reverse(*n), *q));
        for (_, q) in candidates {
            let sub = &self.polys[q as usize].terms;
            let coef_in_p = |m: u32| terms.binary_search_by_key(&m, |(mm, _)| *mm).ok().map(|i| &terms[i].1);
            let Some(c0) = coef_in_p(sub[0].0) else { continue };
            let ratio = c0.mul(&sub[0].1.recip().unwrap_or(Number::ONE));
            let exact = sub.iter().all(|(m, cq)| coef_in_p(*m).is_some_and(|c| *c == ratio.mul(cq)));
            if !exact {
                continue;
            }
            let members: std::collections::HashSet<u32> = sub.iter().map(|(m, _)| *m).collect();
            let rest: Poly = terms.iter().filter(|(m, _)| !members.contains(m)).cloned().collect();
            let r = self.part_of(rest);
            return vec![(ratio, Part::Poly(q)), r];
        }
        // 2. A Horner step on the atom found in most terms.
        let mut count: HashMap<u32, usize> = HashMap::default();
        for (m, _) in &terms {
            for (a, e) in self.monos[*m as usize].iter() {
                if *e > 0 {
                    *count.entry(*a).or_default() += 1;
                }
            }
        }
        if let Some((a, _)) = count
            .iter()
            .filter(|(_, n)| **n >= 2)
            .max_by_key(|(a, n)| (**n, std::cmp::Reverse(**a)))
            .map(|(a, n)| (*a, *n))
        {
            let mut quotient = Vec::new();
            let mut rest = Vec::new();
            for (m, c) in &terms {
                let mono = &self.monos[*m as usize];
                if let Some(pos) = mono.iter().position(|(b, e)| *b == a && *e > 0) {
                    let mut q: Vec<(u32, i64)> = mono.to_vec();
                    q[pos].1 -= 1;
                    if q[pos].1 == 0 {
                        q.remove(pos);
                    }
                    let qm = self.mono(q);
                    quotient.push((qm, c.clone()));
                } else {
                    rest.push((*m, c.clone()));
                }
            }
            quotient.sort_by_key(|(m, _)| *m);
            let (qid, qs) = self.register(quotient);
            let mut out = vec![(qs, Part::AtomPoly(a, qid))];
            if !rest.is_empty() {
                out.push(self.part_of(rest));
            }
            return out;
        }
        // 3. A coefficient shared by several terms.
        let mut by_coef: HashMap<Number, usize> = HashMap::default();
        for (_, c) in &terms {
            let k = if c.is_negative() { c.neg() } else { c.clone() };
            if !k.is_one() {
                *by_coef.entry(k).or_default() += 1;
            }
        }
        // A group of every term would be this polynomial again (possible only for a NaN or infinite
        // coefficient, which no normalization makes one): it would decompose into itself.
        if let Some(k) = by_coef
            .iter()
            .filter(|(_, n)| **n >= 2 && **n < terms.len())
            .max_by(|x, y| {
                x.1.cmp(y.1).then_with(|| y.0.cmp_value(x.0)).then_with(|| y.0.to_string().cmp(&x.0.to_string()))
            })
            .map(|(k, _)| k.clone())
        {
            let inv = k.recip().unwrap_or(Number::ONE);
            let mut group = Vec::new();
            let mut rest = Vec::new();
            for (m, c) in &terms {
                let a = if c.is_negative() { c.neg() } else { c.clone() };
                if a == k {
                    group.push((*m, c.mul(&inv)));
                } else {
                    rest.push((*m, c.clone()));
                }
            }
            let (gid, gs) = self.register(group);
            let mut out = vec![(k.mul(&gs), Part::Poly(gid))];
            if !rest.is_empty() {
                out.push(self.part_of(rest));
            }
            return out;
        }
        // 4. A plain sum of distinct monomials.
        terms.iter().map(|(m, c)| (c.clone(), Part::Mono(*m))).collect()
    }

    /// Emits the roots, children before parents, without recursion.
    fn emit(&mut self, b: &mut Builder, roots: &[Expr]) -> Vec<Val> {
        #[derive(Clone, Copy, PartialEq, Eq, Hash)]
        enum T {
            Poly(u32),
            Atom(u32),
            Mono(u32),
        }
        let mut done: HashMap<T, Val> = HashMap::default();
        let mut stack: Vec<(T, bool)> = Vec::new();
        for r in roots {
            if let ExprVal::Scaled(_, p) = self.values[&r.id()] {
                stack.push((T::Poly(p), false));
            }
        }
        let value_of = |values: &HashMap<u64, ExprVal>, id: u64| values[&id].clone();
        while let Some((t, expanded)) = stack.pop() {
            if done.contains_key(&t) {
                continue;
            }
            if !expanded {
                stack.push((t, true));
                let mut kids = Vec::new();
                match t {
                    T::Poly(p) => {
                        for (_, part) in self.polys[p as usize].decomp.as_ref().expect("decomposed") {
                            match part {
                                Part::Poly(q) => kids.push(T::Poly(*q)),
                                Part::AtomPoly(a, q) => {
                                    kids.push(T::Atom(*a));
                                    kids.push(T::Poly(*q));
                                }
                                Part::Mono(m) => kids.push(T::Mono(*m)),
                            }
                        }
                    }
                    T::Mono(m) => kids.extend(self.monos[m as usize].iter().map(|(a, _)| T::Atom(*a))),
                    T::Atom(a) => {
                        let inner: Vec<u64> = match &self.atoms[a as usize] {
                            Atom::Leaf(_) => Vec::new(),
                            Atom::Fun(_, _, id) if self.trig.contains_key(id) => {
                                self.trig[id].iter().map(Expr::id).collect()
                            }
                            Atom::Fun(_, args, _) => args.clone(),
                            Atom::Opaque(e) | Atom::RealPow(e, _) => vec![*e],
                            Atom::Const(_) => Vec::new(),
                        };
                        for id in inner {
                            if let ExprVal::Scaled(_, p) = value_of(&self.values, id) {
                                kids.push(T::Poly(p));
                            }
                        }
                    }
                }
                for k in kids {
                    if !done.contains_key(&k) {
                        stack.push((k, false));
                    }
                }
                continue;
            }
            let expr_val = |b: &mut Builder, done: &HashMap<T, Val>, v: ExprVal| match v {
                ExprVal::Zero => b.constant(0.0),
                ExprVal::Scaled(s, p) => scale(b, &s, done[&T::Poly(p)]),
            };
            let v = match t {
                T::Atom(a) => match self.atoms[a as usize].clone() {
                    Atom::Leaf(i) => b.input(i),
                    Atom::Const(v) => b.constant(v),
                    Atom::Fun(f, _, id) if self.trig.contains_key(&id) => {
                        let four: Vec<Val> =
                            self.trig[&id].iter().map(|e| expr_val(b, &done, value_of(&self.values, e.id()))).collect();
                        let (sa, ca, sb, cb) = (four[0], four[1], four[2], four[3]);
                        if f == Func::Sin {
                            let (x, y) = (b.mul(sa, cb), b.mul(ca, sb));
                            b.add(x, y)
                        } else {
                            let (x, y) = (b.mul(ca, cb), b.mul(sa, sb));
                            b.sub(x, y)
                        }
                    }
                    Atom::Fun(Func::Atan2, args, _) => {
                        let y = expr_val(b, &done, value_of(&self.values, args[0]));
                        let x = expr_val(b, &done, value_of(&self.values, args[1]));
                        b.atan2(y, x)
                    }
                    Atom::Fun(f, args, _) => {
                        let x = expr_val(b, &done, value_of(&self.values, args[0]));
                        b.call(f, x)
                    }
                    Atom::Opaque(e) => expr_val(b, &done, value_of(&self.values, e)),
                    Atom::RealPow(e, k) => {
                        let x = expr_val(b, &done, value_of(&self.values, e));
                        match k.as_small_rational() {
                            Some((1, 2)) => b.sqrt(x),
                            Some((-1, 2)) => {
                                let s = b.sqrt(x);
                                let one = b.constant(1.0);
                                b.div(one, s)
                            }
                            Some((3, 2)) => {
                                let s = b.sqrt(x);
                                b.mul(s, x)
                            }
                            _ => match k.as_i64() {
                                // An integer beyond i32 (the Horner path takes the others).
                                Some(n) => b.powi_wide(x, n),
                                None => {
                                    let c = b.constant(k.to_f64());
                                    b.powf(x, c)
                                }
                            },
                        }
                    }
                },
                T::Mono(m) => {
                    let mono = self.monos[m as usize].clone();
                    let mut num: Option<Val> = None;
                    let mut den: Option<Val> = None;
                    for (a, e) in mono.iter() {
                        let base = done[&T::Atom(*a)];
                        if *e > 0 {
                            let f = b.powi_wide(base, *e);
                            num = Some(match num {
                                None => f,
                                Some(x) => b.mul(x, f),
                            });
                        } else {
                            let f = b.powi_wide(base, -*e);
                            den = Some(match den {
                                None => f,
                                Some(x) => b.mul(x, f),
                            });
                        }
                    }
                    let num = num.unwrap_or_else(|| b.constant(1.0));
                    match den {
                        Some(d) => b.div(num, d),
                        None => num,
                    }
                }
                T::Poly(p) => {
                    let parts = self.polys[p as usize].decomp.clone().expect("decomposed");
                    let mut items: Vec<(Number, Val)> = Vec::new();
                    for (k, part) in parts {
                        let v = match part {
                            Part::Poly(q) => done[&T::Poly(q)],
                            Part::AtomPoly(a, q) => {
                                let (x, y) = (done[&T::Atom(a)], done[&T::Poly(q)]);
                                b.mul(x, y)
                            }
                            Part::Mono(m) => done[&T::Mono(m)],
                        };
                        items.push((k, v));
                    }
                    combine(b, items)
                }
            };
            done.insert(t, v);
        }
        roots
            .iter()
            .map(|r| match self.values[&r.id()].clone() {
                ExprVal::Zero => b.constant(0.0),
                ExprVal::Scaled(s, p) => scale(b, &s, done[&T::Poly(p)]),
            })
            .collect()
    }
}

/// The exact value of a coefficient or exponent: a float constant becomes the dyadic rational it
/// stands for, so that the pass's exact equalities (a normalized leading one, equal coefficients
/// grouped) hold for models written with decimals as they do for rationals. NaN and infinities stay.
fn short_dyadic(x: f64) -> bool {
    // Integers below 2^53, and m / 2^k with |m| < 2^21 and k <= 10 (0.5, 0.25, 1.75): such numbers
    // multiply into small rationals, and share as the rationals they are.
    if !x.is_finite() {
        return false;
    }
    let scaled = x * 1024.0;
    (x == x.trunc() && x.abs() < 9.007_199_254_740_992e15) || (scaled == scaled.trunc() && scaled.abs() < 2_097_152.0)
}

fn exact(n: &Number) -> Number {
    n.to_exact().unwrap_or_else(|| n.clone())
}

fn add_term(acc: &mut HashMap<u32, Number>, m: u32, c: &Number) {
    match acc.get_mut(&m) {
        Some(x) => *x = x.add(c),
        None => {
            acc.insert(m, c.clone());
        }
    }
}

fn finish(acc: HashMap<u32, Number>) -> Poly {
    let mut p: Poly = acc.into_iter().filter(|(_, c)| !(c.is_zero() && c.is_exact())).collect();
    p.sort_by_key(|(m, _)| *m);
    p
}

fn scale(b: &mut Builder, s: &Number, v: Val) -> Val {
    if s.is_one() {
        v
    } else if s.is_minus_one() {
        b.neg(v)
    } else {
        let c = b.constant(s.to_f64());
        b.mul(c, v)
    }
}

/// `sum k_i v_i`, with one multiplication per distinct non-unit |k| and subtraction for negative signs.
fn combine(b: &mut Builder, items: Vec<(Number, Val)>) -> Val {
    let mut groups: Vec<(Number, Vec<(bool, Val)>)> = Vec::new();
    for (k, v) in items {
        let neg = k.is_negative();
        let a = if neg { k.neg() } else { k };
        match groups.iter_mut().find(|(g, _)| *g == a) {
            Some((_, list)) => list.push((neg, v)),
            None => groups.push((a, vec![(neg, v)])),
        }
    }
    let mut signed: Vec<(bool, Val)> = Vec::new();
    for (k, list) in groups {
        if k.is_one() {
            signed.extend(list);
            continue;
        }
        let (neg, s) = signed_sum(b, list);
        let c = b.constant(k.to_f64());
        signed.push((neg, b.mul(c, s)));
    }
    let (neg, s) = signed_sum(b, signed);
    if neg { b.neg(s) } else { s }
}

/// A sum of signed values as (overall sign, value): positive terms first, then subtractions.
fn signed_sum(b: &mut Builder, list: Vec<(bool, Val)>) -> (bool, Val) {
    let all_neg = list.iter().all(|(n, _)| *n);
    let mut acc: Option<Val> = None;
    for (_, v) in list.iter().filter(|(n, _)| !*n || all_neg) {
        acc = Some(match acc {
            None => *v,
            Some(a) => b.add(a, *v),
        });
    }
    if !all_neg {
        for (_, v) in list.iter().filter(|(n, _)| *n) {
            let a = acc.expect("a positive term comes first");
            acc = Some(b.sub(a, *v));
        }
    }
    (all_neg, acc.unwrap_or_else(|| b.constant(0.0)))
}
