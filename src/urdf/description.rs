//! What a URDF file says, as plain data: links with their inertials and shapes, joints with their
//! placements, axes, limits and dynamics. Nothing here knows the system builder; `parse` fills these
//! and `tree` checks and reduces them.

/// A placement: a translation `xyz` and a rotation by roll, pitch and yaw `rpy` about the parent's fixed
/// `x`, `y`, `z` (URDF's convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    /// The translation, in the parent frame.
    pub xyz: [f64; 3],
    /// Roll, pitch and yaw, radians.
    pub rpy: [f64; 3],
}

impl Pose {
    /// The rotation matrix whose columns are the child frame's unit vectors in the parent frame.
    ///
    /// Entries within `1e-15` of 0 or of ±1 are snapped to them, so that an angle written as
    /// `1.5707963267948966` gives a placement whose zeros are exact zeros (the difference is below the
    /// rounding of the sine and cosine themselves).
    ///
    /// ```
    /// use symdyn::urdf::Pose;
    /// let quarter = Pose { xyz: [0.0; 3], rpy: [0.0, 0.0, std::f64::consts::FRAC_PI_2] };
    /// assert_eq!(quarter.rotation(), [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    /// ```
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let [r, p, y] = self.rpy;
        let (sr, cr) = r.sin_cos();
        let (sp, cp) = p.sin_cos();
        let (sy, cy) = y.sin_cos();
        let m = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        m.map(|row| row.map(snap))
    }
}

/// `x` rounded to 0 or ±1 when it is within `1e-15` of them.
pub(crate) fn snap(x: f64) -> f64 {
    for t in [0.0, 1.0, -1.0] {
        if (x - t).abs() < 1e-15 {
            return t;
        }
    }
    x
}

/// A link's mass properties: its mass, its mass centre and the orientation of the frame its inertia is
/// given in (`origin`), and the inertia about the mass centre in that frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// The inertial frame in the link frame.
    pub origin: Pose,
    /// The mass, kg.
    pub mass: f64,
    /// `[ixx, iyy, izz, ixy, iyz, ixz]` about the mass centre, in the inertial frame.
    pub inertia: [f64; 6],
}

/// A shape as a URDF's `<geometry>` gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box of these side lengths, centred on its origin.
    Box {
        /// Side lengths along x, y, z.
        size: [f64; 3],
    },
    /// A cylinder along its origin's `z`, centred on it.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// A sphere centred on its origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along its origin's `z` (a ROS extension some files use).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part.
        length: f64,
    },
    /// A mesh file, by the name the URDF gives (often a `package://` address), with its scale.
    Mesh {
        /// The file name as written.
        filename: String,
        /// The scale along x, y, z.
        scale: [f64; 3],
    },
}

/// A shape placed in a link (a `<visual>` or `<collision>` element).
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    /// The element's name, if it has one.
    pub name: Option<String>,
    /// The shape's frame in the link frame.
    pub origin: Pose,
    /// The shape.
    pub shape: Shape,
    /// The material's colour (red, green, blue, alpha), when the element or the file's named material
    /// gives one.
    pub rgba: Option<[f64; 4]>,
}

/// A link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// Its mass properties; `None` for a link with no `<inertial>` (a massless frame).
    pub inertial: Option<Inertial>,
    /// What is drawn.
    pub visuals: Vec<Placed>,
    /// What collides.
    pub collisions: Vec<Placed>,
}

/// The kinds of URDF joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointType {
    /// A rotation about the axis, between limits.
    Revolute,
    /// A rotation about the axis, unlimited.
    Continuous,
    /// A translation along the axis.
    Prismatic,
    /// No motion: the child is merged into the parent.
    Fixed,
    /// Six degrees of freedom.
    Floating,
    /// Motion in the plane normal to the axis: two translations and a rotation about the axis.
    Planar,
    /// Three rotations about a point (an extension some files use).
    Spherical,
}

impl JointType {
    /// The name as a URDF writes it.
    pub fn name(&self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
            JointType::Floating => "floating",
            JointType::Planar => "planar",
            JointType::Spherical => "spherical",
        }
    }
}

/// A joint's `<limit>`: position limits (radians or metres), effort and velocity bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// The lower position limit (`-inf` for none).
    pub lower: f64,
    /// The upper position limit (`inf` for none).
    pub upper: f64,
    /// The largest effort (torque or force); `inf` when not given.
    pub effort: f64,
    /// The largest speed; `inf` when not given.
    pub velocity: f64,
}

/// A joint's `<dynamics>`: viscous damping and Coulomb friction.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointDynamics {
    /// Viscous damping, N m s/rad or N s/m.
    pub damping: f64,
    /// Coulomb friction, N m or N.
    pub friction: f64,
}

/// A joint's `<mimic>`: its coordinate is `multiplier * q_joint + offset`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The joint mimicked.
    pub joint: String,
    /// The multiplier (1 when not given).
    pub multiplier: f64,
    /// The offset (0 when not given).
    pub offset: f64,
}

/// A joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: JointType,
    /// The parent link.
    pub parent: String,
    /// The child link.
    pub child: String,
    /// The child link's frame in the parent link's frame, at zero coordinate.
    pub origin: Pose,
    /// The axis, a unit vector in the joint (child) frame; `x` when not given.
    pub axis: [f64; 3],
    /// The limits, if given.
    pub limit: Option<Limit>,
    /// Damping and friction, if given.
    pub dynamics: Option<JointDynamics>,
    /// The joint it mimics, if any.
    pub mimic: Option<Mimic>,
    /// The line of the `<joint>` element in the file (for messages).
    pub line: u32,
}

/// A robot as its URDF describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Urdf {
    /// The robot's name.
    pub name: String,
    /// Its links, in the order written.
    pub links: Vec<Link>,
    /// Its joints, in the order written.
    pub joints: Vec<Joint>,
}
