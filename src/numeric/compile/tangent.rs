//! Forward-mode differentiation of a tape into a tape: every instruction's value and its derivatives
//! along chosen inputs, as straight-line code (for emitted linearizations, where no dual-number type
//! exists on the other side).

use super::tape::{Builder, Instr, Tape, Val};
use crate::symbolic::Func;

/// A tape computing `tape`'s outputs, then, for each of its first `rows` outputs `o` in order, `d o /
/// d input[k]` for each `k` of `wrt` in order (row-major: `rows x wrt.len()`). Zero derivatives are
/// not computed (a tangent is absent until an input along `wrt` reaches it).
pub(crate) fn with_tangents(tape: &Tape, wrt: &[usize], rows: usize) -> Tape {
    let ni = tape.n_inputs();
    let nd = wrt.len();
    let mut b = Builder::new(ni);
    let mut val: Vec<Val> = (0..ni).map(|i| b.input(i)).collect();
    let mut tan: Vec<Vec<Option<Val>>> =
        (0..ni).map(|i| (0..nd).map(|k| (wrt[k] == i).then(|| b.constant(1.0))).collect()).collect();
    for c in tape.constants() {
        let v = b.constant(*c);
        val.push(v);
        tan.push(vec![None; nd]);
    }
    // `a * x + y` with absent terms skipped.
    fn scaled(b: &mut Builder, k: Val, x: Option<Val>) -> Option<Val> {
        x.map(|x| b.mul(k, x))
    }
    fn plus(b: &mut Builder, x: Option<Val>, y: Option<Val>) -> Option<Val> {
        match (x, y) {
            (Some(x), Some(y)) => Some(b.add(x, y)),
            (x, None) => x,
            (None, y) => y,
        }
    }
    fn minus(b: &mut Builder, x: Option<Val>, y: Option<Val>) -> Option<Val> {
        match (x, y) {
            (Some(x), Some(y)) => Some(b.sub(x, y)),
            (x, None) => x,
            (None, Some(y)) => Some(b.neg(y)),
        }
    }
    for ins in tape.instructions() {
        let v = |s: u32| val[s as usize];
        let t = |s: u32, k: usize| tan[s as usize][k];
        let (value, tangent): (Val, Vec<Option<Val>>) = match *ins {
            Instr::Add(a, c) => {
                let r = b.add(v(a), v(c));
                (r, (0..nd).map(|k| plus(&mut b, t(a, k), t(c, k))).collect())
            }
            Instr::Sub(a, c) => {
                let r = b.sub(v(a), v(c));
                (r, (0..nd).map(|k| minus(&mut b, t(a, k), t(c, k))).collect())
            }
            Instr::Mul(a, c) => {
                let r = b.mul(v(a), v(c));
                let tg = (0..nd)
                    .map(|k| {
                        let x = scaled(&mut b, v(c), t(a, k));
                        let y = scaled(&mut b, v(a), t(c, k));
                        plus(&mut b, x, y)
                    })
                    .collect();
                (r, tg)
            }
            Instr::Div(a, c) => {
                // d(a / c) = (da - r dc) / c
                let r = b.div(v(a), v(c));
                let tg = (0..nd)
                    .map(|k| {
                        let y = scaled(&mut b, r, t(c, k));
                        minus(&mut b, t(a, k), y).map(|n| b.div(n, v(c)))
                    })
                    .collect();
                (r, tg)
            }
            Instr::Neg(a) => {
                let r = b.neg(v(a));
                (r, (0..nd).map(|k| t(a, k).map(|x| b.neg(x))).collect())
            }
            Instr::Sqrt(a) => {
                // d sqrt(a) = da / (2 r)
                let r = b.sqrt(v(a));
                let two = b.constant(2.0);
                let den = b.mul(two, r);
                (r, (0..nd).map(|k| t(a, k).map(|x| b.div(x, den))).collect())
            }
            Instr::Powi(a, n) => {
                let r = b.powi(v(a), n);
                let lower = b.powi(v(a), n - 1);
                let kn = b.constant(f64::from(n));
                let f = b.mul(kn, lower);
                (r, (0..nd).map(|k| scaled(&mut b, f, t(a, k))).collect())
            }
            Instr::Powf(a, c) => {
                // d a^c = r (dc ln a + c da / a)
                let r = b.powf(v(a), v(c));
                let ln = b.call(Func::Ln, v(a));
                let q = b.div(v(c), v(a));
                let tg = (0..nd)
                    .map(|k| {
                        let x = scaled(&mut b, ln, t(c, k));
                        let y = scaled(&mut b, q, t(a, k));
                        plus(&mut b, x, y).map(|s| b.mul(r, s))
                    })
                    .collect();
                (r, tg)
            }
            Instr::Atan2(a, c) => {
                // d atan2(a, c) = (c da - a dc) / (a^2 + c^2)
                let r = b.atan2(v(a), v(c));
                let (a2, c2) = (b.mul(v(a), v(a)), b.mul(v(c), v(c)));
                let den = b.add(a2, c2);
                let tg = (0..nd)
                    .map(|k| {
                        let x = scaled(&mut b, v(c), t(a, k));
                        let y = scaled(&mut b, v(a), t(c, k));
                        minus(&mut b, x, y).map(|n| b.div(n, den))
                    })
                    .collect();
                (r, tg)
            }
            Instr::Call(f, a) => {
                let r = b.call(f, v(a));
                let d = match f {
                    Func::Sin => Some(b.call(Func::Cos, v(a))),
                    Func::Cos => {
                        let s = b.call(Func::Sin, v(a));
                        Some(b.neg(s))
                    }
                    Func::Tan => {
                        let one = b.constant(1.0);
                        let r2 = b.mul(r, r);
                        Some(b.add(one, r2))
                    }
                    Func::Exp => Some(r),
                    Func::Ln => {
                        let one = b.constant(1.0);
                        Some(b.div(one, v(a)))
                    }
                    Func::Abs => Some(b.call(Func::Sign, v(a))),
                    Func::Sign => None,
                    Func::Atan2 => {
                        // atan2(a, 1): 1 / (1 + a^2)
                        let one = b.constant(1.0);
                        let a2 = b.mul(v(a), v(a));
                        let den = b.add(one, a2);
                        Some(b.div(one, den))
                    }
                };
                (r, (0..nd).map(|k| d.and_then(|d| scaled(&mut b, d, t(a, k)))).collect())
            }
            Instr::MulAdd(x, y, z) | Instr::SubMul(x, y, z) | Instr::MulSub(x, y, z) => {
                let p = b.mul(v(x), v(y));
                let dp: Vec<Option<Val>> = (0..nd)
                    .map(|k| {
                        let u = scaled(&mut b, v(y), t(x, k));
                        let w = scaled(&mut b, v(x), t(y, k));
                        plus(&mut b, u, w)
                    })
                    .collect();
                match *ins {
                    Instr::MulAdd(..) => {
                        let r = b.add(p, v(z));
                        (r, (0..nd).map(|k| plus(&mut b, dp[k], t(z, k))).collect())
                    }
                    Instr::SubMul(..) => {
                        let r = b.sub(v(z), p);
                        (r, (0..nd).map(|k| minus(&mut b, t(z, k), dp[k])).collect())
                    }
                    _ => {
                        let r = b.sub(p, v(z));
                        (r, (0..nd).map(|k| minus(&mut b, dp[k], t(z, k))).collect())
                    }
                }
            }
        };
        val.push(value);
        tan.push(tangent);
    }
    let mut outs: Vec<Val> = tape.output_slots().iter().map(|s| val[*s as usize]).collect();
    let zero = b.constant(0.0);
    for s in &tape.output_slots()[..rows] {
        for k in 0..nd {
            outs.push(tan[*s as usize][k].unwrap_or(zero));
        }
    }
    b.finish(&outs)
}
