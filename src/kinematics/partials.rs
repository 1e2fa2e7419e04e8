//! Partial velocities and partial angular velocities with respect to generalized speeds.

use super::frame::Frame;
use super::vector::Vector;
use crate::Error;
use crate::symbolic::{Expr, linear_decompose};

/// The partial velocities `d v / d u_r` in `frame` of `v` (a velocity or an angular velocity) for each
/// generalized speed `u_r` (a speed symbol, or a coordinate's derivative `q'` when `u = q'`).
///
/// Velocities are linear in the speeds, so all partials come from one linear decomposition of the
/// measure numbers (exact); a vector that is not linear in them is differentiated speed by speed.
///
/// ```
/// use symdyn::kinematics::{Frame, Point, partial_velocities};
/// use symdyn::symbolic::Symbol;
/// let (x, theta, l) = (Symbol::coordinate("x"), Symbol::coordinate("theta"), Symbol::constant("L"));
/// let n = Frame::newtonian("N");
/// let b = n.orient_axis("B", &-n.z(), &theta.expr()).unwrap();
/// let bcm = Point::fixed_in("No", &n).locate("A", n.x() * x.expr()).locate("Bcm", b.y() * l.expr());
/// let u = [x.dt_n(1), theta.dt_n(1)];
/// let p = partial_velocities(&bcm.vel(&n).unwrap(), &u, &n).unwrap();
/// assert_eq!(p[0].to_string(), "n_x");
/// assert_eq!(p[1].to_string(), "L b_x");
/// ```
///
/// # Errors
/// [`Error::NotASymbol`] when a speed is not a leaf; [`Error::FramesNotConnected`].
pub fn partial_velocities(v: &Vector, speeds: &[Expr], frame: &Frame) -> Result<Vec<Vector>, Error> {
    let mut out = vec![Vector::zero(); speeds.len()];
    for (g, c) in v.terms() {
        // A frame whose orientation involves a speed would move with it: differentiate instead.
        let moves = g != frame && g.dcm(frame)?.iter().any(|e| speeds.iter().any(|u| e.contains(u)));
        match (moves, linear_decompose(c, speeds)) {
            (false, Ok((_, coeffs))) => {
                for (r, o) in out.iter_mut().enumerate() {
                    let comps = [coeffs[0][r].clone(), coeffs[1][r].clone(), coeffs[2][r].clone()];
                    *o = &*o + &Vector::new(g, comps);
                }
            }
            (_, Err(Error::NotASymbol { expr })) => return Err(Error::NotASymbol { expr }),
            _ => {
                let term = Vector::new(g, c.clone());
                for (o, u) in out.iter_mut().zip(speeds) {
                    *o = &*o + &term.diff(u, frame)?;
                }
            }
        }
    }
    Ok(out)
}
