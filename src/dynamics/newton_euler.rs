//! Newton-Euler in the chapter's style: the free-body equations `F = m a` and
//! `M^{/cm} = I . alpha + w x I . w` of each body, with the unknown constraint forces a user names,
//! assembled into a linear system in the speed derivatives and the constraint unknowns and solved.
//!
//! This is the independent check of Kane and Lagrange: it uses no partial velocities and no energy.

use super::body::Body;
use super::load::Load;
use super::model::Model;
use crate::Error;
use crate::kinematics::{Frame, Point, Vector};
use crate::symbolic::{Bindings, Evaluator, Expr, Symbol, diff_many, solve_linear, subs_many};
use nalgebra::{DMatrix, DVector};

/// One scalar free-body equation, `residual = 0` (the chapter's `lhs = rhs` as `lhs - rhs`).
#[derive(Clone, Debug)]
pub struct FreeBodyEquation {
    /// Which body, law and direction: `"A: F = m a, n_x"`.
    pub label: String,
    /// The applied side minus the inertial side.
    pub residual: Expr,
}

/// The free-body analysis of a model: its applied loads and gravity on each body, plus the constraint
/// loads and unknowns a user names.
///
/// ```
/// use symdyn::models::cart_pole;
/// let cp = cart_pole();
/// let ne = cp.newton_euler();
/// assert_eq!(ne.equations().unwrap().len(), 5); // the chapter's five equations in five unknowns
/// ```
#[derive(Clone, Debug)]
pub struct NewtonEuler<'m> {
    model: &'m Model,
    extra: Vec<(usize, Load)>,
    unknowns: Vec<Symbol>,
}

/// The linear system `A z = b` of the free-body equations in the unknowns `z` (speed derivatives, then
/// the constraint unknowns).
#[derive(Clone, Debug)]
pub struct FreeBodySystem {
    /// The unknowns, in order.
    pub unknowns: Vec<Expr>,
    /// The coefficient matrix.
    pub a: DMatrix<Expr>,
    /// The right-hand side.
    pub b: Vec<Expr>,
}

impl<'m> NewtonEuler<'m> {
    /// The free-body analysis of `model`'s bodies with its own loads.
    pub fn new(model: &'m Model) -> NewtonEuler<'m> {
        NewtonEuler { model, extra: Vec::new(), unknowns: Vec::new() }
    }

    /// Adds a constraint (or any other) load acting on the body named `body`.
    ///
    /// # Errors
    /// [`Error::UnknownBody`] when the model has no such body.
    pub fn load_on(mut self, body: &str, load: Load) -> Result<NewtonEuler<'m>, Error> {
        let i = self
            .model
            .bodies()
            .iter()
            .position(|b| b.name() == body)
            .ok_or_else(|| Error::UnknownBody { name: body.into() })?;
        self.extra.push((i, load));
        Ok(self)
    }

    /// Names the unknown constraint measure numbers (`R_x`, `R_y`, `N`).
    pub fn unknowns(mut self, u: &[Symbol]) -> NewtonEuler<'m> {
        self.unknowns.extend_from_slice(u);
        self
    }

    /// The body an applied load of the model acts on: the particle at its point or the rigid body whose
    /// mass center is its point (forces), or the rigid body fixed in its frame (torques); failing those,
    /// the rigid body in whose frame the point (or the frame) is fixed (a joint point, a joint frame).
    /// `None` for a load on the ground (a point or frame fixed in N): the ground is no body.
    fn owner(&self, load: &Load) -> Result<Option<usize>, Error> {
        let bodies = self.model.bodies();
        let n = self.model.newtonian();
        let fixed_point = |p: &Point, f: &Frame| p.vel(f).is_ok_and(|v| v.is_zero());
        // Fixed in a body: its position from the mass centre does not change in the body's frame.
        let fixed_in = |p: &Point, b: &Body| match b {
            Body::Rigid(r) => p.pos_from(&r.mass_center).and_then(|v| v.dt(&r.frame)).is_ok_and(|v| v.is_zero()),
            Body::Particle(_) => false,
        };
        let fixed_frame = |a: &Frame, f: &Frame| a.ang_vel_in(f).is_ok_and(|w| w.is_zero());
        let found = match load {
            Load::Force { point, .. } => bodies.iter().position(|b| b.mass_center() == point).or_else(|| {
                if fixed_point(point, n) {
                    return None;
                }
                bodies.iter().position(|b| fixed_in(point, b))
            }),
            Load::Torque { frame, .. } => {
                bodies.iter().position(|b| matches!(b, Body::Rigid(r) if &r.frame == frame)).or_else(|| {
                    if fixed_frame(frame, n) {
                        return None;
                    }
                    bodies.iter().position(|b| matches!(b, Body::Rigid(r) if fixed_frame(frame, &r.frame)))
                })
            }
        };
        if found.is_none() {
            let on_ground = match load {
                Load::Force { point, .. } => fixed_point(point, n),
                Load::Torque { frame, .. } => fixed_frame(frame, n),
            };
            if on_ground {
                return Ok(None);
            }
        }
        found.map(Some).ok_or_else(|| Error::UnassignedLoad {
            point: match load {
                Load::Force { point, .. } => point.name().to_string(),
                Load::Torque { frame, .. } => format!("(torque on {})", frame.name()),
            },
        })
    }

    /// The non-trivial scalar free-body equations: for each body, the components of `F - m a` in N and,
    /// for rigid bodies, of `M^{/cm} - (I . alpha + w x I . w)` in the body frame. Components that are
    /// identically zero (planar motion) are dropped.
    ///
    /// # Errors
    /// [`Error::UnassignedLoad`] for a model load on no body; kinematics errors.
    pub fn equations(&self) -> Result<Vec<FreeBodyEquation>, Error> {
        let n = self.model.newtonian();
        let bodies = &self.model.kinematics()?.bodies;
        let mut per_body: Vec<Vec<Load>> = vec![Vec::new(); bodies.len()];
        for l in self.model.loads() {
            if let Some(i) = self.owner(l)? {
                per_body[i].push(l.clone());
            }
        }
        for (i, l) in &self.extra {
            per_body[*i].push(l.clone());
        }
        let mut out = Vec::new();
        for (bk, loads) in bodies.iter().zip(&per_body) {
            let name = bk.body.name();
            let cm = bk.body.mass_center();
            let mut force = match self.model.gravity() {
                Some(g) => g.scale(bk.body.mass()),
                None => Vector::zero(),
            };
            let mut moment = Vector::zero();
            for l in loads {
                match l {
                    Load::Force { point, force: f } => {
                        force = &force + f;
                        moment = &moment + &moment_arm(point, cm)?.cross(f)?;
                    }
                    Load::Torque { torque, .. } => moment = &moment + torque,
                }
            }
            let linear = &force - &bk.acceleration.scale(bk.body.mass());
            push_components(&mut out, &linear, n, &format!("{name}: F = m a"))?;
            if let (Body::Rigid(rb), Some(w), Some(alpha)) = (&bk.body, &bk.ang_vel, &bk.ang_acc) {
                let euler = &rb.inertia.dot(alpha)? + &w.cross(&rb.inertia.dot(w)?)?;
                push_components(&mut out, &(&moment - &euler), &rb.frame, &format!("{name}: M = I.alpha + w x I.w"))?;
            }
        }
        Ok(out)
    }

    /// The free-body equations as a linear system in the speed derivatives and the constraint unknowns.
    ///
    /// # Errors
    /// As for [`NewtonEuler::equations`].
    pub fn system(&self) -> Result<FreeBodySystem, Error> {
        let eqs: Vec<Expr> = self.equations()?.into_iter().map(|e| e.residual).collect();
        let mut unknowns: Vec<Expr> = self.model.speed_derivatives().to_vec();
        unknowns.extend(self.unknowns.iter().map(Symbol::expr));
        let mut a = DMatrix::from_element(eqs.len(), unknowns.len(), Expr::zero());
        for (j, z) in unknowns.iter().enumerate() {
            let (s, k) = z.as_symbol().expect("unknowns are leaves");
            for (i, d) in diff_many(&eqs, s, k).into_iter().enumerate() {
                a[(i, j)] = d;
            }
        }
        let zero: Vec<(Expr, Expr)> = unknowns.iter().map(|z| (z.clone(), Expr::zero())).collect();
        let b = subs_many(&eqs, &zero).into_iter().map(|e| -e).collect();
        Ok(FreeBodySystem { unknowns, a, b })
    }

    /// Solves the free-body equations numerically for the speed derivatives and then the constraint
    /// unknowns, with every other symbol taken from `bindings`.
    ///
    /// # Errors
    /// [`Error::NotSquare`] unless there are as many equations as unknowns; [`Error::Singular`];
    /// evaluation errors.
    pub fn solve_numeric(&self, bindings: &Bindings) -> Result<Vec<f64>, Error> {
        self.prepare()?.solve(bindings)
    }

    /// Prepares the system for repeated numeric solution.
    ///
    /// # Errors
    /// [`Error::NotSquare`] unless there are as many equations as unknowns.
    pub fn prepare(&self) -> Result<PreparedFreeBody, Error> {
        let sys = self.system()?;
        let (m, n) = (sys.a.nrows(), sys.a.ncols());
        if m != n {
            return Err(Error::NotSquare { equations: m, unknowns: n });
        }
        let mut roots: Vec<Expr> = sys.a.iter().cloned().collect();
        roots.extend(sys.b.iter().cloned());
        Ok(PreparedFreeBody { n, evaluator: Evaluator::new(&roots) })
    }

    /// Solves the free-body equations symbolically (exact Gaussian elimination).
    ///
    /// # Errors
    /// [`Error::NotSquare`], [`Error::Singular`], simplification limits.
    pub fn solve_symbolic(&self) -> Result<Vec<Expr>, Error> {
        let sys = self.system()?;
        solve_linear(&sys.a, &sys.b)
    }
}

/// A free-body system ready for repeated numeric solution.
#[derive(Clone, Debug)]
pub struct PreparedFreeBody {
    n: usize,
    evaluator: Evaluator,
}

impl PreparedFreeBody {
    /// Solves at the values in `bindings`.
    ///
    /// # Errors
    /// Evaluation errors; [`Error::Singular`].
    pub fn solve(&self, bindings: &Bindings) -> Result<Vec<f64>, Error> {
        let v = self.evaluator.eval(bindings)?;
        let n = self.n;
        let a = DMatrix::from_column_slice(n, n, &v[..n * n]);
        let b = DVector::from_column_slice(&v[n * n..]);
        let x = a.lu().solve(&b).ok_or(Error::Singular { what: "free-body system" })?;
        Ok(x.iter().copied().collect())
    }
}

fn moment_arm(point: &Point, cm: &Point) -> Result<Vector, Error> {
    if point == cm { Ok(Vector::zero()) } else { point.pos_from(cm) }
}

fn push_components(out: &mut Vec<FreeBodyEquation>, v: &Vector, frame: &Frame, label: &str) -> Result<(), Error> {
    let c = v.components_in(frame)?;
    for (i, e) in c.into_iter().enumerate() {
        // Nonzero at a generic point is nonzero: the symbolic test (an expansion) is left for the
        // components that vanish there (planar motion's), where it is cheap; three nested free
        // bodies' accelerations expanded past 200,000 terms only to be kept.
        if e.is_zero() || (!nonzero_at_a_generic_point(&e) && e.is_equivalent(&Expr::zero())?) {
            continue;
        }
        out.push(FreeBodyEquation { label: format!("{label}, {}", frame.unit_name(i)), residual: e });
    }
    Ok(())
}

/// True when `e` evaluates to a finite nonzero number at a generic point of its leaves (false when it
/// is zero there or cannot be evaluated).
fn nonzero_at_a_generic_point(e: &Expr) -> bool {
    let ev = Evaluator::new(std::slice::from_ref(e));
    let values = ev.generic_point(0.0);
    let mut out = [0.0];
    ev.eval_leaves(&values, &mut out).is_ok() && out[0].is_finite() && out[0].abs() > 1e-9
}
