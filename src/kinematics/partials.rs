//! Partial velocities and partial angular velocities with respect to generalized speeds.

use super::frame::Frame;
use super::vector::Vector;
use crate::Error;
use crate::symbolic::Expr;

/// The partial velocities `d v / d u_r` in `frame` of `v` (a velocity or an angular velocity) for each
/// generalized speed `u_r` (a speed symbol, or a coordinate's derivative `q'` when `u = q'`).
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
    speeds.iter().map(|u| v.diff(u, frame)).collect()
}
