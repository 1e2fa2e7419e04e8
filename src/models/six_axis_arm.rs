//! A six-axis industrial arm in the UR5's layout, built from joints: a base turning about the
//! vertical, shoulder, elbow and first wrist joints about parallel horizontal axes, a second wrist
//! joint about the forearm's normal and a third about the flange's. Its published values
//! ([`SixAxisArm::ur5`]: the UR5's Denavit-Hartenberg lengths and link masses, inertias of uniform
//! cylinders about each link) are decimals, as a URDF's are: the test of compiling decimal models as
//! fast as symbolic ones.

use crate::Error;
use crate::dynamics::{Eom, Model};
use crate::symbolic::{Bindings, Expr, Symbol};
use crate::system::{Actuator, Inertia, Joint, JointId, System, xyz};

/// The arm, its joints, torques and constants.
#[derive(Clone, Debug)]
pub struct SixAxisArm {
    /// The six joints, base to flange.
    pub joints: [JointId; 6],
    /// The joint torques (inputs).
    pub torques: [Symbol; 6],
    /// Every constant: the six masses, the six lengths `d1, a2, a3, d4, d5, d6`, the links' radii
    /// `r1..r6` and `g`.
    pub constants: Vec<Symbol>,
    /// The model.
    pub model: Model,
}

impl SixAxisArm {
    /// The UR5's values: masses 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg; `d1 = 0.089159`,
    /// `a2 = 0.425`, `a3 = 0.39225`, `d4 = 0.10915`, `d5 = 0.09465`, `d6 = 0.0823` m; link radii
    /// 0.06, 0.054, 0.04, 0.0375, 0.0375, 0.0375 m; `g = 9.80665`.
    pub fn ur5(&self) -> Bindings {
        let values = [
            3.7, 8.393, 2.275, 1.219, 1.219, 0.1879, 0.089159, 0.425, 0.39225, 0.10915, 0.09465, 0.0823, 0.06, 0.054,
            0.04, 0.0375, 0.0375, 0.0375, 9.80665,
        ];
        let mut b = Bindings::new();
        for (s, v) in self.constants.iter().zip(values) {
            b.set(s, v);
        }
        b
    }

    /// Kane's equations with the UR5's values put in as decimal constants (what a URDF reader gives).
    ///
    /// # Errors
    /// Kane's method's.
    pub fn ur5_decimal_equations(&self) -> Result<Eom, Error> {
        let b = self.ur5();
        let pairs: Vec<(Expr, Expr)> = self
            .constants
            .iter()
            .map(|s| (s.expr(), Expr::float(b.get(s, 0).expect("every constant has a value"))))
            .collect();
        Ok(crate::dynamics::kane(&self.model)?.subs(&pairs))
    }
}

/// Builds the arm. Link `k` is a uniform cylinder of mass `m_k`, radius `r_k` and its own length,
/// along its frame's `z` (base, wrists) or `x` (upper arm and forearm); each joint carries a torque
/// input `T_k`; gravity `g` acts along `-n_z`.
///
/// # Errors
/// None for this fixed definition; the builder's errors are passed on.
///
/// ```
/// let arm = symdyn::models::six_axis_arm()?;
/// assert_eq!(arm.model.coordinates().len(), 6);
/// let eom = symdyn::dynamics::kane(&arm.model)?;
/// assert_eq!(eom.inputs().len(), 6);
/// # Ok::<(), symdyn::Error>(())
/// ```
pub fn six_axis_arm() -> Result<SixAxisArm, Error> {
    let masses = ["m1", "m2", "m3", "m4", "m5", "m6"].map(Symbol::constant);
    let lengths = ["d1", "a2", "a3", "d4", "d5", "d6"].map(Symbol::constant);
    let radii = ["r1", "r2", "r3", "r4", "r5", "r6"].map(Symbol::constant);
    let g = Symbol::constant("g");
    let torques = ["T1", "T2", "T3", "T4", "T5", "T6"].map(Symbol::input);
    // A uniform cylinder about its centre: m r^2 / 2 about its axis, m (3 r^2 + l^2) / 12 across.
    let across = |m: &Symbol, r: &Symbol, l: &Symbol| m * &(Expr::int(3) * r.expr().powi(2) + l.expr().powi(2)) / 12;
    let along = |m: &Symbol, r: &Symbol| m * &r.expr().powi(2) / 2;
    let mut sys = System::new();
    let mut bodies = Vec::with_capacity(6);
    for k in 0..6 {
        let (m, r, l) = (&masses[k], &radii[k], &lengths[k]);
        // Links 2 and 3 lie along x; the others along z.
        let inertia = if k == 1 || k == 2 {
            Inertia::principal(along(m, r), across(m, r, l), across(m, r, l))
        } else {
            Inertia::principal(across(m, r, l), across(m, r, l), along(m, r))
        };
        bodies.push(sys.rigid_body(&format!("link{}", k + 1), m, inertia)?);
    }
    let half = |l: &Symbol| l.expr() / 2;
    let [d1, a2, a3, d4, d5, d6] = &lengths;
    let j = [
        Joint::pin("base", sys.ground(), bodies[0]).axis(xyz(0, 0, 1)).child_point(xyz(0, 0, -half(d1))),
        Joint::pin("shoulder", bodies[0], bodies[1])
            .axis(xyz(0, 1, 0))
            .parent_point(xyz(0, 0, half(d1)))
            .child_point(xyz(-half(a2), 0, 0)),
        Joint::pin("elbow", bodies[1], bodies[2])
            .axis(xyz(0, 1, 0))
            .parent_point(xyz(half(a2), 0, 0))
            .child_point(xyz(-half(a3), 0, 0)),
        Joint::pin("wrist1", bodies[2], bodies[3])
            .axis(xyz(0, 1, 0))
            .parent_point(xyz(half(a3), 0, 0))
            .child_point(xyz(0, -half(d4), 0)),
        Joint::pin("wrist2", bodies[3], bodies[4])
            .axis(xyz(0, 0, 1))
            .parent_point(xyz(0, half(d4), 0))
            .child_point(xyz(0, 0, -half(d5))),
        Joint::pin("wrist3", bodies[4], bodies[5])
            .axis(xyz(0, 1, 0))
            .parent_point(xyz(0, 0, half(d5)))
            .child_point(xyz(0, -half(d6), 0)),
    ];
    let mut joints = Vec::with_capacity(6);
    for (joint, t) in j.into_iter().zip(&torques) {
        let id = sys.join(joint)?;
        sys.add(&Actuator::new(t, id))?;
        joints.push(id);
    }
    sys.gravity(-(sys.newtonian().z() * &g));
    let mut constants: Vec<Symbol> = masses.to_vec();
    constants.extend(lengths.iter().cloned());
    constants.extend(radii.iter().cloned());
    constants.push(g);
    sys.constants(&constants).inputs(&torques);
    let model = sys.build()?;
    Ok(SixAxisArm { joints: joints.try_into().expect("six joints"), torques, constants, model })
}
