//! Constraints on a model's motion: configuration (holonomic) constraints `h(q, t) = 0` with dependent
//! coordinates, and velocity (nonholonomic) constraints linear in the speeds with dependent speeds; as
//! the user declared them, and as derived for one set of speeds (Kane's `u`, or Lagrange's `q'`).

use crate::Error;
use crate::symbolic::{Evaluator, Expr, Symbol, dt_many, linear_decompose, subs_many};
use nalgebra::DMatrix;

/// Constraints in one set of speeds `s`:
///
/// - configuration constraints `h(q, t) = 0`, solved for the dependent coordinates;
/// - velocity constraints `A(q, t) s + b(q, t) = 0`: first the time derivatives of the configuration
///   constraints, then the velocity constraints as given, solved for the dependent speeds;
/// - acceleration constraints `A s' + a(q, s, t) = 0`, their time derivatives.
///
/// The formulations produce equations in all speeds, `M s' = f`, that hold with constraint forces
/// `Aᵀ λ` added; Kane's equations in the independent speeds are their projection `Nᵀ (M s' - f) = 0` on
/// the motions the constraints allow (`N = [I; C]`, `C = -A_d⁻¹ A_i`: the constrained partial
/// velocities are `v_i + sum_d v_d C_di`). [`crate::numeric::StateDerivative`] evaluates them.
#[derive(Clone, Debug)]
pub struct Constraints {
    configuration: Vec<Expr>,
    dependent_coordinates: Vec<usize>,
    matrix: DMatrix<Expr>,
    bias: Vec<Expr>,
    acceleration_bias: Vec<Expr>,
    dependent_speeds: Vec<usize>,
}

impl Constraints {
    /// Constraints from their parts as [`Eom::to_text`](super::Eom::to_text) writes them (read back by
    /// `Eom::from_text`, which checks their sizes).
    pub(crate) fn from_parts(
        configuration: Vec<Expr>,
        dependent_coordinates: Vec<usize>,
        matrix: DMatrix<Expr>,
        bias: Vec<Expr>,
        acceleration_bias: Vec<Expr>,
        dependent_speeds: Vec<usize>,
    ) -> Constraints {
        Constraints { configuration, dependent_coordinates, matrix, bias, acceleration_bias, dependent_speeds }
    }

    /// The same constraints with `pairs` substituted in every expression (the dependent choices kept).
    pub(crate) fn subs(&self, pairs: &[(Expr, Expr)]) -> Constraints {
        let all = |v: &[Expr]| crate::symbolic::subs_many(v, pairs);
        Constraints {
            configuration: all(&self.configuration),
            dependent_coordinates: self.dependent_coordinates.clone(),
            matrix: self.matrix.map(|e| e.subs(pairs)),
            bias: all(&self.bias),
            acceleration_bias: all(&self.acceleration_bias),
            dependent_speeds: self.dependent_speeds.clone(),
        }
    }

    /// Derives the velocity and acceleration constraints in the speeds `speeds`, given `q'` in terms of
    /// them (`to_speeds`, empty when the speeds are the rates) and the velocity constraints already in
    /// them.
    ///
    /// `dependent_speeds` are taken as given, or (`choose`) read as a preference order from which the
    /// first columns that make the dependent block regular at a generic configuration are chosen.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn derive(
        configuration: &[Expr],
        dependent_coordinates: Vec<usize>,
        velocity: &[Expr],
        speeds: &[Expr],
        to_speeds: &[(Expr, Expr)],
        dependent_speeds: Vec<usize>,
        choose: bool,
        names: &[String],
    ) -> Result<Constraints, Error> {
        let mut rows = dt_many(configuration);
        if !to_speeds.is_empty() {
            rows = subs_many(&rows, to_speeds);
        }
        rows.extend(velocity.iter().cloned());
        let (bias, coeffs) = linear_decompose(&rows, speeds)?;
        let m = rows.len();
        let n = speeds.len();
        let matrix = DMatrix::from_fn(m, n, |r, s| coeffs[r][s].clone());
        // A s + b, differentiated: A s' + a.
        let residual: Vec<Expr> = (0..m)
            .map(|r| {
                let mut parts: Vec<Expr> = (0..n).map(|s| &matrix[(r, s)] * &speeds[s]).collect();
                parts.push(bias[r].clone());
                Expr::sum(&parts)
            })
            .collect();
        let mut rdot = dt_many(&residual);
        if !to_speeds.is_empty() {
            rdot = subs_many(&rdot, to_speeds);
        }
        let sd: Vec<Expr> = speeds.iter().map(Expr::dt).collect();
        let (acceleration_bias, _) = linear_decompose(&rdot, &sd)?;
        let dependent_speeds =
            if choose { choose_columns(&matrix, &dependent_speeds, names)? } else { dependent_speeds };
        let c = Constraints {
            configuration: configuration.to_vec(),
            dependent_coordinates,
            matrix,
            bias,
            acceleration_bias,
            dependent_speeds,
        };
        c.check_split(names)?;
        Ok(c)
    }

    /// A split whose dependent block is singular at a generic configuration (every symbol at an
    /// unremarkable value) is singular everywhere but on a set of measure zero: refused by name.
    fn check_split(&self, speed_names: &[String]) -> Result<(), Error> {
        let m = self.matrix.nrows();
        if m == 0 {
            return Ok(());
        }
        let block: Vec<Expr> = (0..m)
            .flat_map(|r| self.dependent_speeds.iter().map(move |&d| (r, d)))
            .map(|(r, d)| self.matrix[(r, d)].clone())
            .collect();
        if !generic_rank_full(&block, m) {
            let names = self.dependent_speeds.iter().map(|&d| speed_names[d].clone()).collect::<Vec<_>>().join(", ");
            return Err(Error::DependentBlockSingular { what: "speeds", names });
        }
        Ok(())
    }

    /// The configuration constraints `h(q, t)`.
    pub fn configuration(&self) -> &[Expr] {
        &self.configuration
    }
    /// Indices of the dependent coordinates among the coordinates.
    pub fn dependent_coordinates(&self) -> &[usize] {
        &self.dependent_coordinates
    }
    /// `A(q, t)`: one row per velocity constraint (configuration constraints' derivatives first), one
    /// column per speed.
    pub fn matrix(&self) -> &DMatrix<Expr> {
        &self.matrix
    }
    /// `b(q, t)`.
    pub fn bias(&self) -> &[Expr] {
        &self.bias
    }
    /// `a(q, s, t)` of the acceleration constraints `A s' + a = 0`.
    pub fn acceleration_bias(&self) -> &[Expr] {
        &self.acceleration_bias
    }
    /// Indices of the dependent speeds among the speeds.
    pub fn dependent_speeds(&self) -> &[usize] {
        &self.dependent_speeds
    }
    /// Indices of the independent speeds, in order.
    pub fn independent_speeds(&self, n_speeds: usize) -> Vec<usize> {
        (0..n_speeds).filter(|i| !self.dependent_speeds.contains(i)).collect()
    }
    /// Number of velocity constraints (rows of `A`).
    pub fn len(&self) -> usize {
        self.matrix.nrows()
    }
    /// True when there are no constraints at all.
    pub fn is_empty(&self) -> bool {
        self.matrix.nrows() == 0 && self.configuration.is_empty()
    }
}

/// The first columns of `a`, in the order `preference`, that are independent at a generic configuration
/// (Gram-Schmidt on the generic values), as many as `a` has rows.
fn choose_columns(a: &DMatrix<Expr>, preference: &[usize], names: &[String]) -> Result<Vec<usize>, Error> {
    let (m, n) = (a.nrows(), a.ncols());
    let entries: Vec<Expr> = a.iter().cloned().collect(); // column-major
    let ev = Evaluator::new(&entries);
    let values = ev.generic_point(0.0);
    let mut out = vec![0.0; entries.len()];
    let generic = ev.eval_leaves(&values, &mut out).is_ok() && out.iter().all(|v| v.is_finite());
    let mut order: Vec<usize> = preference.to_vec();
    order.extend((0..n).rev().filter(|j| !preference.contains(j)));
    let scale = out.iter().fold(0.0f64, |acc, v| acc.max(v.abs())).max(1e-300);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut chosen = Vec::new();
    for j in order {
        if chosen.len() == m {
            break;
        }
        if !generic {
            chosen.push(j);
            continue;
        }
        let mut v: Vec<f64> = out[j * m..(j + 1) * m].to_vec();
        for b in &basis {
            let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
            for (x, y) in v.iter_mut().zip(b) {
                *x -= d * y;
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-9 * scale {
            basis.push(v.iter().map(|x| x / norm).collect());
            chosen.push(j);
        }
    }
    if chosen.len() < m {
        let names = chosen.iter().map(|&j| names[j].clone()).collect::<Vec<_>>().join(", ");
        return Err(Error::DependentBlockSingular { what: "rates (the constraints are not independent)", names });
    }
    Ok(chosen)
}

/// Whether the `m x m` matrix of expressions `block` (row-major) has full rank at a generic point: every
/// leaf at a value of no significance. An evaluation that fails (a leaf's value outside a function's
/// domain) is taken as full rank, leaving the check to evaluation time.
pub(crate) fn generic_rank_full(block: &[Expr], m: usize) -> bool {
    let ev = Evaluator::new(block);
    let values = ev.generic_point(0.0);
    let mut out = vec![0.0; block.len()];
    if ev.eval_leaves(&values, &mut out).is_err() || out.iter().any(|v| !v.is_finite()) {
        return true;
    }
    let scale = out.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if scale == 0.0 {
        return false;
    }
    // Gaussian elimination with partial pivoting; a pivot below round-off of the scale is zero.
    let mut a = out;
    for j in 0..m {
        let p = (j..m).max_by(|&x, &y| a[x * m + j].abs().total_cmp(&a[y * m + j].abs())).unwrap_or(j);
        if a[p * m + j].abs() <= 1e-10 * scale {
            return false;
        }
        for k in 0..m {
            a.swap(j * m + k, p * m + k);
        }
        for i in j + 1..m {
            let f = a[i * m + j] / a[j * m + j];
            for k in j..m {
                a[i * m + k] -= f * a[j * m + k];
            }
        }
    }
    true
}

/// What the user declared, kept apart from what each formulation derives from it.
#[derive(Clone, Debug, Default)]
pub(crate) struct ConstraintSpec {
    /// `h(q, t)`.
    pub configuration: Vec<Expr>,
    /// Indices of the dependent coordinates.
    pub dependent_coordinates: Vec<usize>,
    /// The velocity constraints in the model's speeds.
    pub velocity: Vec<Expr>,
    /// Indices of the dependent speeds.
    pub dependent_speeds: Vec<usize>,
}

impl ConstraintSpec {
    pub(crate) fn is_empty(&self) -> bool {
        self.configuration.is_empty() && self.velocity.is_empty()
    }
}

/// Checks a configuration constraint's leaves: constants, time and the model's coordinates only.
pub(crate) fn check_configuration_leaves(h: &[Expr], coords: &[Symbol]) -> Result<(), Error> {
    use crate::symbolic::SymbolKind;
    for (i, e) in h.iter().enumerate() {
        for leaf in e.free_symbols() {
            let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
            let ok = match s.kind() {
                SymbolKind::Constant | SymbolKind::Time => k == 0,
                SymbolKind::Coordinate => k == 0 && coords.contains(s),
                _ => false,
            };
            if !ok {
                return Err(Error::InvalidConstraint {
                    what: "configuration",
                    index: i,
                    leaf: leaf.to_string(),
                    why: "constants, time and the model's coordinates",
                });
            }
        }
    }
    Ok(())
}
