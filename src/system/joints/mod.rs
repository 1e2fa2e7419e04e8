//! Joints: how a child body moves relative to its parent, and what that motion adds to a model (the
//! child's frame and joint point, coordinates, speeds, and the directions a joint load acts along).
//!
//! Every joint relates a *joint frame* and a *joint point* on the parent to a joint frame and joint
//! point on the child. At zero coordinates the two joint frames coincide and so do the two joint points;
//! axes are given by their measure numbers in the parent's joint frame (sympy's convention). The joint
//! frame of a body is its own frame unless [`Joint::parent_frame`] or [`Joint::child_frame`] says
//! otherwise; its joint point is its mass centre unless [`Joint::parent_point`] or
//! [`Joint::child_point`] places it.

mod closure;
pub(crate) mod motion;

pub(crate) use closure::{loop_residuals, perpendiculars};
pub(crate) use motion::{DofAxis, Motion, joint_motion};

use super::body::BodyId;
use crate::kinematics::{Mat3, Point};
use crate::symbolic::{Expr, Symbol};

/// A joint of a [`super::System`], by its place in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct JointId(pub(crate) usize, pub(crate) u64);

/// What the generalized speeds of a rotational joint are.
///
/// The default is [`JointSpeeds::AngularVelocity`]: the child's angular velocity in the parent, by its
/// measure numbers in the child's joint frame. Its equations are shorter (the body's angular velocity
/// is `u1 c_x + u2 c_y + u3 c_z` with no trigonometry, and Euler's equations come out directly; sympy
/// issue 23075 counts 7,484 against 43,722 operations for the two choices on one model) and the
/// speeds stay finite where the angles' rates do not (gimbal lock). For pin, cylindrical, planar and
/// universal joints with perpendicular axes the two choices are the same speeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JointSpeeds {
    /// The angular velocity's measure numbers in the child's joint frame.
    #[default]
    AngularVelocity,
    /// The coordinates' rates, `u = q'` (sympy's choice).
    Rates,
}

/// Where a joint sits on a body.
#[derive(Clone, Debug)]
pub enum JointPoint {
    /// At the body's mass centre.
    MassCenter,
    /// At this offset from the mass centre, by its measure numbers in the body's frame.
    Offset([Expr; 3]),
    /// At a point fixed in the body (for the ground or an already attached parent).
    Point(Point),
}

/// How a joint's frame sits in a body.
#[derive(Clone, Debug)]
pub enum JointFrame {
    /// The body's own frame.
    Body,
    /// A frame fixed in the body: `^J R^B`, whose row `i` is the joint frame's `i`-th unit vector in the
    /// body's frame.
    Dcm(Mat3),
    /// The frame fixed in the body whose `x` axis is along this direction (measure numbers in the body's
    /// frame), turned from the body's frame by the smallest rotation that does it.
    AlignX([Expr; 3]),
}

/// The kinds of joint, with their axes (measure numbers in the parent's joint frame).
#[derive(Clone, Debug)]
pub enum JointKind {
    /// One rotation about `axis` (default `x`).
    Pin {
        /// The axis.
        axis: [Expr; 3],
    },
    /// One translation along `axis` (default `x`).
    Prismatic {
        /// The axis.
        axis: [Expr; 3],
    },
    /// A rotation about `axis` and a translation along it (default `x`): coordinates angle, then
    /// distance.
    Cylindrical {
        /// The axis.
        axis: [Expr; 3],
    },
    /// A rotation about the joint frame's `x` and translations along its `y` and `z`: coordinates
    /// angle, then the two distances.
    Planar,
    /// Three rotations (any body- or space-fixed sequence, default body-fixed `123`).
    Spherical {
        /// Axis indices, 0 for x.
        sequence: [usize; 3],
        /// Space-fixed (about the parent's axes) instead of body-fixed.
        space_fixed: bool,
    },
    /// No relative motion.
    Weld,
    /// Six degrees of freedom: the child's position in the parent's joint frame (`x, y, z`) and its
    /// orientation as a unit quaternion (`e0` scalar first, then `e1, e2, e3`); the speeds are the
    /// child's angular velocity and its joint point's velocity relative to the parent, both by their
    /// measure numbers in the child's joint frame. Seven coordinates, six speeds, no gimbal lock.
    Free,
    /// A rotation about `first` (default `x`) then one about `second` (default `y`) of the frame between.
    Universal {
        /// The first axis, in the parent's joint frame.
        first: [Expr; 3],
        /// The second axis, in the intermediate frame.
        second: [Expr; 3],
    },
}

impl JointKind {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        match self {
            JointKind::Pin { .. } | JointKind::Prismatic { .. } => 1,
            JointKind::Cylindrical { .. } | JointKind::Universal { .. } => 2,
            JointKind::Planar | JointKind::Spherical { .. } => 3,
            JointKind::Weld => 0,
            JointKind::Free => 6,
        }
    }
    /// Number of coordinates (the degrees of freedom, but seven for a free joint's quaternion).
    pub fn n_coordinates(&self) -> usize {
        if matches!(self, JointKind::Free) { 7 } else { self.dof() }
    }
    /// The kind's name, for messages.
    pub fn name(&self) -> &'static str {
        match self {
            JointKind::Pin { .. } => "pin",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::Cylindrical { .. } => "cylindrical",
            JointKind::Planar => "planar",
            JointKind::Spherical { .. } => "spherical",
            JointKind::Weld => "weld",
            JointKind::Free => "free",
            JointKind::Universal { .. } => "universal",
        }
    }
}

fn unit_x() -> [Expr; 3] {
    [Expr::one(), Expr::zero(), Expr::zero()]
}

/// A joint between a parent and a child body, described before it is added
/// ([`super::System::join`]).
///
/// ```
/// use symdyn::system::{Inertia, Joint, System, xyz};
/// use symdyn::symbolic::Symbol;
/// let (m, l) = (Symbol::constant("m"), Symbol::constant("l"));
/// let mut sys = System::new();
/// let rod = sys.rigid_body("rod", &m, Inertia::principal(0, 0, 0))?;
/// let hinge = sys.join(Joint::pin("hinge", sys.ground(), rod).axis(xyz(0, 0, 1)).child_point(xyz(0, &l, 0)))?;
/// assert_eq!(sys.coordinates(hinge)?[0].name(), "q_hinge");
/// assert_eq!(sys.speeds(hinge)?[0].name(), "u_hinge");
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
#[must_use = "a joint does nothing until it is added with `System::join`"]
pub struct Joint {
    pub(crate) name: String,
    pub(crate) kind: JointKind,
    pub(crate) parent: BodyId,
    pub(crate) child: BodyId,
    pub(crate) parent_point: JointPoint,
    pub(crate) child_point: JointPoint,
    pub(crate) parent_frame: JointFrame,
    pub(crate) child_frame: JointFrame,
    pub(crate) coordinates: Option<Vec<Symbol>>,
    pub(crate) speeds: Option<Vec<Symbol>>,
    /// What the speeds are, when the user said so.
    pub(crate) speed_choice: Option<JointSpeeds>,
}

impl Joint {
    fn new(name: impl Into<String>, kind: JointKind, parent: BodyId, child: BodyId) -> Joint {
        Joint {
            name: name.into(),
            kind,
            parent,
            child,
            parent_point: JointPoint::MassCenter,
            child_point: JointPoint::MassCenter,
            parent_frame: JointFrame::Body,
            child_frame: JointFrame::Body,
            coordinates: None,
            speeds: None,
            speed_choice: None,
        }
    }
    /// A pin (revolute) joint: one rotation about an axis ([`Joint::axis`], default `x`).
    pub fn pin(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Pin { axis: unit_x() }, parent, child)
    }
    /// A prismatic (slider) joint: one translation along an axis (default `x`).
    pub fn prismatic(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Prismatic { axis: unit_x() }, parent, child)
    }
    /// A cylindrical joint: rotation about and translation along one axis (default `x`).
    pub fn cylindrical(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Cylindrical { axis: unit_x() }, parent, child)
    }
    /// A planar joint: rotation about the joint frame's `x`, translation in its `y`-`z` plane.
    pub fn planar(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Planar, parent, child)
    }
    /// A spherical (ball) joint: three rotations, body-fixed `123` unless [`Joint::sequence`] says
    /// otherwise.
    pub fn spherical(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Spherical { sequence: [0, 1, 2], space_fixed: false }, parent, child)
    }
    /// A weld: the child fixed to the parent.
    pub fn weld(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Weld, parent, child)
    }
    /// A free joint (a floating body): position and unit quaternion, with the body-frame angular
    /// velocity and velocity as speeds. Coordinates `x_J, y_J, z_J, e0_J, e1_J, e2_J, e3_J` and speeds
    /// `wx_J, wy_J, wz_J, vx_J, vy_J, vz_J` unless named.
    pub fn free(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        Joint::new(name, JointKind::Free, parent, child)
    }
    /// A universal (Hooke) joint: rotations about two axes (default `x`, then `y` of the frame between).
    pub fn universal(name: impl Into<String>, parent: BodyId, child: BodyId) -> Joint {
        let y = [Expr::zero(), Expr::one(), Expr::zero()];
        Joint::new(name, JointKind::Universal { first: unit_x(), second: y }, parent, child)
    }

    /// The axis of a pin, prismatic or cylindrical joint (measure numbers in the parent's joint frame);
    /// for a universal joint, the first axis. Ignored by the other kinds.
    pub fn axis(mut self, axis: [Expr; 3]) -> Joint {
        match &mut self.kind {
            JointKind::Pin { axis: a } | JointKind::Prismatic { axis: a } | JointKind::Cylindrical { axis: a } => {
                *a = axis
            }
            JointKind::Universal { first, .. } => *first = axis,
            _ => {}
        }
        self
    }
    /// The second axis of a universal joint (measure numbers in the frame between the two rotations).
    pub fn second_axis(mut self, axis: [Expr; 3]) -> Joint {
        if let JointKind::Universal { second, .. } = &mut self.kind {
            *second = axis;
        }
        self
    }
    /// The rotation sequence of a spherical joint (`"123"`, `"3-1-3"`, `"zyx"`), about the child's own
    /// axes (`space_fixed = false`) or the parent's.
    ///
    /// # Errors
    /// [`crate::Error::InvalidRotationSequence`].
    pub fn sequence(mut self, seq: &str, space_fixed: bool) -> Result<Joint, crate::Error> {
        let s = crate::kinematics::parse_sequence(seq)?;
        if let JointKind::Spherical { sequence, space_fixed: sf } = &mut self.kind {
            *sequence = s;
            *sf = space_fixed;
        }
        Ok(self)
    }
    /// The joint point on the parent, as an offset from its mass centre in its frame.
    pub fn parent_point(mut self, offset: [Expr; 3]) -> Joint {
        self.parent_point = JointPoint::Offset(offset);
        self
    }
    /// The joint point on the parent, as a point fixed in it.
    pub fn parent_at(mut self, p: &Point) -> Joint {
        self.parent_point = JointPoint::Point(p.clone());
        self
    }
    /// The joint point on the child, as an offset from its mass centre in its frame.
    pub fn child_point(mut self, offset: [Expr; 3]) -> Joint {
        self.child_point = JointPoint::Offset(offset);
        self
    }
    /// The joint frame on the parent.
    pub fn parent_frame(mut self, f: JointFrame) -> Joint {
        self.parent_frame = f;
        self
    }
    /// The joint frame on the child.
    pub fn child_frame(mut self, f: JointFrame) -> Joint {
        self.child_frame = f;
        self
    }
    /// Names the coordinates (default `q_<joint>`, or `q0_<joint>, q1_<joint>, ...`).
    pub fn coordinates(mut self, q: &[Symbol]) -> Joint {
        self.coordinates = Some(q.to_vec());
        self
    }
    /// Names the speeds (default `u_<joint>`, or `u0_<joint>, ...`). A spherical joint's named speeds
    /// need [`Joint::speeds_as`] too: they could be the angles' rates (sympy's) or the angular
    /// velocity's measure numbers, and [`crate::system::System::join`] refuses to guess
    /// ([`crate::Error::SpeedsUnstated`]).
    pub fn speeds(mut self, u: &[Symbol]) -> Joint {
        self.speeds = Some(u.to_vec());
        self
    }
    /// Chooses what the speeds of a rotational joint are ([`JointSpeeds`]).
    pub fn speeds_as(mut self, choice: JointSpeeds) -> Joint {
        self.speed_choice = Some(choice);
        self
    }
    /// The joint's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The joint's kind.
    pub fn kind(&self) -> &JointKind {
        &self.kind
    }
}
