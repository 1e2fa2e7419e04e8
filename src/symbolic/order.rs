//! The canonical total order of expressions: it fixes operand order in sums and products, and so every
//! printed form, independently of creation order, addresses or threads.
//!
//! Numbers come first, then constants, time, sums, functions, functions of time (coordinates, speeds,
//! inputs) and products; products compare by their factors from the last, like monomials, so that
//! `x < x^2 < x*y`. Symbols compare by name (case-insensitively first), then by derivative order, and only
//! for equal names by their creation id.
//!
//! Comparison recurses at most [`DEPTH`] levels; below that, nodes compare by a structural hash built from
//! names and numbers (deterministic from run to run), so deep chains never exhaust the stack. For each
//! starting depth the order is total, so sorting the same operands always gives the same result.

use super::expr::{Expr, Node};
use super::number::Number;
use super::symbol::SymbolKind;
use std::cmp::Ordering;

fn rank(e: &Expr) -> u8 {
    match e.node() {
        Node::Num(_) => 0,
        Node::Sym(s, _) => match s.kind() {
            SymbolKind::Constant => 1,
            SymbolKind::Time => 2,
            _ => 5,
        },
        Node::Add(..) => 3,
        Node::Fun(..) => 4,
        Node::Mul(..) => 6,
        Node::Undefined(_) => 7,
    }
}

const DEPTH: u32 = 24;

/// Compares two expressions in the canonical order. `Equal` only for the same node.
pub fn cmp_expr(a: &Expr, b: &Expr) -> Ordering {
    cmp_at(a, b, DEPTH)
}

fn cmp_at(a: &Expr, b: &Expr, depth: u32) -> Ordering {
    if a == b {
        return Ordering::Equal;
    }
    if depth == 0 {
        let o = rank(a).cmp(&rank(b)).then(a.0.shash.cmp(&b.0.shash));
        if o != Ordering::Equal {
            return o;
        }
        // Equal hashes of different nodes (same-named symbols, or a collision): compare in full, which
        // terminates at the differing leaves.
        return cmp_at(a, b, DEPTH);
    }
    let depth = depth - 1;
    let (ra, rb) = (rank(a), rank(b));
    // Monomial comparison whenever a product meets a non-number: a lone factor is the list [(a, 1)].
    if (ra == 6 || rb == 6) && ra != 0 && rb != 0 && ra != 7 && rb != 7 {
        return cmp_monomials(a, b, depth);
    }
    if ra != rb {
        return ra.cmp(&rb);
    }
    match (a.node(), b.node()) {
        (Node::Num(x), Node::Num(y)) => x.cmp_value(y),
        (Node::Sym(s, k), Node::Sym(t, l)) => {
            let (n, m) = (s.name(), t.name());
            s.folded_name()
                .cmp(t.folded_name())
                .then_with(|| n.cmp(m))
                .then(k.cmp(l))
                .then(s.kind().cmp(&t.kind()))
                .then(s.id().cmp(&t.id()))
        }
        (Node::Add(c, ts), Node::Add(d, us)) => cmp_pairs_rev(ts, us, depth).then_with(|| c.cmp_value(d)),
        (Node::Fun(f, xs), Node::Fun(g, ys)) => f.cmp(g).then_with(|| cmp_lex(xs, ys, depth)),
        (Node::Undefined(r), Node::Undefined(s)) => r.cmp(s),
        _ => Ordering::Equal,
    }
}

fn cmp_lex(xs: &[Expr], ys: &[Expr], depth: u32) -> Ordering {
    for (x, y) in xs.iter().zip(ys) {
        let o = cmp_at(x, y, depth);
        if o != Ordering::Equal {
            return o;
        }
    }
    xs.len().cmp(&ys.len())
}

/// Compares `(expr, number)` lists from their last element backwards.
fn cmp_pairs_rev(xs: &[(Expr, Number)], ys: &[(Expr, Number)], depth: u32) -> Ordering {
    for ((x, k), (y, l)) in xs.iter().rev().zip(ys.iter().rev()) {
        let o = cmp_at(x, y, depth).then_with(|| k.cmp_value(l));
        if o != Ordering::Equal {
            return o;
        }
    }
    xs.len().cmp(&ys.len())
}

static ONE: Number = Number::ONE;

/// A product's `(base, exponent)` list, or a lone factor seen as the list `[(a, 1)]`, without cloning.
enum Factors<'a> {
    List(&'a [(Expr, Number)]),
    Single(&'a Expr),
}

impl<'a> Factors<'a> {
    fn len(&self) -> usize {
        match self {
            Factors::List(l) => l.len(),
            Factors::Single(_) => 1,
        }
    }
    fn get(&self, i: usize) -> (&'a Expr, &'a Number) {
        match self {
            Factors::List(l) => (&l[i].0, &l[i].1),
            Factors::Single(e) => (e, &ONE),
        }
    }
}

fn cmp_monomials(a: &Expr, b: &Expr, depth: u32) -> Ordering {
    fn split(e: &Expr) -> (Factors<'_>, &Number) {
        match e.node() {
            Node::Mul(c, fs) => (Factors::List(fs), c),
            _ => (Factors::Single(e), &ONE),
        }
    }
    let ((fa, ca), (fb, cb)) = (split(a), split(b));
    let (la, lb) = (fa.len(), fb.len());
    for k in 1..=la.min(lb) {
        let ((x, kx), (y, ky)) = (fa.get(la - k), fb.get(lb - k));
        let o = cmp_at(x, y, depth).then_with(|| kx.cmp_value(ky));
        if o != Ordering::Equal {
            return o;
        }
    }
    la.cmp(&lb).then_with(|| ca.cmp_value(cb))
}
