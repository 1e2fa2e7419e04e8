//! Direct lowering: each node of the expression DAG becomes the few instructions its structure names,
//! every shared node once. Linear in the DAG's size, where [`crate::numeric::lower`]'s polynomial sharing pass
//! expands products of sums first: that finds more sharing in the small, flattened equations of chains,
//! but on large nested ones (a bicycle's rolling constraints) the expansion is what costs, in time and in
//! instructions.

use super::tape::{Builder, Tape, Val};
use crate::Error;
use crate::symbolic::{Expr, Func, Node, postorder};
use std::collections::HashMap;

/// Compiles `roots` over `n_inputs` inputs, `leaf` giving each symbol leaf's input slot.
pub(crate) fn lower_direct(
    roots: &[Expr],
    n_inputs: usize,
    leaf: &dyn Fn(&Expr) -> Result<usize, Error>,
) -> Result<Tape, Error> {
    let refs: Vec<&Expr> = roots.iter().collect();
    let order = postorder(&refs, |_| true);
    let mut b = Builder::new(n_inputs);
    let mut val: HashMap<u64, Val> = HashMap::with_capacity(order.len());
    for e in &order {
        let v = match e.node() {
            Node::Num(x) => b.constant(x.to_f64()),
            Node::Sym(..) => b.input(leaf(e)?),
            Node::Add(c, terms) => {
                let mut acc: Option<Val> = None;
                for (t, k) in terms.iter() {
                    let tv = val[&t.id()];
                    let kf = k.to_f64();
                    acc = Some(match acc {
                        None if kf == 1.0 => tv,
                        None if kf == -1.0 => b.neg(tv),
                        None => {
                            let kc = b.constant(kf);
                            b.mul(kc, tv)
                        }
                        Some(a) if kf == 1.0 => b.add(a, tv),
                        Some(a) if kf == -1.0 => b.sub(a, tv),
                        Some(a) => {
                            let kc = b.constant(kf);
                            let m = b.mul(kc, tv);
                            b.add(a, m)
                        }
                    });
                }
                let a = acc.unwrap_or_else(|| b.constant(0.0));
                if c.is_zero() {
                    a
                } else {
                    let cv = b.constant(c.to_f64());
                    b.add(a, cv)
                }
            }
            Node::Mul(c, factors) => {
                // Positive powers in the numerator, negative ones in one denominator: one division.
                let (mut num, mut den): (Option<Val>, Option<Val>) = (None, None);
                let mul_into = |b: &mut Builder, slot: &mut Option<Val>, v: Val| {
                    *slot = Some(match *slot {
                        None => v,
                        Some(a) => b.mul(a, v),
                    });
                };
                for (base, ex) in factors.iter() {
                    let bv = val[&base.id()];
                    // A float exponent that is an integer or a half is treated as the exact one.
                    let ex = ex.to_exact().unwrap_or_else(|| ex.clone());
                    let (v, inverse) = match ex.as_i64() {
                        Some(n) if n > 0 => (b.powi_wide(bv, n), false),
                        // Negative powers go to the one denominator while their negation is an i64.
                        Some(n) if n != i64::MIN => (b.powi_wide(bv, -n), true),
                        Some(n) => (b.powi_wide(bv, n), false),
                        None => {
                            let x = ex.to_f64();
                            if x == 0.5 {
                                (b.sqrt(bv), false)
                            } else if x == -0.5 {
                                (b.sqrt(bv), true)
                            } else if x > 0.0 {
                                let ec = b.constant(x);
                                (b.powf(bv, ec), false)
                            } else {
                                let ec = b.constant(-x);
                                (b.powf(bv, ec), true)
                            }
                        }
                    };
                    if inverse {
                        mul_into(&mut b, &mut den, v);
                    } else {
                        mul_into(&mut b, &mut num, v);
                    }
                }
                let cf = c.to_f64();
                let num = match (num, cf) {
                    (Some(n), 1.0) => n,
                    (Some(n), -1.0) => b.neg(n),
                    (Some(n), _) => {
                        let cc = b.constant(cf);
                        b.mul(cc, n)
                    }
                    (None, _) => b.constant(cf),
                };
                match den {
                    Some(d) => b.div(num, d),
                    None => num,
                }
            }
            Node::Fun(Func::Atan2, args) => b.atan2(val[&args[0].id()], val[&args[1].id()]),
            Node::Fun(f, args) => b.call(*f, val[&args[0].id()]),
            Node::Undefined(reason) => return Err(Error::Undefined { reason }),
        };
        val.insert(e.id(), v);
    }
    let outs: Vec<Val> = roots.iter().map(|r| val[&r.id()]).collect();
    Ok(b.finish(&outs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::Symbol;

    /// `e`, a function of one symbol, at `x`.
    fn value(e: &Expr, x: f64) -> f64 {
        let tape = lower_direct(std::slice::from_ref(e), 1, &|_| Ok(0)).unwrap();
        let mut ws = tape.workspace::<f64>();
        let mut out = [0.0];
        tape.eval(&mut ws, &[x], &mut out).unwrap();
        out[0]
    }

    #[test]
    fn integer_powers_beyond_i32_keep_their_exponent() {
        let x = Symbol::coordinate("x").expr();
        // Cast to i32, 4294967298 was 2 and 2147483648 was -2147483648.
        assert_eq!(value(&x.powi(4_294_967_298), 0.5), 0.0);
        assert_eq!(value(&x.powi(2_147_483_648), 0.5), 0.0);
        assert_eq!(value(&x.powi(2_147_483_648), 2.0), f64::INFINITY);
        assert_eq!(value(&x.powi(-2_147_483_649), 2.0), 0.0);
        assert_eq!(value(&x.powi((1 << 62) + 1), -1.0), -1.0);
        // The most negative exponent: its negation overflowed.
        assert_eq!(value(&x.powi(i64::MIN), -1.0), 1.0);
        assert_eq!(value(&x.powi(i64::MIN), 2.0), 0.0);
        // Small ones as before.
        assert_eq!(value(&x.powi(-3), 2.0), 0.125);
        assert_eq!(value(&x.powi(5), 2.0), 32.0);
    }
}
