//! Random sequences of public-API calls (expressions, calculus, simplification, frames, points, models,
//! compilation), 10,000 of them from a fixed seed: nothing panics, every failure is a typed error, and
//! wherever a value can be checked, the library agrees with a naive evaluator written here.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use symdyn::dynamics::{Body, ModelBuilder, kane};
use symdyn::kinematics::{Frame, Point};
use symdyn::numeric::Tape;
use symdyn::symbolic::{Bindings, Expr, Func, Limits, Node, Symbol};

/// Straightforward recursive evaluation of the expression tree (no sharing, no preparation).
fn naive(e: &Expr, vals: &[(Symbol, f64)], depth: usize) -> Option<f64> {
    if depth > 200 {
        return None;
    }
    Some(match e.node() {
        Node::Num(n) => n.to_f64(),
        Node::Sym(s, 0) => vals.iter().find(|(t, _)| t == s)?.1,
        Node::Sym(..) => return None,
        Node::Add(c, ts) => {
            let mut acc = c.to_f64();
            for (t, k) in ts.iter() {
                acc += k.to_f64() * naive(t, vals, depth + 1)?;
            }
            acc
        }
        Node::Mul(c, fs) => {
            let mut acc = c.to_f64();
            for (b, k) in fs.iter() {
                let v = naive(b, vals, depth + 1)?;
                acc *= match k.as_i64() {
                    Some(i) => v.powi(i as i32),
                    None => v.powf(k.to_f64()),
                };
            }
            acc
        }
        Node::Fun(f, args) => {
            let a = naive(&args[0], vals, depth + 1)?;
            match f {
                Func::Sin => a.sin(),
                Func::Cos => a.cos(),
                Func::Tan => a.tan(),
                Func::Exp => a.exp(),
                Func::Ln => a.ln(),
                Func::Abs => a.abs(),
                Func::Sign => a.signum(),
                Func::Atan2 => a.atan2(naive(&args[1], vals, depth + 1)?),
            }
        }
        Node::Undefined(_) => return None,
    })
}

fn close(a: f64, b: f64) -> bool {
    !a.is_finite() || !b.is_finite() || (a - b).abs() <= 1e-6 * (1.0 + a.abs().max(b.abs()))
}

fn run(ops: &[(u8, u8, u8, i8)]) -> Result<(), TestCaseError> {
    let syms = [Symbol::constant("a"), Symbol::constant("b"), Symbol::coordinate("q")];
    let vals: Vec<(Symbol, f64)> = syms.iter().cloned().zip([0.7, -1.3, 0.4]).collect();
    let mut pool: Vec<Expr> = syms.iter().map(Symbol::expr).chain([Expr::int(2), Expr::rational(1, 3)]).collect();
    let n = Frame::newtonian("N");
    let mut frames = vec![n.clone()];
    let mut points = vec![Point::fixed_in("O", &n)];
    let limits = Limits { max_terms: 500 };
    for &(op, i, j, k) in ops {
        let a = pool[i as usize % pool.len()].clone();
        let b = pool[j as usize % pool.len()].clone();
        let next: Option<Expr> = match op % 20 {
            0 => Some(&a + &b),
            1 => Some(&a * &b),
            2 => Some(&a - &b),
            3 => Some(&a / &b),
            4 => Some(a.powi(k as i64)),
            5 => Some(a.sin()),
            6 => Some(a.cos()),
            7 => Some(a.exp()),
            8 => Some(a.ln()),
            9 => Some(a.sqrt()),
            10 => a.diff(&syms[j as usize % 3].expr()).ok(),
            11 => Some(a.subs(&[(syms[j as usize % 3].expr(), b.clone())])),
            12 => a.expand_with(&limits).ok(),
            13 => a.trig_reduce_with(&limits).ok(),
            14 => a.simplify().ok(),
            15 => {
                let f = &frames[i as usize % frames.len()];
                let axis = [f.x(), f.y(), f.z()][j as usize % 3].clone() * (Expr::int(k as i64 % 3) + 1);
                if let Ok(g) = f.orient_axis(format!("F{}", frames.len()), &axis, &syms[2].expr()) {
                    frames.push(g);
                }
                None
            }
            16 => {
                let (f, g) = (&frames[i as usize % frames.len()], &frames[j as usize % frames.len()]);
                let d = f.x().dot(&g.y()).map_err(|e| TestCaseError::fail(format!("dot: {e}")))?;
                let m = f.dcm(g).map_err(|e| TestCaseError::fail(format!("dcm: {e}")))?;
                // The DCM is orthonormal wherever it is evaluated.
                let mut bind = Bindings::new();
                bind.set(&syms[2], 0.4);
                let mm = m.map(|e| e.eval(&bind).unwrap_or(f64::NAN));
                prop_assert!((mm * mm.transpose() - nalgebra::Matrix3::identity()).abs().max() < 1e-9);
                Some(d)
            }
            17 => {
                let p = &points[i as usize % points.len()];
                let f = &frames[j as usize % frames.len()];
                let q = p.locate(format!("P{}", points.len()), f.x() * a.clone());
                // Errors are fine (unknown velocities); panics are not.
                let _ = q.vel(&n);
                let _ = q.acc(&n);
                points.push(q);
                None
            }
            18 => {
                // A one-particle model on the latest point: builds, derives and compiles, or errs.
                let p = points[points.len() - 1].clone();
                let x = Symbol::coordinate("x");
                let moved = p.locate("M", n.x() * x.expr());
                if let Ok(model) =
                    ModelBuilder::new(&n).coordinates(&[x]).body(Body::particle("M", &moved, Expr::int(1))).build()
                    && let Ok(eom) = kane(&model)
                {
                    let _ = symdyn::numeric::StateDerivative::new(&eom);
                }
                None
            }
            _ => {
                // Compile a few pool entries and compare with the evaluator and the naive one.
                let roots: Vec<Expr> = pool.iter().rev().take(4).cloned().collect();
                let leaves: Vec<Expr> = syms.iter().map(Symbol::expr).collect();
                if let Ok(tape) = Tape::compile(&roots, &leaves) {
                    let mut ws = tape.workspace::<f64>();
                    let mut out = vec![0.0; roots.len()];
                    tape.eval(&mut ws, &[0.7, -1.3, 0.4], &mut out).map_err(|e| TestCaseError::fail(e.to_string()))?;
                    for (r, v) in roots.iter().zip(&out) {
                        if let Some(w) = naive(r, &vals, 0) {
                            prop_assert!(close(*v, w), "tape {v} vs naive {w} for {}", r.brief(200));
                        }
                    }
                }
                None
            }
        };
        if let Some(e) = next {
            let mut bind = Bindings::new();
            for (s, v) in &vals {
                bind.set(s, *v);
            }
            if let (Ok(v), Some(w)) = (e.eval(&bind), naive(&e, &vals, 0)) {
                prop_assert!(close(v, w), "eval {v} vs naive {w} for {}", e.brief(200));
            }
            let _ = e.to_string();
            let _ = e.latex();
            pool.push(e);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 10_000, rng_seed: RngSeed::Fixed(0xf022), failure_persistence: None, ..Config::default() })]

    #[test]
    fn random_call_sequences_never_panic(ops in proptest::collection::vec((any::<u8>(), any::<u8>(), any::<u8>(), -6i8..7), 1..24)) {
        run(&ops)?;
    }
}
