//! Many states in one call: the state derivative of `m` states at once, the tape run once per group of
//! [`LANES`] states with every slot holding that many values side by side (structure of arrays), so
//! each instruction is dispatched once per group and its arithmetic is a short loop the compiler turns
//! into vector instructions.

use super::layout::Parameters;
use super::rhs::StateDerivative;
use crate::Error;
use crate::numeric::compile::scalar::Scalar;
use crate::numeric::compile::tape::{Tape, Workspace};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// States evaluated side by side in one run of the tape.
pub const LANES: usize = 8;

/// [`LANES`] values side by side: the tape's slots in a batched run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Lanes {
        let mut r = self.0;
        for v in &mut r {
            *v = f(*v);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn zip(self, o: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
        let mut r = self.0;
        for i in 0..LANES {
            r[i] = f(r[i], o.0[i]);
        }
        Lanes(r)
    }
}

macro_rules! lanes_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lanes_op!(Add, add, +);
lanes_op!(Sub, sub, -);
lanes_op!(Mul, mul, *);
lanes_op!(Div, div, /);

impl Neg for Lanes {
    type Output = Lanes;
    #[inline]
    fn neg(self) -> Lanes {
        self.map(|a| -a)
    }
}

impl Scalar for Lanes {
    #[inline]
    fn from_f64(x: f64) -> Lanes {
        Lanes([x; LANES])
    }
    /// The first lane.
    #[inline]
    fn value(self) -> f64 {
        self.0[0]
    }
    fn sin(self) -> Lanes {
        self.map(f64::sin)
    }
    fn cos(self) -> Lanes {
        self.map(f64::cos)
    }
    fn tan(self) -> Lanes {
        self.map(f64::tan)
    }
    fn exp(self) -> Lanes {
        self.map(f64::exp)
    }
    fn ln(self) -> Lanes {
        self.map(f64::ln)
    }
    fn abs(self) -> Lanes {
        self.map(f64::abs)
    }
    fn sign(self) -> Lanes {
        self.map(<f64 as Scalar>::sign)
    }
    fn sqrt(self) -> Lanes {
        self.map(f64::sqrt)
    }
    fn powi(self, n: i32) -> Lanes {
        self.map(|a| a.powi(n))
    }
    fn powf(self, e: Lanes) -> Lanes {
        self.zip(e, f64::powf)
    }
    fn atan2(self, x: Lanes) -> Lanes {
        self.zip(x, f64::atan2)
    }
}

/// What [`StateDerivative::eval_batch`] works in: the state derivative's tape with the solve of
/// `M u' = f` fused in, and its slots, made once by [`StateDerivative::batch_workspace`].
pub struct BatchWorkspace {
    fused: Tape,
    slots: Workspace<Lanes>,
    /// One state's pivots, for the checks.
    pivots: Vec<f64>,
    /// The tape of the state derivative that made it.
    owner: u64,
    /// For the states whose pivots the fused tape cannot use: the interpreter's storage.
    single: super::rhs::RhsWorkspace,
}

impl StateDerivative {
    /// `x`, `r` and `dx` hold `m` states' worth.
    fn check_batch_lengths(&self, m: usize, x: &[f64], r: &[f64], dx: &[f64]) -> Result<(), Error> {
        let (nx, nr) = (self.layout().n_states(), self.layout().n_inputs());
        for (what, len, per) in
            [("batch states", x.len(), nx), ("batch inputs", r.len(), nr), ("batch derivatives", dx.len(), nx)]
        {
            if len != m * per {
                return Err(Error::LengthMismatch { what, expected: m * per, got: len });
            }
        }
        Ok(())
    }

    /// A workspace for [`StateDerivative::eval_batch`] (it compiles the fused tape once).
    pub fn batch_workspace(&self) -> BatchWorkspace {
        let fused = self.fused_tape();
        let slots = fused.workspace::<Lanes>();
        let (nm, na) = self.n_pivots();
        BatchWorkspace { fused, slots, pivots: vec![0.0; nm + na], owner: self.tape().id, single: self.workspace() }
    }

    /// `x'` of `m` states at once: `t` holds `m` times, `x` the `m` states one after the other
    /// (`m * n_states` values), `r` their inputs likewise (`m * n_inputs`), `dx` receives the `m`
    /// derivatives in the same order. The parameters are shared. Each state is checked as by
    /// [`StateDerivative::eval`], and an error names the state it comes from (its index in the batch
    /// and its values). No allocation. Any model, constrained or not: a state whose pivots the fused
    /// tape cannot use (an indefinite mass matrix, constraints that need pivoting there) is answered
    /// by the interpreter, as [`StateDerivative::eval`] would.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::StateDerivative;
    /// let cp = symdyn::models::cart_pole();
    /// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    /// let p = rhs.layout().parameters_from(&cp.parameters())?;
    /// let mut ws = rhs.batch_workspace();
    /// let x = [0.0, 0.1, 0.0, 0.0, 0.5, -0.2, 1.0, 0.3]; // two states
    /// let mut dx = [0.0; 8];
    /// rhs.eval_batch(&mut ws, &[0.0, 0.0], &x, &[0.0, 1.0], &p, &mut dx)?;
    /// let mut one = [0.0; 4];
    /// rhs.eval(&mut rhs.workspace(), 0.0, &x[4..], &[1.0], &p, &mut one)?;
    /// assert!(one.iter().zip(&dx[4..]).all(|(a, b)| (a - b).abs() < 1e-12));
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for slices of other lengths; [`Error::ForeignWorkspace`] for a
    /// workspace another state derivative made; and per state, as for [`StateDerivative::eval`]
    /// (non-finite values, a singular or ill-conditioned mass matrix, a non-finite result), with
    /// [`Error::InBatch`] giving the state's index.
    pub fn eval_batch(
        &self,
        ws: &mut BatchWorkspace,
        t: &[f64],
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        dx: &mut [f64],
    ) -> Result<(), Error> {
        let l = self.layout();
        let (nx, nr) = (l.n_states(), l.n_inputs());
        let m = t.len();
        self.check_batch_lengths(m, x, r, dx)?;
        if ws.owner != self.tape().id || !ws.slots.belongs_to(&ws.fused) {
            return Err(Error::ForeignWorkspace { what: "batch state derivative", maker: "batch_workspace" });
        }
        let at = |k: usize, e: Error| Error::InBatch { index: k, source: Box::new(e) };
        let pv = p.check(l)?;
        for k in 0..m {
            let (xs, rs) = (&x[k * nx..(k + 1) * nx], &r[k * nr..(k + 1) * nr]);
            // The checks of `eval`, the parameters' once for all.
            l.check_state(xs).map_err(|e| at(k, e))?;
            if let Some(i) = rs.iter().position(|v| !v.is_finite()) {
                return Err(at(k, Error::NonFiniteValue { what: "inputs", index: i, value: rs[i] }));
            }
            if !t[k].is_finite() {
                return Err(at(k, Error::NonFiniteValue { what: "t", index: 0, value: t[k] }));
            }
        }
        let ni = l.n_compiled_inputs();
        let BatchWorkspace { fused, slots: work, pivots, single, .. } = ws;
        let outs = fused.output_slots();
        for start in (0..m).step_by(LANES) {
            let lanes = (m - start).min(LANES);
            // The group's inputs, lane by lane (a short last group repeats its last state).
            let lane = |j: usize| start + j.min(lanes - 1);
            let inputs = work.inputs_mut(ni);
            for (i, slot) in inputs.iter_mut().enumerate() {
                *slot = Lanes(std::array::from_fn(|j| {
                    let k = lane(j);
                    if i < nx {
                        x[k * nx + i]
                    } else if i < nx + nr {
                        r[k * nr + i - nx]
                    } else if i < ni - 1 {
                        pv[i - nx - nr]
                    } else {
                        t[k]
                    }
                }));
            }
            fused.run_in_place(work);
            let slots = work.slots();
            for j in 0..lanes {
                let k = start + j;
                let xs = &x[k * nx..(k + 1) * nx];
                for (i, d) in pivots.iter_mut().enumerate() {
                    *d = slots[outs[nx + i] as usize].0[j];
                }
                match self.check_pivots(pivots, xs) {
                    Ok(_) => {}
                    // An indefinite `M`, or constraints whose elimination needs pivoting: the
                    // interpreter answers for this state (LU with pivoting), or names the error.
                    Err(Error::SingularMassMatrix { .. } | Error::ConstraintSingular { .. }) => {
                        let (rs, out) = (&r[k * nr..(k + 1) * nr], &mut dx[k * nx..(k + 1) * nx]);
                        self.eval(single, t[k], xs, rs, p, out).map_err(|e| at(k, e))?;
                        continue;
                    }
                    Err(e) => return Err(at(k, e)),
                }
                for i in 0..nx {
                    let v = slots[outs[i] as usize].0[j];
                    if !v.is_finite() {
                        return Err(at(
                            k,
                            Error::NonFinite {
                                value: v,
                                expr: format!("d/dt {} at {}", l.state_names()[i], l.describe_state(xs)),
                            },
                        ));
                    }
                    dx[k * nx + i] = v;
                }
            }
        }
        Ok(())
    }
}

#[cfg(feature = "rayon")]
impl StateDerivative {
    /// [`StateDerivative::eval_batch`] across threads (feature `rayon`): the `m` states split into at
    /// most `workspaces.len()` contiguous parts (whole groups of [`LANES`]), each evaluated on rayon's
    /// pool with a workspace of its own; one workspace per core is the usual choice. The answers, and
    /// the errors (the index is the state's in the whole batch), are those of `eval_batch`; when
    /// several parts fail, the error of the first failing part in the batch's order is returned.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::StateDerivative;
    /// let cp = symdyn::models::cart_pole();
    /// let rhs = StateDerivative::new(&kane(&cp.model)?)?;
    /// let p = rhs.layout().parameters_from(&cp.parameters())?;
    /// let mut pool = vec![rhs.batch_workspace(), rhs.batch_workspace()];
    /// let m = 100;
    /// let x: Vec<f64> = (0..m).flat_map(|k| [0.0, 0.01 * k as f64, 0.0, 0.0]).collect();
    /// let mut dx = vec![0.0; 4 * m];
    /// rhs.eval_batch_parallel(&mut pool, &vec![0.0; m], &x, &vec![0.0; m], &p, &mut dx)?;
    /// let mut one = [0.0; 4];
    /// rhs.eval(&mut rhs.workspace(), 0.0, &x[4 * 77..4 * 78], &[0.0], &p, &mut one)?;
    /// assert!(one.iter().zip(&dx[4 * 77..4 * 78]).all(|(a, b)| (a - b).abs() < 1e-12));
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for no workspaces; otherwise as for [`StateDerivative::eval_batch`].
    pub fn eval_batch_parallel(
        &self,
        workspaces: &mut [BatchWorkspace],
        t: &[f64],
        x: &[f64],
        r: &[f64],
        p: &Parameters,
        dx: &mut [f64],
    ) -> Result<(), Error> {
        use rayon::prelude::*;
        if workspaces.is_empty() {
            return Err(Error::InvalidOption { what: "eval_batch_parallel with no workspaces".into() });
        }
        let l = self.layout();
        let (nx, nr) = (l.n_states(), l.n_inputs());
        let m = t.len();
        self.check_batch_lengths(m, x, r, dx)?;
        if m == 0 {
            return Ok(());
        }
        if nx == 0 {
            // No states (every body welded to the ground): nothing to split across threads, and
            // chunks of zero length are not chunks.
            return self.eval_batch(&mut workspaces[0], t, x, r, p, dx);
        }
        let part = m.div_ceil(workspaces.len()).next_multiple_of(LANES);
        let results: Vec<Result<(), Error>> =
            dx.par_chunks_mut(part * nx)
                .zip(workspaces.par_iter_mut())
                .enumerate()
                .map(|(k, (d, ws))| {
                    let (start, end) = (k * part, ((k + 1) * part).min(m));
                    self.eval_batch(ws, &t[start..end], &x[start * nx..end * nx], &r[start * nr..end * nr], p, d)
                        .map_err(|e| match e {
                            Error::InBatch { index, source } => Error::InBatch { index: start + index, source },
                            other => other,
                        })
                })
                .collect();
        results.into_iter().collect()
    }
}
