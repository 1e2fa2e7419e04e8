//! Lagrange's method: `d/dt (dK/dq'_r) - dK/dq_r = F_r`, in the coordinate rates.
//!
//! Whatever speeds the model defines, Lagrange's equations are in `q'` and `q''`: the [`Eom`] it returns
//! has the coordinate rates as its speeds (`u = q'`). Gravity enters either through the potential energy
//! (`-dV/dq_r` on the right) or as applied forces; the two give the same equations. A constrained
//! model's equations hold with multipliers, `M q'' - f = Aᵀ λ`, the constraints in the rates
//! ([`crate::dynamics::Model::constraints_in_rates`]) in [`Eom::constraints`].

use super::eom::{Eom, Method};
use super::generalized::active_forces_in_rates;
use super::kane::assemble;
use super::model::Model;
use crate::Error;
use crate::symbolic::{Expr, dt_many, gradient, subs_many};

/// How gravity and the conservative elements (springs) enter Lagrange's equations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Gravity {
    /// Through the potential energy `V` (gravity's needs the model's origin).
    #[default]
    Potential,
    /// As applied forces: `m g` at the mass centers, the elements' loads where they act.
    Load,
}

/// Lagrange's equations of motion of `model`.
///
/// # Errors
/// [`Error::NoOrigin`] for gravity as a potential without an origin; [`Error::LagrangeNeedsRates`] for
/// a model whose kinematic equations were given directly (`q' = N(q) u`, a free joint's quaternion);
/// kinematics errors.
pub fn lagrange(model: &Model, gravity: Gravity) -> Result<Eom, Error> {
    if model.speed_definitions().is_empty() && !model.coordinates().is_empty() {
        return Err(Error::LagrangeNeedsRates { coordinates: model.coordinates().len(), speeds: model.speeds().len() });
    }
    let q = model.coordinates();
    let qd = model.coordinate_rates();
    let aux = model.auxiliary_speeds();
    let zero: Vec<(Expr, Expr)> = aux.iter().map(|a| (a.clone(), Expr::zero())).collect();
    // Over the tree of points and frames where the model is one (no body's velocity in N formed),
    // otherwise from every body's velocity.
    let mut k = match super::composite::kinetic_energy_in_rates(model) {
        Ok(Some(k)) => k,
        _ => model.kinetic_energy_in_rates()?,
    };
    let mut rhs = active_forces_in_rates(model, gravity == Gravity::Load)?;
    if !zero.is_empty() {
        k = k.subs(&zero);
        rhs = subs_many(&rhs, &zero);
    }
    if gravity == Gravity::Potential && (model.gravity().is_some() || !model.element_potentials().is_empty()) {
        // Gravity's over the tree of points where there is gravity, plus the elements'.
        let v = match super::composite::gravity_potential(model)? {
            Some(v) => v + Expr::sum(&model.element_potentials()),
            None => model.potential_energy()?,
        };
        for (r, qr) in q.iter().enumerate() {
            let (s, o) = qr.as_symbol().expect("coordinates are leaves");
            rhs[r] = &rhs[r] - v.diff_symbol(s, o);
        }
    }
    // dK/dq' and dK/dq in one reverse pass over K (they share its adjoints), or per variable.
    let mut vars = qd.to_vec();
    vars.extend(q.iter().cloned());
    let grad = gradient(&k, &vars).unwrap_or_else(|| {
        vars.iter()
            .map(|v| {
                let (s, o) = v.as_symbol().expect("coordinates and rates are leaves");
                k.diff_symbol(s, o)
            })
            .collect()
    });
    let (dk_dqd, dk_dq) = grad.split_at(qd.len());
    let ddt = dt_many(dk_dqd);
    let lhs: Vec<Expr> = ddt.iter().zip(dk_dq).map(|(d, p)| d - p).collect();
    let mut eom = assemble(Method::Lagrange, model, qd.to_vec(), qd.to_vec(), &rhs, &lhs)?;
    eom.set_constraints(model.constraints_in_rates()?, Vec::new());
    Ok(eom)
}
