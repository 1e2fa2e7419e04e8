//! Kane's equations in the independent speeds, symbolically: the dependent speeds solved from the
//! velocity constraints, `u_d = C u_i + d`, the constrained partial velocities `v_i + sum_d v_d C_di`,
//! and `Nᵀ M N u_i' = Nᵀ (f - M w)` with `u_d' = C u_i' + w` from the acceleration constraints.
//!
//! The inverse of the dependent block is taken exactly, which suits small systems (a rolling disc);
//! for large ones (a bicycle) [`crate::numeric::StateDerivative`] does the same elimination
//! numerically at each evaluation, which is what sympy's users wait minutes for when it is symbolic.

use super::eom::{Eom, Method};
use super::kane::kane;
use super::model::Model;
use crate::Error;
use crate::kinematics::Vector;
use crate::symbolic::{Expr, solve_linear, subs_many};
use nalgebra::{DMatrix, DVector};

/// The dependent speeds in terms of the independent ones (`u_d = C u_i + d`, `C` and `d` functions of
/// the coordinates and time), and `w` of `u_d' = C u_i' + w`.
#[derive(Clone, Debug)]
pub struct SpeedElimination {
    /// `C`, one row per dependent speed, one column per independent speed.
    pub c: DMatrix<Expr>,
    /// `d`.
    pub d: Vec<Expr>,
    /// `w`, in the coordinates, the independent speeds and time.
    pub w: Vec<Expr>,
    /// The independent speeds.
    pub independent: Vec<Expr>,
    /// The dependent speeds.
    pub dependent: Vec<Expr>,
}

/// Solves the velocity and acceleration constraints of `eom` for its dependent speeds, exactly.
///
/// # Errors
/// [`Error::DependentBlockSingular`] when the dependent block has no symbolic inverse; simplification
/// limits.
pub fn eliminate_dependent_speeds(eom: &Eom) -> Result<Option<SpeedElimination>, Error> {
    let Some(con) = eom.constraints() else { return Ok(None) };
    let n = eom.speeds().len();
    let dep = con.dependent_speeds().to_vec();
    let ind = con.independent_speeds(n);
    let a = con.matrix();
    let m = dep.len();
    let ad = DMatrix::from_fn(m, m, |r, k| a[(r, dep[k])].clone());
    let names = || dep.iter().map(|&d| eom.speeds()[d].to_string()).collect::<Vec<_>>().join(", ");
    let solve = |rhs: Vec<Expr>| {
        solve_linear(&ad, &rhs).map_err(|e| match e {
            Error::Singular { .. } => Error::DependentBlockSingular { what: "speeds", names: names() },
            other => other,
        })
    };
    let mut c = DMatrix::from_element(m, ind.len(), Expr::zero());
    for (j, &i) in ind.iter().enumerate() {
        let col = solve((0..m).map(|r| -&a[(r, i)]).collect())?;
        for (k, v) in col.into_iter().enumerate() {
            c[(k, j)] = v.simplify()?;
        }
    }
    let d: Vec<Expr> =
        solve(con.bias().iter().map(|b| -b).collect())?.iter().map(Expr::simplify).collect::<Result<_, _>>()?;
    let independent: Vec<Expr> = ind.iter().map(|&i| eom.speeds()[i].clone()).collect();
    let dependent: Vec<Expr> = dep.iter().map(|&k| eom.speeds()[k].clone()).collect();
    let to_ind = substitution(&dependent, &independent, &c, &d);
    let w = solve(con.acceleration_bias().iter().map(|x| -x).collect())?;
    let w = subs_many(&w, &to_ind);
    Ok(Some(SpeedElimination { c, d, w, independent, dependent }))
}

fn substitution(dependent: &[Expr], independent: &[Expr], c: &DMatrix<Expr>, d: &[Expr]) -> Vec<(Expr, Expr)> {
    dependent
        .iter()
        .enumerate()
        .map(|(k, ud)| {
            let mut parts: Vec<Expr> = independent.iter().enumerate().map(|(j, ui)| &c[(k, j)] * ui).collect();
            parts.push(d[k].clone());
            (ud.clone(), Expr::sum(&parts))
        })
        .collect()
}

/// Kane's equations of a constrained `model` in its independent speeds: an [`Eom`] with every
/// coordinate, the independent speeds, and no constraints left (the dependent speeds are eliminated
/// exactly, so a model with only velocity constraints becomes an ordinary system, with more coordinates
/// than speeds, for [`crate::numeric::StateDerivative`]; with configuration constraints the dependent coordinates are
/// carried by their kinematic equations, without projection). An unconstrained model gives
/// [`kane`]'s equations.
///
/// ```
/// use symdyn::dynamics::kane_reduced;
/// let disc = symdyn::models::rolling_disc();
/// let eom = kane_reduced(&disc.model).unwrap();
/// assert_eq!(eom.speeds().len(), 3);       // u1, u2, u3
/// assert_eq!(eom.coordinates().len(), 5);  // q1..q5: q4' and q5' follow from rolling
/// ```
///
/// # Errors
/// As for [`kane`] and [`eliminate_dependent_speeds`].
pub fn kane_reduced(model: &Model) -> Result<Eom, Error> {
    let full = kane(model)?;
    let Some(el) = eliminate_dependent_speeds(&full)? else { return Ok(full) };
    let con = full.constraints().expect("eliminated constraints exist");
    let n = full.speeds().len();
    let dep = con.dependent_speeds().to_vec();
    let ind = con.independent_speeds(n);
    let ni = ind.len();
    let to_ind = substitution(&el.dependent, &el.independent, &el.c, &el.d);
    let mm = full.mass_matrix();
    // N: rows of all speeds, columns of the independent ones.
    let nmat = |row: usize, j: usize| -> Expr {
        if let Some(a) = ind.iter().position(|&i| i == row) {
            if a == j { Expr::one() } else { Expr::zero() }
        } else {
            let k = dep.iter().position(|&d| d == row).expect("a dependent speed");
            el.c[(k, j)].clone()
        }
    };
    let mut g: Vec<Expr> = Vec::with_capacity(n);
    for r in 0..n {
        let mut parts = vec![full.forcing()[r].clone()];
        for (k, &d) in dep.iter().enumerate() {
            parts.push(-(&mm[(r, d)] * &el.w[k]));
        }
        g.push(Expr::sum(&parts));
    }
    let g = subs_many(&g, &to_ind);
    let mn: Vec<Vec<Expr>> = (0..n)
        .map(|r| (0..ni).map(|j| Expr::sum(&(0..n).map(|s| &mm[(r, s)] * nmat(s, j)).collect::<Vec<_>>())).collect())
        .collect();
    let mt = DMatrix::from_fn(ni, ni, |a, b| Expr::sum(&(0..n).map(|r| nmat(r, a) * &mn[r][b]).collect::<Vec<_>>()));
    let ft = DVector::from_fn(ni, |a, _| Expr::sum(&(0..n).map(|r| nmat(r, a) * &g[r]).collect::<Vec<_>>()));
    let kinematic = subs_many(full.kinematic_equations(), &to_ind);
    let mut eom = Eom::new(
        Method::Kane,
        full.coordinates().to_vec(),
        el.independent,
        kinematic,
        mt,
        ft,
        model.declared_constants(),
        model.declared_inputs(),
    );
    eom.add_constants(model.constants());
    eom.set_units(model.units());
    Ok(eom)
}

/// One body's constrained partial velocities: with respect to each independent speed `u_i`, its mass
/// center's `v_i + sum_d v_d C_di` and, for a rigid body, the same of its angular velocity.
#[derive(Clone, Debug)]
pub struct ConstrainedPartials {
    /// The body's name.
    pub body: String,
    /// Of the mass center, one per independent speed.
    pub velocity: Vec<Vector>,
    /// Of the angular velocity, one per independent speed (empty for a particle).
    pub angular: Vec<Vector>,
}

/// The constrained partial velocities of every body of a constrained `model`, in terms of its
/// coordinates (the coefficients `C` of `u_d = C u_i + d` from [`eliminate_dependent_speeds`]).
///
/// ```
/// use symdyn::dynamics::constrained_partial_velocities;
/// let disc = symdyn::models::rolling_disc();
/// let p = constrained_partial_velocities(&disc.model).unwrap();
/// assert_eq!((p[0].velocity.len(), p[0].angular.len()), (3, 3));
/// ```
///
/// # Errors
/// As for [`kane`] and [`eliminate_dependent_speeds`]; an unconstrained model gives the ordinary
/// partial velocities.
pub fn constrained_partial_velocities(model: &Model) -> Result<Vec<ConstrainedPartials>, Error> {
    let eom = kane(model)?;
    let kin = model.kinematics()?;
    let n = model.speeds().len();
    let el = eliminate_dependent_speeds(&eom)?;
    let (ind, dep) = match eom.constraints() {
        Some(c) => (c.independent_speeds(n), c.dependent_speeds().to_vec()),
        None => ((0..n).collect(), Vec::new()),
    };
    let combine = |partials: &[Vector]| -> Vec<Vector> {
        ind.iter()
            .enumerate()
            .map(|(j, &i)| {
                let mut v = partials[i].clone();
                if let Some(el) = &el {
                    for (k, &d) in dep.iter().enumerate() {
                        v = &v + &partials[d].scale(&el.c[(k, j)]);
                    }
                }
                v
            })
            .collect()
    };
    Ok(kin
        .bodies
        .iter()
        .map(|b| ConstrainedPartials {
            body: b.body.name().to_string(),
            velocity: combine(&b.partial_velocities),
            angular: if b.partial_ang_vels.is_empty() { Vec::new() } else { combine(&b.partial_ang_vels) },
        })
        .collect())
}
