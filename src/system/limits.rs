//! Joint limits as unilateral springs: past a coordinate's lower or upper limit, an effort
//! `k d^n (1 + c d')` on the overshoot `d` pushes it back (Hunt and Crossley's law, as for contact:
//! it never pulls, and it is continuous at the limit); inside the limits, nothing. Each limit's signed
//! gap (positive inside) is the event function of its onset and release.

use super::System;
use super::contact::{HuntCrossley, ramp};
use super::elements::{Applied, ForceElement, Site};
use super::joints::JointId;
use crate::Error;
use crate::symbolic::Expr;

/// Limits on one joint coordinate: either or both ends, and the law that holds them.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::symbolic::Symbol;
/// use symdyn::system::{HuntCrossley, Inertia, Joint, JointLimit, System, xyz};
/// let [m, l, k] = ["m", "l", "k"].map(Symbol::constant);
/// let mut sys = System::new();
/// let arm = sys.rigid_body("arm", &m, Inertia::principal(0, 0, &m * &l * &l / 12))?;
/// let pin = sys.join(Joint::pin("pin", sys.ground(), arm).axis(xyz(0, 0, 1)))?;
/// sys.add(&JointLimit::new(pin, Some((-1.0).into()), Some(1.0.into()), HuntCrossley::new(&k, 1, 0)))?;
/// assert_eq!(sys.gaps().len(), 2);
/// let eom = kane(&sys.build()?)?;
/// # let _ = eom;
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct JointLimit {
    site: (JointId, usize),
    lower: Option<Expr>,
    upper: Option<Expr>,
    law: HuntCrossley,
}

impl JointLimit {
    /// Limits on a joint's first coordinate (`None` for an open end).
    pub fn new(joint: JointId, lower: Option<Expr>, upper: Option<Expr>, law: HuntCrossley) -> JointLimit {
        JointLimit { site: (joint, 0), lower, upper, law }
    }
    /// The same on coordinate `index` of the joint.
    pub fn coordinate(mut self, index: usize) -> JointLimit {
        self.site.1 = index;
        self
    }
}

impl ForceElement for JointLimit {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        self.law.check("joint limit")?;
        if let (Some(lo), Some(hi)) = (&self.lower, &self.upper)
            && let (Some(a), Some(b)) = (lo.as_number().map(|n| n.to_f64()), hi.as_number().map(|n| n.to_f64()))
            && a > b
        {
            return Err(Error::InvalidElement {
                element: "joint limit",
                why: "the lower limit must not be above the upper",
                value: format!("[{a}, {b}]"),
            });
        }
        let site = Site::Joint(self.site.0, self.site.1);
        let (q, _) = site.measure(sys)?;
        let mut effort = Expr::zero();
        let mut gaps = Vec::new();
        // Below the lower limit the effort drives q up; above the upper, down.
        for (end, sign, name) in [(&self.lower, 1, "lower"), (&self.upper, -1, "upper")] {
            let Some(limit) = end else { continue };
            let gap = (&q - limit) * Expr::int(sign);
            let d = ramp(&-&gap);
            let push = self.law.magnitude(&d, &d.dt());
            effort += push * Expr::int(sign);
            gaps.push((format!("{name} limit"), gap));
        }
        Ok(Applied { loads: site.loads(sys, &effort, None)?, potential: None, pathways: Vec::new(), gaps })
    }
}
