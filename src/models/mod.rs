//! Models built on the layers: the chapter's cart-pole, the anchors' n-link pendulum on a cart, a double
//! pendulum, and two 3D rigid bodies (a spinning top, and a body in free rotation with speeds that are
//! not coordinate rates); a three-link spatial arm built from joints and force elements, and a six-axis arm in the UR5's
//! layout with its published (decimal) values; a forearm lifted by a biceps with activation dynamics.

mod arm_muscle;
mod bicycle;
mod cart_pole;
mod double_pendulum;
mod four_bar;
mod free_body;
mod n_pendulum_cart;
mod rolling_disc;
mod six_axis_arm;
mod spatial_arm;
mod spinning_top;

pub use arm_muscle::{ArmMuscle, arm_muscle};
pub use bicycle::{BENCHMARK_PARAMETERS, BenchmarkMatrices, Bicycle, bicycle};
pub use cart_pole::{CartPole, cart_pole};
pub use double_pendulum::{DoublePendulum, double_pendulum};
pub use four_bar::{FourBar, four_bar};
pub use free_body::{FreeBody, free_body};
pub use n_pendulum_cart::{NPendulumCart, n_pendulum_cart};
pub use rolling_disc::{
    RollingDisc, rolling_disc, rolling_disc_in_rates, rolling_disc_rolling, rolling_disc_with_dependent_speeds,
};
pub use six_axis_arm::{SixAxisArm, six_axis_arm};
pub use spatial_arm::{SpatialArm, spatial_arm};
pub use spinning_top::{SpinningTop, spinning_top};

/// The zero of `f` in `[lo, hi]`, which must bracket a sign change, by bisection to the last bit (for
/// the critical speeds the models find from eigenvalues).
pub(crate) fn bisect(
    f: impl Fn(f64) -> Result<f64, crate::Error>,
    mut lo: f64,
    mut hi: f64,
) -> Result<f64, crate::Error> {
    let flo = f(lo)?;
    if (flo > 0.0) == (f(hi)? > 0.0) {
        return Err(crate::Error::NoConvergence { what: "bisection (no sign change in the bracket)", iterations: 0 });
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (f(mid)? > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}
