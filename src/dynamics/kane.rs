//! Kane's method.
//!
//! The equations are the chapter's `F_r = F_r*` (effective forces `m a`, positive); sympy's
//! `KanesMethod` writes `Fr + Fr* = 0` with `Fr* = -(M u' + ...)`, the same equations with the opposite
//! sign on `F_r*`. The mass matrix is the derivative of `F_r*` with respect to the speed derivatives
//! (exact, since `F_r*` is linear in them), and the forcing is `F_r - F_r*` with every `u'` set to zero:
//! `M u' = f`.

use super::eom::{Eom, Method};
use super::generalized::{generalized_active_forces, generalized_effective_forces};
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
/// constraints; [`crate::numeric::ConstrainedStateDerivative`] eliminates the dependent speeds, or
/// [`crate::dynamics::kane_reduced`] does it symbolically. With auxiliary speeds,
/// [`Eom::auxiliary_equations`] holds their equations, the auxiliary speeds set to zero everywhere.
pub fn kane(model: &Model) -> Result<Eom, Error> {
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
    let m = DMatrix::from_fn(n, n, |r, s| coeffs[r][s].clone());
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
    eom.set_unit_quaternions(model.unit_quaternions().to_vec());
    Ok(eom)
}
