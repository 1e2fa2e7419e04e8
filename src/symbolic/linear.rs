//! Linear decomposition: `e = r + sum_s c_s v_s` for expressions linear in a set of leaves `v_s`, in one
//! pass over the shared DAG (used for mass matrices, where the `v_s` are the speed derivatives).

use super::construct::{ProductBuilder, SumBuilder};
use super::expr::{Expr, IdMap, Node};
use super::traverse::postorder;
use crate::Error;

/// A node's parts: the remainder and the coefficient of each variable (sparse, by variable index).
#[derive(Clone)]
struct Parts {
    rest: Expr,
    coeffs: Vec<(usize, Expr)>,
}

/// Splits each of `exprs` as `rest + sum_s coeffs[s] * vars[s]`, exactly and without expansion, where no
/// `rest` or coefficient contains a variable.
///
/// ```
/// use symdyn::symbolic::{Symbol, linear_decompose};
/// let (m, x, y) = (Symbol::constant("m").expr(), Symbol::coordinate("x"), Symbol::coordinate("y"));
/// let e = &m * x.dt_n(2) + x.expr().cos() * y.dt_n(2) + y.expr();
/// let (rest, coeffs) = linear_decompose(&[e], &[x.dt_n(2), y.dt_n(2)]).unwrap();
/// assert_eq!(rest[0], y.expr());
/// assert_eq!(coeffs[0], vec![m, x.expr().cos()]);
/// ```
///
/// # Errors
/// [`Error::NotASymbol`] when a variable is not a leaf; [`Error::NotLinear`] naming a variable that
/// appears nonlinearly (squared, inside a function, or multiplied by another variable).
pub fn linear_decompose(exprs: &[Expr], vars: &[Expr]) -> Result<(Vec<Expr>, Vec<Vec<Expr>>), Error> {
    for v in vars {
        if v.as_symbol().is_none() {
            return Err(Error::NotASymbol { expr: v.brief(80) });
        }
    }
    let index: IdMap<usize> = vars.iter().enumerate().map(|(i, v)| (v.id(), i)).collect();
    let may = |e: &Expr| vars.iter().any(|v| v.as_symbol().is_some_and(|(s, k)| e.may_contain(s, k)));
    let roots: Vec<&Expr> = exprs.iter().collect();
    let order = postorder(&roots, may);
    let mut memo: IdMap<Parts> = IdMap::default();
    let plain = |e: &Expr| Parts { rest: e.clone(), coeffs: Vec::new() };
    for e in &order {
        let parts = if let Some(&i) = index.get(&e.id()) {
            Parts { rest: Expr::zero(), coeffs: vec![(i, Expr::one())] }
        } else if !may(e) {
            plain(e)
        } else {
            match e.node() {
                Node::Add(c, ts) => {
                    let mut rest = SumBuilder::with_constant(c.clone());
                    let mut coeffs: Vec<(usize, SumBuilder)> = Vec::new();
                    for (t, k) in ts.iter() {
                        let p = &memo[&t.id()];
                        rest.add(&p.rest, k);
                        for (i, ci) in &p.coeffs {
                            match coeffs.iter_mut().find(|(j, _)| j == i) {
                                Some((_, b)) => b.add(ci, k),
                                None => {
                                    let mut b = SumBuilder::default();
                                    b.add(ci, k);
                                    coeffs.push((*i, b));
                                }
                            }
                        }
                    }
                    let mut coeffs: Vec<(usize, Expr)> = coeffs.into_iter().map(|(i, b)| (i, b.finish())).collect();
                    coeffs.retain(|(_, c)| !c.is_zero());
                    Parts { rest: rest.finish(), coeffs }
                }
                Node::Mul(c, fs) => {
                    let linear: Vec<usize> =
                        (0..fs.len()).filter(|j| !memo[&fs[*j].0.id()].coeffs.is_empty()).collect();
                    // A factor can hold a variable whose coefficients cancel inside it (a sum not
                    // canonicalized to show the cancellation): its remainder, not the factor, goes on.
                    let changed = fs.iter().any(|(b, _)| memo[&b.id()].rest != *b);
                    match linear[..] {
                        [] if !changed => plain(e),
                        [] => {
                            let mut p = ProductBuilder::with_coeff(c.clone());
                            for (b, k) in fs.iter() {
                                p.push(&memo[&b.id()].rest, k);
                            }
                            plain(&p.finish())
                        }
                        [j] if fs[j].1.is_one() => {
                            let mut others = ProductBuilder::with_coeff(c.clone());
                            for (i, (b, k)) in fs.iter().enumerate() {
                                if i != j {
                                    others.push(&memo[&b.id()].rest, k);
                                }
                            }
                            let p = others.finish();
                            let inner = &memo[&fs[j].0.id()];
                            Parts {
                                rest: p.mul_expr(&inner.rest),
                                coeffs: inner.coeffs.iter().map(|(i, ci)| (*i, p.mul_expr(ci))).collect(),
                            }
                        }
                        _ => return Err(not_linear(vars, &memo[&fs[linear[0]].0.id()])),
                    }
                }
                Node::Fun(f, args) => match args.iter().find(|a| !memo[&a.id()].coeffs.is_empty()) {
                    Some(a) => return Err(not_linear(vars, &memo[&a.id()])),
                    None if args.iter().all(|a| memo[&a.id()].rest == *a) => plain(e),
                    None => {
                        let rests: Vec<Expr> = args.iter().map(|a| memo[&a.id()].rest.clone()).collect();
                        plain(&Expr::apply(*f, &rests))
                    }
                },
                _ => plain(e),
            }
        };
        memo.insert(e.id(), parts);
    }
    let mut rests = Vec::with_capacity(exprs.len());
    let mut coeffs = Vec::with_capacity(exprs.len());
    for e in exprs {
        let p = &memo[&e.id()];
        rests.push(p.rest.clone());
        let mut row = vec![Expr::zero(); vars.len()];
        for (i, c) in &p.coeffs {
            row[*i] = c.clone();
        }
        coeffs.push(row);
    }
    Ok((rests, coeffs))
}

fn not_linear(vars: &[Expr], p: &Parts) -> Error {
    Error::NotLinear { var: vars[p.coeffs[0].0].brief(80) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::Symbol;

    #[test]
    fn agrees_with_differentiation_and_rejects_nonlinear_terms() {
        let (a, x, y) = (Symbol::constant("a"), Symbol::coordinate("x"), Symbol::coordinate("y"));
        let (xd, yd) = (x.dt_n(2), y.dt_n(2));
        let shared = (a.expr() + x.expr()).sin();
        let e = &shared * (&xd * 2 + a.expr() * &yd + 1) - &xd * x.expr().cos();
        let (rest, c) = linear_decompose(std::slice::from_ref(&e), &[xd.clone(), yd.clone()]).unwrap();
        assert_eq!(c[0][0].expand().unwrap(), e.diff(&xd).unwrap().expand().unwrap());
        assert_eq!(c[0][1].expand().unwrap(), e.diff(&yd).unwrap().expand().unwrap());
        assert_eq!(
            rest[0].expand().unwrap(),
            e.subs(&[(xd.clone(), Expr::zero()), (yd.clone(), Expr::zero())]).expand().unwrap()
        );
        assert!(matches!(linear_decompose(&[xd.powi(2)], std::slice::from_ref(&xd)), Err(Error::NotLinear { .. })));
        assert!(matches!(linear_decompose(&[&xd * &yd], &[xd.clone(), yd.clone()]), Err(Error::NotLinear { .. })));
        assert!(matches!(linear_decompose(&[xd.sin()], std::slice::from_ref(&xd)), Err(Error::NotLinear { .. })));
    }

    #[test]
    fn a_variable_whose_coefficients_cancel_inside_a_factor_leaves_no_trace() {
        // (x'' (1 + a) - x'' - a x'' + b) is b, but its terms are kept apart by the product structure
        // (not expanded): the remainder must not carry x'' (compiled, it was an unbound leaf).
        let (a, b, x) = (Symbol::constant("a"), Symbol::constant("b"), Symbol::coordinate("x"));
        let xd = x.dt_n(2);
        let inner = &xd * (a.expr() + 1) - &xd - a.expr() * &xd + b.expr();
        let e = x.expr().cos() * (&inner * &inner) + (inner.clone() * 2).sin();
        let (rest, c) = linear_decompose(std::slice::from_ref(&e), std::slice::from_ref(&xd)).unwrap();
        assert!(c[0][0].is_zero());
        assert!(!rest[0].contains(&xd), "{}", rest[0]);
        let b2 = b.expr().powi(2);
        assert_eq!(rest[0], x.expr().cos() * b2 + (b.expr() * 2).sin());
    }
}
