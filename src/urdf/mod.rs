//! URDF in: a robot description read into a [`System`], a front door beside [`crate::system`].
//!
//! [`parse`] reads a URDF document into a [`Urdf`] (plain data: links, inertials, shapes, joints,
//! limits, dynamics, mimics); [`Urdf::robot`] checks it as a tree, merges every fixed joint's child
//! into its parent, and builds a [`Robot`]: the [`System`] with a body per moving link, a joint per
//! moving URDF joint (named as in the file; coordinates `q_<joint>`, speeds `u_<joint>`), a torque
//! input `tau_<joint>` per degree of freedom, the file's damping (and, on request, friction) as force
//! elements, gravity, and on request a free joint `root_joint` for a floating base.
//!
//! Conventions are the URDF's: a joint's origin places the child link's frame in the parent link's
//! frame at zero coordinate, its axis is in the child link's frame, `rpy` is roll about `x`, then pitch
//! about `y`, then yaw about `z`, all about the parent's fixed axes. A body's frame is the frame of the
//! link it is named for.
//!
//! ```
//! use symdyn::urdf::{self, Options};
//! let robot = urdf::parse(r#"
//!   <robot name="pendulum">
//!     <link name="base"/>
//!     <link name="arm">
//!       <inertial>
//!         <origin xyz="0 0 -0.5"/>
//!         <mass value="2"/>
//!         <inertia ixx="0.1" iyy="0.1" izz="0.01" ixy="0" ixz="0" iyz="0"/>
//!       </inertial>
//!     </link>
//!     <joint name="hinge" type="continuous">
//!       <parent link="base"/><child link="arm"/>
//!       <axis xyz="0 1 0"/>
//!     </joint>
//!   </robot>"#)?
//!   .robot(&Options::default())?;
//! let model = robot.model()?;
//! assert_eq!(model.coordinates()[0].to_string(), "q_hinge");
//! assert_eq!(robot.torques[0].name(), "tau_hinge");
//! # Ok::<(), symdyn::Error>(())
//! ```

mod build;
mod description;
mod parse;
mod tree;

pub use build::{Base, Numbers, Options};
pub use description::{Inertial, Joint, JointDynamics, JointType, Limit, Link, Mimic, Placed, Pose, Shape, Urdf};
pub use parse::parse;

use crate::Error;
use crate::dynamics::Model;
use crate::kinematics::{Frame, Orientation, Point};
use crate::symbolic::{Bindings, Symbol};
use crate::system::{BodyId, JointId, System};
use std::collections::HashMap;

/// Reads the URDF file at `path`.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`parse`]'s errors.
pub fn read(path: impl AsRef<std::path::Path>) -> Result<Urdf, Error> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io { reason: format!("{}: {e}", path.display()) })?;
    parse(&text)
}

impl Urdf {
    /// The robot these links and joints make, by `options`.
    ///
    /// # Errors
    /// [`Error::Urdf`] naming the joint or link: a joint whose parent or child is not a link of the
    /// file, a link that is the child of two joints, a cycle, links in two trees, a mimic of a joint
    /// that does not move; the system builder's errors otherwise.
    pub fn robot(&self, options: &Options) -> Result<Robot, Error> {
        let tree = tree::reduce(self, options.base == Base::Floating)?;
        build::build(self, &tree, options)
    }
}

/// A robot read from a URDF: its [`System`] and how the file's names map onto it.
#[derive(Clone, Debug)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// The description it was built from (shapes, limits and dynamics as data).
    pub urdf: Urdf,
    /// The system: add loads or elements to it before [`Robot::model`].
    pub system: System,
    /// The moving joints by their URDF names, in the order of the model's coordinates (the floating
    /// base's `root_joint` first).
    pub joints: Vec<(String, JointId)>,
    /// The bodies by the link whose frame each has.
    pub bodies: Vec<(String, BodyId)>,
    places: HashMap<String, tree::LinkPlace>,
    /// Each body's mass centre in its frame (numbers or constants).
    centers: Vec<[crate::symbolic::Expr; 3]>,
    /// The torque (or force) inputs, one per actuated degree of freedom, in joint order.
    pub torques: Vec<Symbol>,
    /// The constants made with [`Numbers::Symbolic`] (empty otherwise).
    pub constants: Vec<Symbol>,
    /// The file's values of [`Robot::constants`].
    pub values: Bindings,
}

impl Robot {
    /// The model of the system.
    ///
    /// # Errors
    /// [`System::build`]'s.
    pub fn model(&self) -> Result<Model, Error> {
        self.system.build()
    }

    /// A moving joint by its URDF name.
    ///
    /// # Errors
    /// [`Error::Urdf`] when no moving joint has that name (a fixed joint was merged away).
    pub fn joint(&self, name: &str) -> Result<JointId, Error> {
        self.joints.iter().find(|(n, _)| n == name).map(|(_, j)| *j).ok_or_else(|| Error::Urdf {
            element: format!("joint `{name}`"),
            line: 0,
            problem: "is not a moving joint of this robot".into(),
        })
    }

    fn place(&self, link: &str) -> Result<&tree::LinkPlace, Error> {
        self.places.get(link).ok_or_else(|| Error::Urdf {
            element: format!("link `{link}`"),
            line: 0,
            problem: "is not a link of this robot".into(),
        })
    }

    /// The frame of `link`: the frame of the body that carries it, turned by the fixed joints between.
    ///
    /// # Errors
    /// [`Error::Urdf`] for an unknown link.
    pub fn link_frame(&self, link: &str) -> Result<Frame, Error> {
        let place = *self.place(link)?;
        let body_frame = match place.body {
            Some(b) => self.system.frame(self.bodies[b].1)?,
            None => self.system.newtonian().clone(),
        };
        if place.placement.rotation == tree::IDENTITY {
            return Ok(body_frame);
        }
        let r = tree::transpose(&place.placement.rotation);
        body_frame
            .orient(build::ident(link), Orientation::Dcm(crate::kinematics::Mat3::from_fn(|i, j| build::num(r[i][j]))))
    }

    /// The point at `offset` (in `link`'s frame) from `link`'s origin, fixed in the body that carries it.
    ///
    /// # Errors
    /// [`Error::Urdf`] for an unknown link.
    pub fn link_point(&self, link: &str, offset: [f64; 3]) -> Result<Point, Error> {
        let place = *self.place(link)?;
        let at = place.placement.then(&tree::Placement { rotation: tree::IDENTITY, translation: offset }).translation;
        let name = format!("{}_point", build::ident(link));
        match place.body {
            Some(b) => {
                let id = self.bodies[b].1;
                let frame = self.system.frame(id)?;
                let c = &self.centers[b];
                let d: [crate::symbolic::Expr; 3] = std::array::from_fn(|k| build::num(at[k]) - &c[k]);
                let v = frame.x() * &d[0] + frame.y() * &d[1] + frame.z() * &d[2];
                Ok(self.system.mass_center(id)?.locate(name, v))
            }
            None => {
                let n = self.system.newtonian();
                let v = n.x() * build::num(at[0]) + n.y() * build::num(at[1]) + n.z() * build::num(at[2]);
                Ok(self.system.origin().locate(name, v))
            }
        }
    }

    /// The name of the model's body that carries `link` (fixed joints merge links into one body);
    /// `None` for a link fixed to the ground.
    ///
    /// # Errors
    /// [`Error::Urdf`] for an unknown link.
    pub fn body_of_link(&self, link: &str) -> Result<Option<String>, Error> {
        let place = *self.place(link)?;
        Ok(place.body.map(|b| build::ident(&self.bodies[b].0)))
    }

    /// The origin of `link`'s frame.
    ///
    /// # Errors
    /// [`Error::Urdf`] for an unknown link.
    pub fn link_origin(&self, link: &str) -> Result<Point, Error> {
        self.link_point(link, [0.0; 3])
    }
}
