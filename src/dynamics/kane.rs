//! Kane's method.
//!
//! The equations are the chapter's `F_r = F_r*` (effective forces `m a`, positive); sympy's
//! `KanesMethod` writes `Fr + Fr* = 0` with `Fr* = -(M u' + ...)`, the same equations with the opposite
//! sign on `F_r*`. The mass matrix is the derivative of `F_r*` with respect to the speed derivatives
//! (exact, since `F_r*` is linear in them), and the forcing is `F_r - F_r*` with every `u'` set to zero:
//! `M u' = f`.

use super::composite::inertia_minus_gravity;
use super::eom::{Eom, Method};
use super::generalized::{generalized_active_forces, generalized_effective_forces, generalized_load_forces};
use super::model::Model;
use crate::Error;
use crate::symbolic::{Expr, linear_decompose, subs_many};
use nalgebra::{DMatrix, DVector};

/// Kane's equations of motion of `model`.
///
/// # Errors
/// Kinematics errors for frames met that are not connected.
///
/// For a constrained model the equations are in all the speeds and [`Eom::constraints`] holds the
/// constraints; [`crate::numeric::StateDerivative`] eliminates the dependent speeds, or
/// [`crate::dynamics::kane_reduced`] does it symbolically. With auxiliary speeds,
/// [`Eom::auxiliary_equations`] holds their equations, the auxiliary speeds set to zero everywhere.
///
/// Where the model's points and frames form a tree below the Newtonian frame (every open chain, and
/// every closed one whose loops are given as constraint equations), the inertia forces are accumulated
/// from the leaves up once (O(n) vector operations for a chain of n bodies, see the module
/// `dynamics::composite`), gravity with them; elsewhere, and in [`kane_by_bodies`], from each body's
/// partial velocities. The two give equal equations in different forms: the tree's is nested
/// (`cos q_2 (... cos q_3 (...))`), short at every size and what the compiled code is shortest from
/// beyond a few bodies; the other is flat, in the chapter's terms (`cos(q_2 + q_3)`), and grows as n^4.
pub fn kane(model: &Model) -> Result<Eom, Error> {
    if let Ok(Some(lhs)) = inertia_minus_gravity(model) {
        let fr = generalized_load_forces(model)?;
        let mut eom =
            assemble(Method::Kane, model, model.speeds().to_vec(), model.kinematic_equations().to_vec(), &fr, &lhs)?;
        eom.set_constraints(model.constraints_in_speeds()?, Vec::new());
        eom.set_tree_form(super::tree_form::tree_form(model)?);
        return Ok(eom);
    }
    kane_by_bodies(model)
}

/// Kane's equations of motion of `model` formed body by body: the generalized active and effective
/// forces from every body's partial velocities ([`generalized_active_forces`],
/// [`generalized_effective_forces`], the chapter's `F_r = F_r*`), the mass matrix and forcing split from
/// them. The flat form, in the frames each vector was written in; see [`kane`] for the other.
///
/// ```
/// use symdyn::dynamics::{kane, kane_by_bodies};
/// let model = symdyn::models::cart_pole().model;
/// // The chapter's M_11 = m_A + m_B, by either road.
/// assert_eq!(kane_by_bodies(&model).unwrap().mass_matrix()[(0, 0)], kane(&model).unwrap().mass_matrix()[(0, 0)]);
/// ```
///
/// # Errors
/// As for [`kane`].
pub fn kane_by_bodies(model: &Model) -> Result<Eom, Error> {
    let mut fr = generalized_active_forces(model)?;
    let mut frs = generalized_effective_forces(model)?;
    let n = model.speeds().len();
    let aux = model.auxiliary_speeds();
    let mut auxiliary = Vec::new();
    if !aux.is_empty() {
        let zero: Vec<(Expr, Expr)> =
            aux.iter().flat_map(|a| [(a.dt(), Expr::zero()), (a.clone(), Expr::zero())]).collect();
        fr = subs_many(&fr, &zero);
        frs = subs_many(&frs, &zero);
        auxiliary = (n..fr.len()).map(|r| &frs[r] - &fr[r]).collect();
    }
    let mut eom = assemble(
        Method::Kane,
        model,
        model.speeds().to_vec(),
        model.kinematic_equations().to_vec(),
        &fr[..n],
        &frs[..n],
    )?;
    eom.set_constraints(model.constraints_in_speeds()?, auxiliary);
    Ok(eom)
}

/// `lhs = M u' + rest` split in one pass (exact, since `lhs` is linear in `u'`); `f = rhs - rest`.
pub(crate) fn assemble(
    method: Method,
    model: &Model,
    speeds: Vec<Expr>,
    kinematic: Vec<Expr>,
    rhs: &[Expr],
    lhs: &[Expr],
) -> Result<Eom, Error> {
    let n = speeds.len();
    let ud: Vec<Expr> = speeds.iter().map(Expr::dt).collect();
    let (rest, coeffs) = linear_decompose(lhs, &ud)?;
    // The mass matrix is symmetric (Kane's `M_rs = sum m v_r . v_s + w_r . I . w_s`, Lagrange's the
    // Hessian of T in the rates), but its two triangles come out as different forms of equal values:
    // one triangle, mirrored, is evaluated once.
    let m = DMatrix::from_fn(n, n, |r, s| if r < s { coeffs[s][r].clone() } else { coeffs[r][s].clone() });
    let f = DVector::from_iterator(n, rhs.iter().zip(&rest).map(|(a, b)| a - b));
    let mut eom = Eom::new(
        method,
        model.coordinates().to_vec(),
        speeds,
        kinematic,
        m,
        f,
        model.declared_constants(),
        model.declared_inputs(),
    );
    eom.add_constants(model.constants());
    eom.set_units(model.units());
    eom.set_unit_quaternions(model.unit_quaternions().to_vec());
    Ok(eom)
}
