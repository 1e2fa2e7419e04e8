//! A three-link spatial arm built from joints: a base turning about the vertical, a shoulder and an
//! elbow about horizontal axes, each driven by a joint torque, and a spring-damper from a ground point
//! to the tip. The benchmark of the system builder against sympy's `System.form_eoms()`
//! (`compare/sympy_system.py` builds the same mechanism there).

use crate::Error;
use crate::dynamics::Model;
use crate::symbolic::{Bindings, Symbol};
use crate::system::{Actuator, Inertia, Joint, JointId, LinearDamper, LinearSpring, Pathway, System, xyz};

/// The arm, its system and the symbols to bind.
#[derive(Clone, Debug)]
pub struct SpatialArm {
    /// The system it was built from.
    pub system: System,
    /// The base, shoulder and elbow joints.
    pub joints: [JointId; 3],
    /// The joint torques (inputs).
    pub torques: [Symbol; 3],
    /// Every constant, in the order of [`SpatialArm::parameters`].
    pub constants: Vec<Symbol>,
    /// The model.
    pub model: Model,
}

/// Builds the arm: link 1 (length `l1`) stands on the base pin about `n_z`; links 2 and 3 (`l2`,
/// `l3`) lie along their own `x`, hinged about their parent's `y`; a spring (`k`, free length `L0`) and
/// a damper (`c`) act from the ground point `d n_x` to the tip of link 3.
///
/// # Errors
/// None for this fixed definition; the builder's errors are passed on.
///
/// ```
/// let arm = symdyn::models::spatial_arm()?;
/// assert_eq!(arm.model.coordinates().len(), 3);
/// let eom = symdyn::dynamics::kane(&arm.model)?;
/// assert_eq!(eom.inputs().len(), 3);
/// # Ok::<(), symdyn::Error>(())
/// ```
pub fn spatial_arm() -> Result<SpatialArm, Error> {
    let names = ["m1", "m2", "m3", "l1", "l2", "l3", "g", "k", "L0", "c", "d"];
    let [m1, m2, m3, l1, l2, l3, g, k, l0, c, d] = names.map(Symbol::constant);
    let torques = ["T1", "T2", "T3"].map(Symbol::input);
    let rod = |m: &Symbol, l: &Symbol| &(m * l) * l / 12;
    let mut sys = System::new();
    let a = sys.rigid_body("link1", &m1, Inertia::principal(rod(&m1, &l1), rod(&m1, &l1), 0))?;
    let b = sys.rigid_body("link2", &m2, Inertia::principal(0, rod(&m2, &l2), rod(&m2, &l2)))?;
    let e = sys.rigid_body("link3", &m3, Inertia::principal(0, rod(&m3, &l3), rod(&m3, &l3)))?;
    let base = sys.join(Joint::pin("base", sys.ground(), a).axis(xyz(0, 0, 1)).child_point(xyz(0, 0, -&l1 / 2)))?;
    let shoulder = Joint::pin("shoulder", a, b).axis(xyz(0, 1, 0)).parent_point(xyz(0, 0, &l1 / 2));
    let shoulder = sys.join(shoulder.child_point(xyz(-&l2 / 2, 0, 0)))?;
    let elbow = Joint::pin("elbow", b, e).axis(xyz(0, 1, 0)).parent_point(xyz(&l2 / 2, 0, 0));
    let elbow = sys.join(elbow.child_point(xyz(-&l3 / 2, 0, 0)))?;
    for (j, t) in [base, shoulder, elbow].iter().zip(&torques) {
        sys.add(&Actuator::new(t, *j))?;
    }
    let tip = sys.point(e, "tip", xyz(&l3 / 2, 0, 0))?;
    let anchor = sys.origin().locate("G", sys.newtonian().x() * &d);
    let path = Pathway::linear(&anchor, &tip)?;
    sys.add(&LinearSpring::new(&k, &l0, path.clone()))?.add(&LinearDamper::new(&c, path))?;
    sys.gravity(-(sys.newtonian().z() * &g));
    let constants = vec![m1, m2, m3, l1, l2, l3, g, k, l0, c, d];
    sys.constants(&constants).inputs(&torques);
    let model = sys.build()?;
    Ok(SpatialArm { system: sys, joints: [base, shoulder, elbow], torques, constants, model })
}

impl SpatialArm {
    /// Masses 1, 0.8, 0.5 kg; lengths 0.4, 0.5, 0.4 m; `g = 9.81`; a spring of 20 N/m, free length
    /// 0.3 m, and a damper of 0.5 N s/m, anchored 0.6 m out along `n_x`.
    pub fn parameters(&self) -> Bindings {
        let mut b = Bindings::new();
        for (s, v) in self.constants.iter().zip([1.0, 0.8, 0.5, 0.4, 0.5, 0.4, 9.81, 20.0, 0.3, 0.5, 0.6]) {
            b.set(s, v);
        }
        b
    }
}
