//! Loads: forces applied at points and torques applied to frames.
//!
//! Uniform gravity is not a load value: it is a property of the model applied to every body
//! (`ModelBuilder::gravity`). Specified inputs such as `F_c` enter loads as input symbols.

use crate::kinematics::{Frame, Point, Vector};

/// A force at a point, or a torque on a frame (a couple: it has no point).
#[derive(Clone, Debug)]
pub enum Load {
    /// A force applied at a point.
    Force {
        /// The point of application.
        point: Point,
        /// The force.
        force: Vector,
    },
    /// A torque applied to the body in which `frame` is fixed.
    Torque {
        /// The frame.
        frame: Frame,
        /// The torque.
        torque: Vector,
    },
}

impl Load {
    /// A force `force` at `point`.
    pub fn force(point: &Point, force: Vector) -> Load {
        Load::Force { point: point.clone(), force }
    }
    /// A torque `torque` on `frame`.
    pub fn torque(frame: &Frame, torque: Vector) -> Load {
        Load::Torque { frame: frame.clone(), torque }
    }
}
