//! A model's bodies as a kinematic tree in the form a recursive algorithm reads: for each rigid body
//! its parent, the rotation and offset from the parent's mass centre (functions of the coordinates),
//! the motion its own speeds add (constant in its own frame), its mass and central inertia; and the
//! generalized forces of the loads other than gravity. The numeric layer turns it into a recursive
//! Newton-Euler and composite-rigid-body program ([`crate::numeric::StateDerivative`] takes it where it
//! costs fewer operations than the expanded `M` and `f`).
//!
//! It exists where it is exact: every body rigid, no constraints or auxiliary speeds, each speed owned
//! by one body (a body's speeds are its parent's and its own), the velocities a body's own speeds add
//! constant in its frame (pins, sliders, free joints, spherical joints in angular-velocity speeds), the
//! placements free of speeds and time, the kinematic equations free of time and without a term of no
//! speed. Anything else has no tree form, and the equations are used as they are.

use super::model::Model;
use crate::Error;
use crate::kinematics::Vector;
use crate::symbolic::{Expr, SymbolKind};

/// One body of the tree: `E` turns the parent's frame into this one's (`v_B = E v_P`), `r` is this mass
/// centre from the parent's (the ground's origin for a root), in the parent's frame; the own speeds'
/// angular and linear columns (`S_w`, `S_v`, in this frame, at the mass centre).
#[derive(Clone, Debug)]
pub(crate) struct TreeBody {
    pub parent: Option<usize>,
    pub e: [Expr; 9],
    pub r: [Expr; 3],
    pub own: Vec<usize>,
    pub s_w: Vec<[Expr; 3]>,
    pub s_v: Vec<[Expr; 3]>,
    pub mass: Expr,
    /// `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]` about the mass centre, in the body's frame.
    pub inertia: [Expr; 6],
}

/// The tree, gravity in the ground frame, and the generalized forces of the other loads.
#[derive(Clone, Debug)]
pub(crate) struct TreeForm {
    pub bodies: Vec<TreeBody>,
    pub gravity: [Expr; 3],
    pub loads: Vec<Expr>,
}

impl TreeForm {
    /// Every expression of the form, in a fixed order (for compiling them together).
    pub(crate) fn expressions(&self) -> Vec<Expr> {
        let mut out = Vec::new();
        for b in &self.bodies {
            out.extend(b.e.iter().cloned());
            out.extend(b.r.iter().cloned());
            for (w, v) in b.s_w.iter().zip(&b.s_v) {
                out.extend(w.iter().cloned());
                out.extend(v.iter().cloned());
            }
            out.push(b.mass.clone());
            out.extend(b.inertia.iter().cloned());
        }
        out.extend(self.gravity.iter().cloned());
        out.extend(self.loads.iter().cloned());
        out
    }

    /// The same form with `pairs` substituted.
    pub(crate) fn subs(&self, pairs: &[(Expr, Expr)]) -> TreeForm {
        let s3 = |v: &[Expr; 3]| v.clone().map(|e| e.subs(pairs));
        TreeForm {
            bodies: self
                .bodies
                .iter()
                .map(|b| TreeBody {
                    parent: b.parent,
                    e: b.e.clone().map(|e| e.subs(pairs)),
                    r: s3(&b.r),
                    own: b.own.clone(),
                    s_w: b.s_w.iter().map(s3).collect(),
                    s_v: b.s_v.iter().map(s3).collect(),
                    mass: b.mass.subs(pairs),
                    inertia: b.inertia.clone().map(|e| e.subs(pairs)),
                })
                .collect(),
            gravity: s3(&self.gravity),
            loads: self.loads.iter().map(|e| e.subs(pairs)).collect(),
        }
    }
}

/// True when `e` reads a coordinate, a speed, a speed's derivative or time.
fn reads_state(e: &Expr) -> bool {
    e.free_symbols()
        .iter()
        .any(|s| s.as_symbol().is_some_and(|(s, _)| s.kind().is_function_of_time() || s.kind() == SymbolKind::Time))
}

fn reads_speed_or_time(e: &Expr, speeds: &[Expr]) -> bool {
    e.free_symbols().iter().any(|s| {
        speeds.contains(s)
            || s.as_symbol()
                .is_some_and(|(s, order)| s.kind() == SymbolKind::Time || (order > 0 && s.kind().is_function_of_time()))
    })
}

/// Columns that read the coordinates only through rounding: a pin about an axis written in decimals
/// has `R(q) a = a` up to `(1 - cos q)(|a|^2 - 1)`, which no identity cancels exactly. Where the
/// columns at a generic configuration equal those at the reference one (every coordinate zero, each
/// unit quaternion's scalar one) to 1e-12, the reference ones are the columns; otherwise there are
/// none.
fn constant_columns(cols: &[[Expr; 3]], reference: &[(Expr, Expr)]) -> Option<Vec<[Expr; 3]>> {
    if !cols.iter().flatten().any(reads_state) {
        return Some(cols.to_vec());
    }
    let fixed: Vec<[Expr; 3]> = cols.iter().map(|c| c.clone().map(|e| e.subs(reference))).collect();
    if fixed.iter().flatten().any(reads_state) {
        return None;
    }
    let roots: Vec<Expr> = cols.iter().flatten().chain(fixed.iter().flatten()).cloned().collect();
    let ev = crate::symbolic::Evaluator::new(&roots);
    let half = roots.len() / 2;
    let mut out = vec![0.0; roots.len()];
    for shift in [0.0, 0.23] {
        let values = ev.generic_point(shift);
        ev.eval_leaves(&values, &mut out).ok()?;
        for k in 0..half {
            let (a, b) = (out[k], out[half + k]);
            if !a.is_finite() || (a - b).abs() > 1e-12 * (1.0 + b.abs()) {
                return None;
            }
        }
    }
    Some(fixed)
}

/// The model's tree form, or `None` where it has none (see the module's conditions).
///
/// # Errors
/// Kinematics errors of frames or points that are not connected.
pub(crate) fn tree_form(model: &Model) -> Result<Option<TreeForm>, Error> {
    if model.is_constrained() || !model.auxiliary_speeds().is_empty() {
        return Ok(None);
    }
    let speeds = model.speeds();
    let n = speeds.len();
    let zero: Vec<(Expr, Expr)> = speeds.iter().map(|u| (u.clone(), Expr::zero())).collect();
    for k in model.kinematic_equations() {
        // Time in the kinematic equations, or a term with no speed in it (a prescribed motion), has no
        // place in the recursion.
        let timed = k.free_symbols().iter().any(|s| s.as_symbol().is_some_and(|(s, _)| s.kind() == SymbolKind::Time));
        if timed || !k.subs(&zero).is_zero() {
            return Ok(None);
        }
    }
    let to_speeds: Vec<(Expr, Expr)> =
        model.coordinate_rates().iter().cloned().zip(model.kinematic_equations().iter().cloned()).collect();
    let n_frame = model.newtonian().clone();
    let quaternion_scalars: Vec<usize> = model.unit_quaternions().iter().map(|g| g[0]).collect();
    let reference: Vec<(Expr, Expr)> = model
        .coordinates()
        .iter()
        .enumerate()
        .map(|(i, q)| (q.clone(), if quaternion_scalars.contains(&i) { Expr::one() } else { Expr::zero() }))
        .collect();
    let Some(origin) = model.origin().cloned() else { return Ok(None) };
    let mut rigid = Vec::with_capacity(model.bodies().len());
    for body in model.bodies() {
        let crate::dynamics::Body::Rigid(rb) = body else { return Ok(None) };
        rigid.push(rb);
    }
    let mut owner = vec![None; n];
    let mut bodies = Vec::with_capacity(rigid.len());
    for (b, rb) in rigid.iter().enumerate() {
        // The parent: the body whose frame is the nearest ancestor of this one's (the ground where the
        // lineage reaches the Newtonian frame first); it must come earlier in the model's order.
        let lineage = rb.frame.lineage();
        let mut parent = None;
        for f in lineage.iter().skip(1) {
            if *f == n_frame {
                break;
            }
            if let Some(p) = rigid.iter().position(|o| o.frame == *f) {
                parent = Some(p);
                break;
            }
        }
        if lineage.last() != Some(&n_frame) || parent.is_some_and(|p| p >= b) {
            return Ok(None);
        }
        let (pf, pc) = match parent {
            Some(p) => (rigid[p].frame.clone(), rigid[p].mass_center.clone()),
            None => (n_frame.clone(), origin.clone()),
        };
        let e_m = rb.frame.dcm(&pf)?;
        let e: [Expr; 9] = std::array::from_fn(|k| e_m[(k / 3, k % 3)].clone());
        let r_v = rb.mass_center.pos_from(&pc)?;
        let r = super::composite::components(&r_v, &pf)?;
        if e.iter().chain(&r).any(|x| reads_speed_or_time(x, speeds)) {
            return Ok(None);
        }
        // The motion relative to the parent, and the speeds in it (this body's own).
        let w_rel = rb.frame.ang_vel_in(&pf)?.subs(&to_speeds);
        let mut v_rel = r_v.dt(&pf)?.subs(&to_speeds);
        let mut own: Vec<usize> = Vec::new();
        let note = |v: &Vector, own: &mut Vec<usize>| -> Result<(), Error> {
            for (_, c) in v.terms() {
                for s in crate::symbolic::free_symbols_many(c) {
                    if let Some(k) = speeds.iter().position(|u| *u == s)
                        && !own.contains(&k)
                    {
                        own.push(k);
                    }
                }
            }
            Ok(())
        };
        note(&w_rel, &mut own)?;
        note(&v_rel, &mut own)?;
        own.sort_unstable();
        for &k in &own {
            if owner[k].replace(b).is_some() {
                return Ok(None);
            }
        }
        let own_speeds: Vec<Expr> = own.iter().map(|&k| speeds[k].clone()).collect();
        let pw = crate::kinematics::partial_velocities(&w_rel, &own_speeds, &rb.frame)?;
        let mut s_w = Vec::with_capacity(own.len());
        for w in &pw {
            s_w.push(super::composite::components(w, &rb.frame)?);
        }
        let mut s_v: Vec<[Expr; 3]> = Vec::with_capacity(own.len());
        for attempt in 0..2 {
            let pv = crate::kinematics::partial_velocities(&v_rel, &own_speeds, &rb.frame)?;
            s_v = pv.iter().map(|v| super::composite::components(v, &rb.frame)).collect::<Result<_, _>>()?;
            if !s_v.iter().flatten().any(reads_state) || attempt == 1 || parent.is_some() {
                break;
            }
            // A root whose position rates go through a quaternion (a free joint): the velocity as the
            // joint defines it, in the root's own frame.
            v_rel = rb.mass_center.vel(&n_frame)?.subs(&to_speeds);
        }
        let (Some(s_w), Some(s_v)) = (constant_columns(&s_w, &reference), constant_columns(&s_v, &reference)) else {
            return Ok(None);
        };
        let im = rb.inertia.to_matrix(&rb.frame)?;
        let inertia = [
            im[(0, 0)].clone(),
            im[(1, 1)].clone(),
            im[(2, 2)].clone(),
            im[(0, 1)].clone(),
            im[(1, 2)].clone(),
            im[(2, 0)].clone(),
        ];
        if inertia.iter().any(reads_state) || reads_state(&rb.mass) {
            return Ok(None);
        }
        bodies.push(TreeBody { parent, e, r, own, s_w, s_v, mass: rb.mass.clone(), inertia });
    }
    if owner.iter().any(Option::is_none) {
        return Ok(None);
    }
    let gravity = match model.gravity() {
        Some(g) => super::composite::components(g, &n_frame)?,
        None => [Expr::zero(), Expr::zero(), Expr::zero()],
    };
    if gravity.iter().any(reads_state) {
        return Ok(None);
    }
    let loads = super::generalized::generalized_load_forces(model)?;
    Ok(Some(TreeForm { bodies, gravity, loads }))
}
