//! Analysis about an operating point: linearization (`A`, `B`, parameter Jacobians), eigenvalues and
//! modes, and the Riccati equation with the LQR gain.

pub(crate) mod eigen;
pub(crate) mod linearize;
pub(crate) mod lqr;
