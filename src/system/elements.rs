//! Force elements: springs, dampers, actuators and friction, acting along a [`Pathway`] or on a joint
//! coordinate. Each gives the loads it applies and, when it is conservative, the potential energy they
//! derive from, so that [`crate::dynamics::Model::total_energy`] includes it and Lagrange's method can
//! take it as a potential.
//!
//! Signs: along a pathway a positive force pushes the ends apart (sympy's convention); on a joint
//! coordinate a positive effort drives the coordinate up (a torque on the child about the joint axis,
//! its reaction on the parent).

use super::System;
use super::joints::{DofAxis, JointId};
use super::pathways::Pathway;
use crate::Error;
use crate::dynamics::Load;
use crate::symbolic::Expr;

/// What a force element puts into a model.
#[derive(Clone, Debug, Default)]
pub struct Applied {
    /// The loads.
    pub loads: Vec<Load>,
    /// For a conservative element, the potential energy `V(q)` whose negative gradient the loads are.
    pub potential: Option<Expr>,
    /// The pathways the element acts along, to be drawn: each with a name and its tension (the force
    /// pulling the ends together; negative when it pushes them apart).
    pub pathways: Vec<(String, Pathway, Expr)>,
    /// For a contact or a limit, its signed gaps (positive apart, negative in penetration), each
    /// named: the functions whose zero crossings are its onsets and releases.
    pub gaps: Vec<(String, Expr)>,
}

/// Anything that applies loads to a [`System`]: the elements of this module, or a user's own.
pub trait ForceElement {
    /// The loads, from the system's frames and points.
    ///
    /// # Errors
    /// Whatever the element finds wrong (an unknown joint, a coordinate with no conjugate load).
    fn apply(&self, sys: &System) -> Result<Applied, Error>;
}

/// Where an element acts: along a pathway (its length and extension velocity), or on one coordinate of
/// a joint (the coordinate and its rate).
#[derive(Clone, Debug)]
pub enum Site {
    /// Along a pathway.
    Path(Pathway),
    /// On coordinate `index` of a joint.
    Joint(JointId, usize),
}

impl From<Pathway> for Site {
    fn from(p: Pathway) -> Site {
        Site::Path(p)
    }
}

impl From<JointId> for Site {
    fn from(j: JointId) -> Site {
        Site::Joint(j, 0)
    }
}

impl From<(JointId, usize)> for Site {
    fn from((j, i): (JointId, usize)) -> Site {
        Site::Joint(j, i)
    }
}

impl Site {
    /// The displacement the element measures (a length, or a joint coordinate) and its rate.
    pub(crate) fn measure(&self, sys: &System) -> Result<(Expr, Expr), Error> {
        match self {
            Site::Path(p) => {
                let length = p.length()?;
                let rate = length.dt();
                Ok((length, rate))
            }
            Site::Joint(j, i) => {
                // A loop-closing joint made no coordinates: say so, not "no joint coordinate 0 (it holds 0)".
                sys.joint_motion_of(*j, "coordinates a force element acts on")?;
                let q = sys.coordinates(*j)?.get(*i).cloned().ok_or(Error::UnknownIndex {
                    what: "joint coordinate",
                    index: *i,
                    count: sys.coordinates(*j).map_or(0, <[_]>::len),
                })?;
                Ok((q.expr(), q.dt_n(1)))
            }
        }
    }

    /// The loads of an effort `f` (a force along a pathway, a generalized force on a coordinate).
    /// `measured` is the length already found by [`Site::measure`], if it was.
    /// The pathway to draw for an element named `what` pushing its ends apart with `f`: its tension
    /// is `-f` (none for a joint site).
    fn drawn(&self, what: &str, f: &Expr) -> Vec<(String, Pathway, Expr)> {
        match self {
            Site::Path(p) => vec![(what.to_string(), p.clone(), -f)],
            Site::Joint(..) => Vec::new(),
        }
    }

    pub(crate) fn loads(&self, sys: &System, f: &Expr, measured: Option<&Expr>) -> Result<Vec<Load>, Error> {
        match self {
            Site::Path(p) => p.loads_with(f, measured),
            Site::Joint(j, i) => match sys.joint_axis(*j, *i)? {
                DofAxis::Rotation { axis, on, against } => {
                    Ok(vec![Load::torque(&on, axis.scale(f)), Load::torque(&against, axis.scale(&-f))])
                }
                DofAxis::Translation { direction, at, from, frame } => {
                    let mut out = vec![Load::force(&at, direction.scale(f)), Load::force(&from, direction.scale(&-f))];
                    // The reaction acts at the parent's point where the child's joint point is: at the
                    // parent's joint point, with the couple of the offset between them.
                    let couple = at.pos_from(&from)?.cross(&direction.scale(&-f))?;
                    if !couple.is_zero() {
                        out.push(Load::torque(&frame, couple));
                    }
                    Ok(out)
                }
            },
        }
    }
}

/// A parameter that is a number must be finite and not negative (a symbol is the user's to keep so).
pub(crate) fn not_negative(element: &'static str, what: &'static str, e: &Expr) -> Result<(), Error> {
    if e.as_number().is_some_and(|n| n.to_f64() < 0.0 || !n.to_f64().is_finite()) {
        return Err(Error::InvalidElement { element, why: what, value: e.to_string() });
    }
    Ok(())
}

/// A parameter that is a number must be finite and positive.
pub(crate) fn positive(element: &'static str, what: &'static str, e: &Expr) -> Result<(), Error> {
    if e.as_number().is_some_and(|n| n.to_f64() <= 0.0 || !n.to_f64().is_finite()) {
        return Err(Error::InvalidElement { element, why: what, value: e.to_string() });
    }
    Ok(())
}

/// A linear spring: effort `-k (x - x0)`, potential `k (x - x0)^2 / 2`.
///
/// ```
/// use symdyn::system::{Inertia, Joint, LinearSpring, Pathway, System, xyz};
/// use symdyn::symbolic::Symbol;
/// let (m, k, l0) = (Symbol::constant("m"), Symbol::constant("k"), Symbol::constant("l0"));
/// let mut sys = System::new();
/// let block = sys.particle("block", &m)?;
/// let slide = sys.join(Joint::prismatic("slide", sys.ground(), block))?;
/// let path = Pathway::linear(sys.origin(), &sys.mass_center(block)?)?;
/// sys.add(&LinearSpring::new(&k, &l0, path))?;
/// let eom = symdyn::dynamics::kane(&sys.build()?)?;
/// // -k (|q| - l0) q / |q|: the spring pulls the block back towards its free length.
/// assert_eq!(eom.forcing()[0].to_string(), "k*(l0 - sqrt(q_slide^2))*q_slide/sqrt(q_slide^2)");
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct LinearSpring {
    stiffness: Expr,
    free_length: Expr,
    site: Site,
}

impl LinearSpring {
    /// A spring of `stiffness` and free length (or free coordinate value) `free_length`.
    pub fn new(stiffness: impl Into<Expr>, free_length: impl Into<Expr>, site: impl Into<Site>) -> LinearSpring {
        LinearSpring { stiffness: stiffness.into(), free_length: free_length.into(), site: site.into() }
    }
}

impl ForceElement for LinearSpring {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        not_negative("linear spring", "the stiffness must not be negative", &self.stiffness)?;
        if matches!(self.site, Site::Path(_)) {
            not_negative("linear spring", "a free length must not be negative", &self.free_length)?;
        }
        let (x, _) = self.site.measure(sys)?;
        let measured = Some(&x);
        let stretch = &x - &self.free_length;
        let f = -(&self.stiffness * &stretch);
        Ok(Applied {
            loads: self.site.loads(sys, &f, measured)?,
            potential: Some(&self.stiffness * stretch.powi(2) / 2),
            pathways: self.site.drawn("linear spring", &f),
            gaps: Vec::new(),
        })
    }
}

/// A Duffing spring: effort `-(k d + b d^3)` with `d = x - x0`, potential `k d^2 / 2 + b d^4 / 4`
/// (`b < 0` softens it).
#[derive(Clone, Debug)]
pub struct DuffingSpring {
    linear: Expr,
    cubic: Expr,
    free_length: Expr,
    site: Site,
}

impl DuffingSpring {
    /// A spring with linear stiffness `linear`, cubic stiffness `cubic` and free length `free_length`.
    pub fn new(
        linear: impl Into<Expr>,
        cubic: impl Into<Expr>,
        free_length: impl Into<Expr>,
        site: impl Into<Site>,
    ) -> DuffingSpring {
        DuffingSpring { linear: linear.into(), cubic: cubic.into(), free_length: free_length.into(), site: site.into() }
    }
}

impl ForceElement for DuffingSpring {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        not_negative("Duffing spring", "the linear stiffness must not be negative", &self.linear)?;
        let (x, _) = self.site.measure(sys)?;
        let measured = Some(&x);
        let d = &x - &self.free_length;
        let f = -(&self.linear * &d + &self.cubic * d.powi(3));
        let v = &self.linear * d.powi(2) / 2 + &self.cubic * d.powi(4) / 4;
        Ok(Applied {
            loads: self.site.loads(sys, &f, measured)?,
            potential: Some(v),
            pathways: self.site.drawn("Duffing spring", &f),
            gaps: Vec::new(),
        })
    }
}

/// A linear damper: effort `-c x'`; it dissipates `c x'^2`.
#[derive(Clone, Debug)]
pub struct LinearDamper {
    damping: Expr,
    site: Site,
}

impl LinearDamper {
    /// A damper of coefficient `damping`.
    pub fn new(damping: impl Into<Expr>, site: impl Into<Site>) -> LinearDamper {
        LinearDamper { damping: damping.into(), site: site.into() }
    }
}

impl ForceElement for LinearDamper {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        not_negative("linear damper", "the damping must not be negative", &self.damping)?;
        let (length, v) = self.site.measure(sys)?;
        let measured = Some(&length);
        let f = -(&self.damping * v);
        Ok(Applied {
            loads: self.site.loads(sys, &f, measured)?,
            potential: None,
            pathways: self.site.drawn("linear damper", &f),
            gaps: Vec::new(),
        })
    }
}

/// An actuator: any effort (an input symbol for a motor, a control law, a force that depends on the
/// state) along a pathway or on a joint coordinate.
#[derive(Clone, Debug)]
pub struct Actuator {
    effort: Expr,
    site: Site,
}

impl Actuator {
    /// An effort `effort` at `site`: a force along a pathway (positive pushes apart), a torque or force
    /// on a joint coordinate.
    pub fn new(effort: impl Into<Expr>, site: impl Into<Site>) -> Actuator {
        Actuator { effort: effort.into(), site: site.into() }
    }
}

impl ForceElement for Actuator {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        Ok(Applied {
            loads: self.site.loads(sys, &self.effort, None)?,
            potential: None,
            pathways: self.site.drawn("actuator", &self.effort),
            gaps: Vec::new(),
        })
    }
}

/// A torque between two frames: `T a` on `target`, `-T a` on `reaction` (if any).
#[derive(Clone, Debug)]
pub struct TorqueActuator {
    torque: Expr,
    axis: crate::kinematics::Vector,
    target: crate::kinematics::Frame,
    reaction: Option<crate::kinematics::Frame>,
}

impl TorqueActuator {
    /// A torque `torque` about `axis` on `target`, reacted on `reaction`.
    pub fn new(
        torque: impl Into<Expr>,
        axis: &crate::kinematics::Vector,
        target: &crate::kinematics::Frame,
        reaction: Option<&crate::kinematics::Frame>,
    ) -> TorqueActuator {
        TorqueActuator {
            torque: torque.into(),
            axis: axis.clone(),
            target: target.clone(),
            reaction: reaction.cloned(),
        }
    }
}

impl ForceElement for TorqueActuator {
    fn apply(&self, _sys: &System) -> Result<Applied, Error> {
        if self.axis.is_zero() {
            return Err(Error::ZeroVector { what: "the axis of a torque actuator".into() });
        }
        let t = self.axis.scale(&self.torque);
        let mut loads = vec![Load::torque(&self.target, t.clone())];
        if let Some(r) = &self.reaction {
            loads.push(Load::torque(r, -t));
        }
        Ok(Applied { loads, potential: None, pathways: Vec::new(), gaps: Vec::new() })
    }
}

/// How friction's sign of the sliding velocity is taken.
#[derive(Clone, Debug)]
pub enum FrictionSign {
    /// `tanh(s v)`, smooth for any integrator; the sharpness `s` (1/velocity) is a parameter.
    Smooth(Expr),
    /// The exact sign, for simulation that stops at its changes (events).
    Exact,
}

/// Coulomb kinetic friction with Stribeck and viscous terms:
/// `F = -(mu_k N + (mu_s - mu_k) N exp(-(v / v_s)^2)) sign(v) - sigma v`, along a pathway (`v` its
/// extension velocity) or on a joint coordinate (`v` its rate). `N` is the normal force's magnitude.
#[derive(Clone, Debug)]
pub struct CoulombFriction {
    kinetic: Expr,
    normal: Expr,
    stribeck: Option<(Expr, Expr)>,
    viscous: Option<Expr>,
    sign: FrictionSign,
    site: Site,
}

impl CoulombFriction {
    /// Kinetic friction of coefficient `kinetic` under normal force `normal`, its sign smoothed with
    /// `sharpness`.
    pub fn new(
        kinetic: impl Into<Expr>,
        normal: impl Into<Expr>,
        sharpness: impl Into<Expr>,
        site: impl Into<Site>,
    ) -> CoulombFriction {
        CoulombFriction {
            kinetic: kinetic.into(),
            normal: normal.into(),
            stribeck: None,
            viscous: None,
            sign: FrictionSign::Smooth(sharpness.into()),
            site: site.into(),
        }
    }
    /// The Stribeck rise to the static coefficient `mu_s` below the Stribeck velocity `v_s`.
    pub fn stribeck(mut self, mu_s: impl Into<Expr>, v_s: impl Into<Expr>) -> CoulombFriction {
        self.stribeck = Some((mu_s.into(), v_s.into()));
        self
    }
    /// A viscous term `-sigma v`.
    pub fn viscous(mut self, sigma: impl Into<Expr>) -> CoulombFriction {
        self.viscous = Some(sigma.into());
        self
    }
    /// The exact sign instead of the smoothed one.
    pub fn exact_sign(mut self) -> CoulombFriction {
        self.sign = FrictionSign::Exact;
        self
    }
}

/// `tanh(x) = 2 / (1 + exp(-2 x)) - 1`, finite for every finite `x`.
pub(crate) fn tanh(x: &Expr) -> Expr {
    Expr::int(2) / (Expr::one() + (Expr::int(-2) * x).exp()) - Expr::one()
}

impl ForceElement for CoulombFriction {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        let el = "Coulomb friction";
        not_negative(el, "the kinetic coefficient must not be negative", &self.kinetic)?;
        not_negative(el, "the normal force must not be negative", &self.normal)?;
        let (length, v) = self.site.measure(sys)?;
        let measured = Some(&length);
        let sign = match &self.sign {
            FrictionSign::Smooth(s) => {
                positive(el, "the sharpness must be positive", s)?;
                tanh(&(s * &v))
            }
            FrictionSign::Exact => v.sign(),
        };
        let mut level = &self.kinetic * &self.normal;
        if let Some((mu_s, v_s)) = &self.stribeck {
            not_negative(el, "the static coefficient must not be negative", mu_s)?;
            positive(el, "the Stribeck velocity must be positive", v_s)?;
            let decay = (-(&v / v_s).powi(2)).exp();
            level += (mu_s - &self.kinetic) * &self.normal * decay;
        }
        let mut f = -(level * sign);
        if let Some(sigma) = &self.viscous {
            not_negative(el, "the viscous coefficient must not be negative", sigma)?;
            f -= sigma * &v;
        }
        Ok(Applied {
            loads: self.site.loads(sys, &f, measured)?,
            potential: None,
            pathways: self.site.drawn("Coulomb friction", &f),
            gaps: Vec::new(),
        })
    }
}
