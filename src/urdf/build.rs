//! The reduced tree made into a [`System`]: a body per moving link, a joint per moving URDF joint
//! (placements as joint frames and points), a torque input per degree of freedom, the file's damping
//! and friction as force elements, its limits as joint limits when asked, gravity, and a free joint
//! for a floating base.

use super::Robot;
use super::description::{JointType, Urdf};
use super::tree::{self, M3, Tree};
use crate::Error;
use crate::kinematics::Mat3;
use crate::symbolic::{Bindings, Expr, Symbol};
use crate::system::{
    Actuator, CoulombFriction, HuntCrossley, Inertia, Joint, JointFrame, JointLimit, LinearDamper, System,
};

/// How the robot's base is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Base {
    /// The root link is the ground.
    #[default]
    Fixed,
    /// The root link moves on a free joint to the ground (`root_joint`: position, unit quaternion,
    /// angular velocity and velocity in the root link's frame).
    Floating,
}

/// How the file's numbers enter the equations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Numbers {
    /// As written: decimals in the equations, compiled as constants.
    #[default]
    AsWritten,
    /// Each nonzero mass, mass-centre coordinate, inertia entry and joint offset as a constant
    /// (`m_<body>`, `cx_<body>`, `Ixx_<body>`, ..., `x_<joint>`, ...) and gravity as `g`, with the
    /// file's values in [`Robot::values`]: for identification and sensitivities. Rotations stay numbers.
    Symbolic,
}

/// What to make of a URDF.
///
/// ```
/// use symdyn::urdf::{Base, Options};
/// let o = Options::default().base(Base::Floating).friction(Some(50.0));
/// assert_eq!(o.gravity_vector(), [0.0, 0.0, -9.81]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub(crate) base: Base,
    pub(crate) numbers: Numbers,
    pub(crate) torques: bool,
    pub(crate) damping: bool,
    pub(crate) friction: Option<f64>,
    pub(crate) limits: Option<(f64, f64)>,
    pub(crate) gravity: [f64; 3],
}

impl Default for Options {
    fn default() -> Options {
        Options {
            base: Base::Fixed,
            numbers: Numbers::AsWritten,
            torques: true,
            damping: true,
            friction: None,
            limits: None,
            gravity: [0.0, 0.0, -9.81],
        }
    }
}

impl Options {
    /// A fixed or a floating base (default fixed).
    pub fn base(mut self, base: Base) -> Options {
        self.base = base;
        self
    }
    /// Numbers as written or as constants (default as written).
    pub fn numbers(mut self, numbers: Numbers) -> Options {
        self.numbers = numbers;
        self
    }
    /// A torque (or force) input `tau_<joint>` per actuated degree of freedom (default on).
    pub fn torques(mut self, on: bool) -> Options {
        self.torques = on;
        self
    }
    /// The `<dynamics damping>` of each joint as a [`LinearDamper`] (default on).
    pub fn damping(mut self, on: bool) -> Options {
        self.damping = on;
        self
    }
    /// The `<dynamics friction>` of each joint as a [`CoulombFriction`] whose sign is smoothed with
    /// this sharpness (s/rad); `None` (the default) leaves friction out, as most simulators do.
    pub fn friction(mut self, sharpness: Option<f64>) -> Options {
        self.friction = sharpness;
        self
    }
    /// The `<limit lower upper>` of each revolute and prismatic joint as a [`JointLimit`] of stiffness
    /// `k` and Hunt-Crossley dissipation `c` (a linear law: `k d (1 + c d')` past a limit, in N m/rad
    /// or N/m, and s/rad or s/m); `None` (the default) leaves the limits as data, as inverse dynamics
    /// and the robotics libraries do. Each limit's gaps are in [`System::gaps`] for events.
    pub fn limits(mut self, law: Option<(f64, f64)>) -> Options {
        self.limits = law;
        self
    }
    /// Gravity in the ground frame (default `[0, 0, -9.81]`, m/s^2).
    pub fn gravity(mut self, g: [f64; 3]) -> Options {
        self.gravity = g;
        self
    }
    /// The gravity vector these options give.
    pub fn gravity_vector(&self) -> [f64; 3] {
        self.gravity
    }
}

/// A number as an expression: exact for zero and small integers, a decimal otherwise.
pub(crate) fn num(v: f64) -> Expr {
    if v == 0.0 {
        Expr::zero()
    } else if v.fract() == 0.0 && v.abs() < 1e9 {
        Expr::int(v as i64)
    } else {
        Expr::float(v)
    }
}

/// A URDF name as a symbol name: letters, digits and `_`, not starting with a digit.
pub(crate) fn ident(name: &str) -> String {
    let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.chars().next().is_none_or(|c| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

/// Numbers or constants, by the options.
struct Params {
    symbolic: bool,
    constants: Vec<Symbol>,
    values: Bindings,
}

impl Params {
    fn value(&mut self, name: String, v: f64) -> Expr {
        if !self.symbolic || v == 0.0 {
            return num(v);
        }
        let s = Symbol::constant(name);
        self.values.set(&s, v);
        self.constants.push(s.clone());
        s.expr()
    }
}

fn dcm(m: &M3) -> Mat3 {
    Mat3::from_fn(|i, j| num(m[i][j]))
}

/// Rows: an orthonormal frame whose first unit vector is `axis` (a unit vector).
fn frame_along(axis: [f64; 3]) -> M3 {
    let helper = if axis[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let cross =
        |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let y = cross(axis, helper);
    let n = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]).sqrt();
    let y = y.map(|c| c / n);
    let z = cross(axis, y);
    [axis, y, z].map(|r| r.map(super::description::snap))
}

pub(crate) fn build(urdf: &Urdf, tree: &Tree, options: &Options) -> Result<Robot, Error> {
    let mut p =
        Params { symbolic: options.numbers == Numbers::Symbolic, constants: Vec::new(), values: Bindings::new() };
    let mut sys = System::new();
    let mut bodies = Vec::with_capacity(tree.bodies.len());
    for b in &tree.bodies {
        let n = ident(&b.link);
        let mass = p.value(format!("m_{n}"), b.mass);
        let names = ["Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Izx"];
        let inertia = std::array::from_fn(|k| p.value(format!("{}_{n}", names[k]), b.inertia[k]));
        bodies.push(sys.rigid_body(&n, mass, Inertia::new(inertia))?);
    }
    let centers: Vec<[Expr; 3]> = tree
        .bodies
        .iter()
        .map(|b| {
            let n = ident(&b.link);
            [0, 1, 2].map(|k| p.value(format!("c{}_{n}", ["x", "y", "z"][k]), b.mass_center[k]))
        })
        .collect();
    let neg = |v: &[Expr; 3]| v.clone().map(|c| -c);
    let mut joints = Vec::new();
    let mut torques = Vec::new();
    if tree.floating {
        let j = sys.join(Joint::free("root_joint", sys.ground(), bodies[0]).child_point(neg(&centers[0])))?;
        joints.push(("root_joint".to_string(), j));
    }
    let mut mimics = Vec::new();
    for plan in &tree.joints {
        let uj = &urdf.joints[plan.joint];
        let n = ident(&uj.name);
        let parent = plan.parent.map_or(sys.ground(), |b| bodies[b]);
        let t = plan.placement.translation;
        let offset: [Expr; 3] = [0, 1, 2].map(|k| p.value(format!("{}_{n}", ["x", "y", "z"][k]), t[k]));
        let parent_point = match plan.parent {
            Some(b) => std::array::from_fn(|k| &offset[k] - &centers[b][k]),
            None => offset,
        };
        let along = if uj.kind == JointType::Planar { frame_along(uj.axis) } else { tree::IDENTITY };
        let parent_dcm = tree::mul(&along, &tree::transpose(&plan.placement.rotation));
        let axis = uj.axis.map(num);
        let child = bodies[plan.child];
        let joint = match uj.kind {
            JointType::Revolute | JointType::Continuous => Joint::pin(&n, parent, child).axis(axis),
            JointType::Prismatic => Joint::prismatic(&n, parent, child).axis(axis),
            JointType::Planar => Joint::planar(&n, parent, child),
            JointType::Floating => Joint::free(&n, parent, child),
            JointType::Spherical => Joint::spherical(&n, parent, child),
            JointType::Fixed => unreachable!("fixed joints are merged"),
        };
        let child_frame = if uj.kind == JointType::Planar { JointFrame::Dcm(dcm(&along)) } else { JointFrame::Body };
        let joint = joint
            .parent_point(parent_point)
            .parent_frame(if parent_dcm == tree::IDENTITY {
                JointFrame::Body
            } else {
                JointFrame::Dcm(dcm(&parent_dcm))
            })
            .child_frame(child_frame)
            .child_point(neg(&centers[plan.child]));
        let id = sys.join(joint)?;
        joints.push((uj.name.clone(), id));
        if uj.mimic.is_some() {
            mimics.push((plan.joint, id));
            continue;
        }
        let dof = sys.speeds(id)?.len();
        if options.torques && uj.kind != JointType::Floating {
            for i in 0..dof {
                let tau = Symbol::input(if dof == 1 { format!("tau_{n}") } else { format!("tau{i}_{n}") });
                sys.add(&Actuator::new(&tau, (id, i)))?;
                torques.push(tau);
            }
        }
        if let (Some((k, c)), Some(limit), JointType::Revolute | JointType::Prismatic) =
            (options.limits, &uj.limit, &uj.kind)
        {
            let end = |v: f64| v.is_finite().then(|| num(v));
            let (lower, upper) = (end(limit.lower), end(limit.upper));
            if lower.is_some() || upper.is_some() {
                sys.add(&JointLimit::new(id, lower, upper, HuntCrossley::new(num(k), 1, num(c))))?;
            }
        }
        if let Some(d) = uj.dynamics {
            for i in 0..dof {
                if options.damping && d.damping > 0.0 {
                    let c = p.value(format!("damping_{n}"), d.damping);
                    sys.add(&LinearDamper::new(c, (id, i)))?;
                }
                if let (Some(sharp), true) = (options.friction, d.friction > 0.0) {
                    let f = p.value(format!("friction_{n}"), d.friction);
                    sys.add(&CoulombFriction::new(1, f, num(sharp), (id, i)))?;
                }
            }
        }
    }
    // Mimic joints: q_mimic = multiplier q_joint + offset, a configuration constraint with the mimic's
    // coordinate and speed dependent.
    let (mut h, mut dq, mut du) = (Vec::new(), Vec::new(), Vec::new());
    for (k, id) in &mimics {
        let uj = &urdf.joints[*k];
        let m = uj.mimic.as_ref().expect("a mimic joint");
        let leader = joints.iter().find(|(name, _)| name == &m.joint).map(|(_, j)| *j).ok_or_else(|| Error::Urdf {
            element: format!("joint `{}`", uj.name),
            line: uj.line,
            problem: format!("mimics `{}`, which is not a moving joint of the file", m.joint),
        })?;
        let (ql, qm) = (sys.coordinates(leader)?.to_vec(), sys.coordinates(*id)?.to_vec());
        if ql.len() != 1 || qm.len() != 1 {
            return Err(Error::Urdf {
                element: format!("joint `{}`", uj.name),
                line: uj.line,
                problem: "mimics a joint, and only one-coordinate joints can mimic or be mimicked".into(),
            });
        }
        if mimics.iter().any(|(_, j)| *j == leader) {
            return Err(Error::Urdf {
                element: format!("joint `{}`", uj.name),
                line: uj.line,
                problem: format!("mimics `{}`, which itself mimics another joint", m.joint),
            });
        }
        h.push(qm[0].expr() - num(m.multiplier) * ql[0].expr() - num(m.offset));
        dq.push(qm[0].clone());
        du.push(sys.speeds(*id)?[0].clone());
    }
    if !h.is_empty() {
        sys.configuration_constraints(&h).dependent_coordinates(&dq).dependent_speeds(&du);
    }
    let g = options.gravity;
    let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    if gn > 0.0 {
        let n = sys.newtonian().clone();
        let dir = g.map(|c| num(c / gn));
        let scale = p.value("g".into(), gn);
        let v = (n.x() * &dir[0] + n.y() * &dir[1] + n.z() * &dir[2]) * &scale;
        sys.gravity(v);
    }
    sys.constants(&p.constants).inputs(&torques);
    let body_ids = tree.bodies.iter().zip(&bodies).map(|(b, id)| (b.link.clone(), *id)).collect();
    Ok(Robot {
        name: urdf.name.clone(),
        urdf: urdf.clone(),
        system: sys,
        joints,
        bodies: body_ids,
        places: tree.places.clone(),
        centers,
        torques,
        constants: p.constants,
        values: p.values,
    })
}
