//! Generalized active forces `F_r` and generalized effective forces `F_r*`.
//!
//! Sign convention: the chapter's. `F_r*` is built from the effective forces `m a` (not `-m a`) and
//! Kane's equations read `F_r = F_r*`; sympy's `Fr + Fr* = 0` has the opposite sign of `F_r*`.

use super::body::Body;
use super::load::Load;
use super::model::{LoadKinematics, Model, in_rates};
use crate::Error;
use crate::symbolic::Expr;

/// The generalized active forces: for each speed `u_r` (then each auxiliary speed), the sum over forces
/// of the partial velocity of the point dotted with the force, over torques of the partial angular
/// velocity dotted with the torque, and over bodies of the mass center's partial velocity dotted with
/// `m g` (gravity).
///
/// # Errors
/// Kinematics errors for frames met that are not connected.
pub fn generalized_active_forces(model: &Model) -> Result<Vec<Expr>, Error> {
    let k = model.kinematics()?;
    let mut out = load_forces(model, &k.loads)?;
    if let Some(g) = model.gravity() {
        for b in &k.bodies {
            let w = g.scale(b.body.mass());
            for (r, d) in w.dot_many(&b.partial_velocities)?.into_iter().enumerate() {
                out[r].push(d);
            }
        }
    }
    Ok(out.iter().map(Expr::sum).collect())
}

/// The generalized active forces of the loads alone (no gravity), one per speed and auxiliary speed,
/// from the loads' partial velocities.
///
/// # Errors
/// Kinematics errors for frames met that are not connected.
pub(crate) fn generalized_load_forces(model: &Model) -> Result<Vec<Expr>, Error> {
    let mut speeds = model.speeds().to_vec();
    speeds.extend(model.auxiliary_speeds().iter().cloned());
    let loads = model.load_kinematics(&model.in_speeds(), &speeds)?;
    Ok(load_forces(model, &loads)?.iter().map(Expr::sum).collect())
}

/// Each load's partial velocities dotted with it, per speed (terms still to sum).
fn load_forces(model: &Model, loads: &[LoadKinematics]) -> Result<Vec<Vec<Expr>>, Error> {
    let n = model.speeds().len() + model.auxiliary_speeds().len();
    let mut out: Vec<Vec<Expr>> = vec![Vec::new(); n];
    // A load written with the coordinate rates (a damper `-c q'`) is rewritten in the speeds: the
    // equations are in `u`, and a `q'` left in them had no value at evaluation.
    let to_speeds: Vec<(Expr, Expr)> = if model.speeds_are_rates() {
        Vec::new()
    } else {
        model.coordinate_rates().iter().cloned().zip(model.kinematic_equations().iter().cloned()).collect()
    };
    for l in loads {
        let v = match &l.load {
            Load::Force { force, .. } => force,
            Load::Torque { torque, .. } => torque,
        };
        for (r, d) in v.dot_many(&l.partials)?.into_iter().enumerate() {
            out[r].push(if to_speeds.is_empty() { d } else { d.subs(&to_speeds) });
        }
    }
    Ok(out)
}

/// The generalized active forces with respect to the coordinate rates `q'` (Lagrange's `F_r`), with or
/// without the conservative forces (gravity and the elements' loads), from the model's definitions.
pub(crate) fn active_forces_in_rates(model: &Model, with_gravity: bool) -> Result<Vec<Expr>, Error> {
    let nf = model.newtonian();
    let qd = model.coordinate_rates();
    let mut out: Vec<Vec<Expr>> = vec![Vec::new(); qd.len()];
    // A load written with the model's speeds is rewritten in the rates Lagrange's equations are in.
    let to_rates = model.speeds_to_rates();
    for (i, l) in model.loads().iter().enumerate() {
        if !with_gravity && model.is_conservative_load(i) {
            continue;
        }
        let (v, vel) = match l {
            Load::Force { force, point } => (force, in_rates(&point.vel(nf)?, &to_rates)),
            Load::Torque { torque, frame } => (torque, in_rates(&frame.ang_vel_in(nf)?, &to_rates)),
        };
        let partials = crate::kinematics::partial_velocities(&vel, qd, nf)?;
        for (r, d) in v.dot_many(&partials)?.into_iter().enumerate() {
            out[r].push(if to_rates.is_empty() { d } else { d.subs(&to_rates) });
        }
    }
    if let (Some(g), true) = (model.gravity(), with_gravity) {
        for b in model.bodies() {
            let w = g.scale(b.mass());
            let vel = in_rates(&b.mass_center().vel(nf)?, &to_rates);
            let partials = crate::kinematics::partial_velocities(&vel, qd, nf)?;
            for (r, d) in w.dot_many(&partials)?.into_iter().enumerate() {
                out[r].push(d);
            }
        }
    }
    Ok(out.iter().map(Expr::sum).collect())
}

/// The generalized effective forces `F_r*` (one per speed, then one per auxiliary speed): for particles
/// the partial velocity dotted with `m a`; for rigid bodies that of the mass center with `m a_cm`, plus
/// the partial angular velocity dotted with `I . alpha + w x I . w`.
///
/// # Errors
/// Kinematics errors for frames met that are not connected.
pub fn generalized_effective_forces(model: &Model) -> Result<Vec<Expr>, Error> {
    let n = model.speeds().len() + model.auxiliary_speeds().len();
    let mut out: Vec<Vec<Expr>> = vec![Vec::new(); n];
    for b in &model.kinematics()?.bodies {
        let ma = b.acceleration.scale(b.body.mass());
        for (r, d) in ma.dot_many(&b.partial_velocities)?.into_iter().enumerate() {
            out[r].push(d);
        }
        if let (Body::Rigid(rb), Some(w), Some(alpha)) = (&b.body, &b.ang_vel, &b.ang_acc) {
            let iw = rb.inertia.dot(w)?;
            let t = &rb.inertia.dot(alpha)? + &w.cross(&iw)?;
            for (r, d) in t.dot_many(&b.partial_ang_vels)?.into_iter().enumerate() {
                out[r].push(d);
            }
        }
    }
    Ok(out.iter().map(Expr::sum).collect())
}
