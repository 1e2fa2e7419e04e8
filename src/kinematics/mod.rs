//! Frame-aware vector algebra: reference frames, vectors, dyadics and points.
//!
//! Vectors keep their measure numbers in the frames they were written in; direction cosines are used only
//! where two frames meet, and consecutive rotations about one shared axis compose into one rotation, so
//! results stay as short as a textbook's.

mod dyadic;
mod frame;
mod partials;
mod point;
mod vector;

pub use dyadic::Dyadic;
pub(crate) use frame::mat_mul as frame_mat_mul;
pub use frame::{AngularVelocity, Frame, Mat3, Orientation, parse_sequence};
pub use partials::partial_velocities;
pub use point::{Point, PointBuilder};
pub use vector::Vector;
pub(crate) use vector::{cross3, mat_vec};
