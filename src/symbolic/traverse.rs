//! Iterative traversal of the expression DAG: children before parents, every shared node once.
//!
//! Every pass that maps an expression (derivative, substitution, expansion, evaluation) goes through
//! [`postorder`] and a memo keyed by node id, so its cost is linear in the number of distinct nodes and no
//! pass recurses on the call stack (a chain of 10^5 nested nodes is fine).

use super::expr::{Expr, IdMap};
use std::collections::HashSet;
use std::hash::BuildHasherDefault;

/// The distinct nodes reachable from `roots`, children before parents. Nodes for which `descend` returns
/// false are listed but their children are not visited (unless reached another way).
///
/// ```
/// use symdyn::symbolic::{Symbol, postorder};
/// let x = Symbol::constant("x").expr();
/// let s = x.sin();
/// let e = &s * &s + &s; // sin(x) is one node, shared
/// let nodes = postorder(&[&e], |_| true);
/// assert_eq!(nodes.last(), Some(&e));
/// assert_eq!(nodes.iter().filter(|n| **n == s).count(), 1);
/// ```
pub fn postorder(roots: &[&Expr], mut descend: impl FnMut(&Expr) -> bool) -> Vec<Expr> {
    let mut seen: HashSet<u64, BuildHasherDefault<super::expr::IdHasher>> = HashSet::default();
    let mut out = Vec::new();
    let mut stack: Vec<(Expr, usize, bool)> = Vec::new();
    for r in roots {
        if !seen.insert(r.id()) {
            continue;
        }
        let d = descend(r);
        stack.push(((*r).clone(), 0, d));
        while let Some((node, i, d)) = stack.last_mut() {
            if *d && *i < node.child_count() {
                let c = node.child(*i).clone();
                *i += 1;
                if seen.insert(c.id()) {
                    let dc = descend(&c);
                    stack.push((c, 0, dc));
                }
            } else {
                let (node, _, _) = stack.pop().expect("non-empty");
                out.push(node);
            }
        }
    }
    out
}

/// Maps every node reachable from `roots` bottom-up: `f(node, memo)` is called once per distinct node with
/// the results of its children already in `memo`. Nodes for which `leaf` returns `Some` are not descended
/// into and take that value.
pub(crate) fn map_dag<T: Clone>(
    roots: &[&Expr],
    mut leaf: impl FnMut(&Expr) -> Option<T>,
    mut f: impl FnMut(&Expr, &IdMap<T>) -> T,
) -> IdMap<T> {
    let mut memo: IdMap<T> = IdMap::default();
    let mut pre: IdMap<T> = IdMap::default();
    let order = postorder(roots, |e| match leaf(e) {
        Some(v) => {
            pre.insert(e.id(), v);
            false
        }
        None => true,
    });
    for e in &order {
        let v = match pre.remove(&e.id()) {
            Some(v) => v,
            None => f(e, &memo),
        };
        memo.insert(e.id(), v);
    }
    memo
}

/// Rebuilds `roots` bottom-up: nodes for which `replace` gives `Some` become that expression; every other
/// node is rebuilt from its mapped children through the canonical constructors.
pub(crate) fn rewrite(roots: &[&Expr], replace: impl FnMut(&Expr) -> Option<Expr>) -> Vec<Expr> {
    let memo = map_dag(roots, replace, |e, memo| e.rebuild(|c| memo[&c.id()].clone()));
    roots.iter().map(|r| memo[&r.id()].clone()).collect()
}
