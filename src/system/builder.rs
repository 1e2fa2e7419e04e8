//! The system builder: bodies, joints between them, force elements, loads, gravity, constraints and
//! inputs, giving a [`Model`] through [`ModelBuilder`] (one path from a definition to equations).

use super::body::{BodyDef, BodyId, BodyKind, Inertia};
use super::elements::ForceElement;
use super::joints::{DofAxis, Joint, JointId, Motion, joint_motion, loop_residuals};
use super::pathways::Pathway;
use crate::Error;
use crate::dynamics::{Body, Load, Model, ModelBuilder};
use crate::kinematics::{Frame, Point, Vector};
use crate::symbolic::{Evaluator, Expr, Symbol};

#[derive(Clone, Debug)]
struct JointRecord {
    joint: Joint,
    /// What the joint made when it attached its child; `None` for a joint that closes a loop.
    motion: Option<Motion>,
}

/// A mechanism described by its bodies and joints; [`System::build`] gives its [`Model`].
///
/// The ground is the Newtonian frame `N` with its origin `O`. Each joint attaches a child to a parent
/// already attached (the ground first); a joint whose child is already attached closes a kinematic loop,
/// and the directions it constrains become configuration constraints, their dependent coordinates and
/// speeds chosen at a generic configuration unless named ([`System::dependent_coordinates`]).
///
/// ```
/// use symdyn::system::{Inertia, Joint, System, xyz};
/// use symdyn::symbolic::Symbol;
/// let [m, l, g] = ["m", "l", "g"].map(Symbol::constant);
/// let mut sys = System::new();
/// let bob = sys.particle("bob", &m)?;
/// sys.join(Joint::pin("hinge", sys.ground(), bob).axis(xyz(0, 0, 1)).child_point(xyz(0, &l, 0)))?;
/// sys.gravity(-(sys.newtonian().y() * &g));
/// let eom = symdyn::dynamics::kane(&sys.build()?)?;
/// assert_eq!(eom.mass_matrix()[(0, 0)].to_string(), "l^2*m");
/// assert_eq!(eom.forcing()[0].to_string(), "-g*l*m*sin(q_hinge)");
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct System {
    /// This system's tag, carried by the ids it hands out so that another system's are refused.
    tag: u64,
    newtonian: Frame,
    origin: Point,
    bodies: Vec<BodyDef>,
    joints: Vec<JointRecord>,
    loads: Vec<Load>,
    pathways: Vec<(String, Pathway, Expr)>,
    gaps: Vec<(String, Expr)>,
    elements_with_gaps: usize,
    conservative: Vec<(Expr, Vec<Load>)>,
    gravity: Option<Vector>,
    constants: Vec<Symbol>,
    inputs: Vec<Symbol>,
    units: Vec<(Symbol, String)>,
    configuration: Vec<Expr>,
    /// How many of `configuration` the user gave (the rest are loop-closing joints').
    user_configuration: usize,
    velocity: Vec<Expr>,
    dependent_coordinates: Vec<Symbol>,
    dependent_speeds: Vec<Symbol>,
    first_order: Vec<(Symbol, Expr)>,
}

impl Default for System {
    fn default() -> System {
        System::new()
    }
}

impl System {
    /// A system whose ground is the Newtonian frame `N` with origin `O`.
    pub fn new() -> System {
        let n = Frame::newtonian("N");
        let o = Point::fixed_in("O", &n);
        System::with_ground(&n, &o)
    }
    /// A system whose ground is the Newtonian frame `n` with origin `o` (a point fixed in it).
    pub fn with_ground(n: &Frame, o: &Point) -> System {
        let ground = BodyDef {
            name: n.name().to_string(),
            mass: Expr::zero(),
            kind: BodyKind::Ground,
            frame: Some(n.clone()),
            mass_center: Some(o.clone()),
        };
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        System {
            tag: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            newtonian: n.clone(),
            origin: o.clone(),
            bodies: vec![ground],
            joints: Vec::new(),
            loads: Vec::new(),
            pathways: Vec::new(),
            gaps: Vec::new(),
            elements_with_gaps: 0,
            conservative: Vec::new(),
            gravity: None,
            constants: Vec::new(),
            inputs: Vec::new(),
            units: Vec::new(),
            configuration: Vec::new(),
            user_configuration: 0,
            velocity: Vec::new(),
            dependent_coordinates: Vec::new(),
            dependent_speeds: Vec::new(),
            first_order: Vec::new(),
        }
    }

    /// The ground (the Newtonian frame, as a body).
    pub fn ground(&self) -> BodyId {
        BodyId(0, self.tag)
    }
    /// The Newtonian frame.
    pub fn newtonian(&self) -> &Frame {
        &self.newtonian
    }
    /// The origin, fixed in the ground (potential energy is measured from it).
    pub fn origin(&self) -> &Point {
        &self.origin
    }

    fn add_body(&mut self, name: &str, mass: Expr, kind: BodyKind) -> Result<BodyId, Error> {
        if name == self.bodies[0].name {
            return Err(Error::ReservedName { name: name.into(), owner: "the ground (the Newtonian frame)" });
        }
        if self.bodies.iter().any(|b| b.name == name) {
            return Err(Error::DefinedTwice { what: "body", name: name.into() });
        }
        self.bodies.push(BodyDef { name: name.into(), mass, kind, frame: None, mass_center: None });
        Ok(BodyId(self.bodies.len() - 1, self.tag))
    }
    /// Adds a rigid body of `mass` and central `inertia` (in its own frame); a joint attaches it.
    ///
    /// # Errors
    /// [`Error::DefinedTwice`] for a name already used.
    pub fn rigid_body(&mut self, name: &str, mass: impl Into<Expr>, inertia: Inertia) -> Result<BodyId, Error> {
        self.add_body(name, mass.into(), BodyKind::Rigid(inertia))
    }
    /// Adds a particle of `mass`; a joint attaches it (its frame then carries no inertia).
    ///
    /// # Errors
    /// [`Error::DefinedTwice`] for a name already used.
    pub fn particle(&mut self, name: &str, mass: impl Into<Expr>) -> Result<BodyId, Error> {
        self.add_body(name, mass.into(), BodyKind::Particle)
    }

    fn body_def(&self, b: BodyId) -> Result<&BodyDef, Error> {
        if b.1 != self.tag {
            return Err(Error::ForeignHandle { what: "body", index: b.0 });
        }
        self.bodies.get(b.0).ok_or(Error::UnknownIndex { what: "body", index: b.0, count: self.bodies.len() })
    }
    fn attached(&self, b: BodyId, needed_by: &str) -> Result<(&Frame, &Point), Error> {
        let d = self.body_def(b)?;
        match (&d.frame, &d.mass_center) {
            (Some(f), Some(p)) => Ok((f, p)),
            _ => Err(Error::NotAttached { body: d.name.clone(), needed_by: needed_by.into() }),
        }
    }
    fn record(&self, j: JointId) -> Result<&JointRecord, Error> {
        if j.1 != self.tag {
            return Err(Error::ForeignHandle { what: "joint", index: j.0 });
        }
        self.joints.get(j.0).ok_or(Error::UnknownIndex { what: "joint", index: j.0, count: self.joints.len() })
    }

    /// Adds a joint. Its child is attached to its parent; when the child is already attached the joint
    /// closes a loop instead (its constrained directions become configuration constraints).
    ///
    /// # Errors
    /// [`Error::DefinedTwice`] for a joint name used before; [`Error::UnknownIndex`] for a body of
    /// another system; [`Error::JointToItself`]; [`Error::NotAttached`] when the parent is not attached
    /// yet; [`Error::AttachedTwice`] for a loop-closing joint that constrains nothing;
    /// [`Error::ZeroVector`] for a zero axis; [`Error::LengthMismatch`], [`Error::NotACoordinate`] and
    /// [`Error::NotASpeed`] for wrong coordinates or speeds given.
    pub fn join(&mut self, joint: Joint) -> Result<JointId, Error> {
        if self.joints.iter().any(|r| r.joint.name == joint.name) {
            return Err(Error::DefinedTwice { what: "joint", name: joint.name.clone() });
        }
        let (child_name, child_attached) = {
            let c = self.body_def(joint.child)?;
            (c.name.clone(), c.frame.is_some())
        };
        if joint.parent == joint.child {
            return Err(Error::JointToItself { joint: joint.name.clone(), body: child_name });
        }
        let what = format!("joint `{}`", joint.name);
        let (pf, pcm) = {
            let (f, p) = self.attached(joint.parent, &what)?;
            (f.clone(), p.clone())
        };
        if child_attached {
            let (cf, ccm) = self.attached(joint.child, &what)?;
            let residuals = loop_residuals(&joint, &pf, &pcm, cf, ccm)?;
            if residuals.is_empty() {
                return Err(Error::AttachedTwice { body: child_name, joint: joint.name.clone() });
            }
            self.configuration.extend(residuals);
            self.joints.push(JointRecord { joint, motion: None });
        } else {
            let motion = joint_motion(&joint, &pf, &pcm, &child_name, &self.newtonian)?;
            let c = &mut self.bodies[joint.child.0];
            c.frame = Some(motion.body_frame.clone());
            c.mass_center = Some(motion.mass_center.clone());
            self.joints.push(JointRecord { joint, motion: Some(motion) });
        }
        Ok(JointId(self.joints.len() - 1, self.tag))
    }

    /// The frame of an attached body (the ground's is `N`).
    ///
    /// # Errors
    /// [`Error::NotAttached`], [`Error::UnknownIndex`].
    pub fn frame(&self, b: BodyId) -> Result<Frame, Error> {
        Ok(self.attached(b, "System::frame")?.0.clone())
    }
    /// The mass centre of an attached body (the ground's is the origin).
    ///
    /// # Errors
    /// As for [`System::frame`].
    pub fn mass_center(&self, b: BodyId) -> Result<Point, Error> {
        Ok(self.attached(b, "System::mass_center")?.1.clone())
    }
    /// A new point fixed in an attached body at `offset` from its mass centre (measure numbers in its
    /// frame).
    ///
    /// # Errors
    /// As for [`System::frame`].
    pub fn point(&self, b: BodyId, name: &str, offset: [Expr; 3]) -> Result<Point, Error> {
        let (f, p) = self.attached(b, name)?;
        Ok(p.locate(name, Vector::new(f, offset)))
    }
    /// The coordinates a joint added (none for a loop-closing joint or a weld).
    ///
    /// # Errors
    /// [`Error::UnknownIndex`].
    pub fn coordinates(&self, j: JointId) -> Result<&[Symbol], Error> {
        Ok(self.record(j)?.motion.as_ref().map_or(&[][..], |m| &m.coordinates))
    }
    /// The speeds a joint added.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`].
    pub fn speeds(&self, j: JointId) -> Result<&[Symbol], Error> {
        Ok(self.record(j)?.motion.as_ref().map_or(&[][..], |m| &m.speeds))
    }
    /// The joint frames a joint relates: the parent's and the child's.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`]; [`Error::NotAttached`] for a loop-closing joint (it made no frames).
    pub fn joint_frames(&self, j: JointId) -> Result<(Frame, Frame), Error> {
        let m = self.motion(j, "frames")?;
        Ok((m.parent_frame.clone(), m.child_joint_frame.clone()))
    }
    /// The joint points of a joint: the parent's and the child's (the same point for rotational joints).
    ///
    /// # Errors
    /// As for [`System::joint_frames`].
    pub fn joint_points(&self, j: JointId) -> Result<(Point, Point), Error> {
        let m = self.motion(j, "points")?;
        Ok((m.parent_point.clone(), m.child_joint_point.clone()))
    }
    /// Fails with [`Error::NotAttached`] naming the joint when `j` closes a loop (it made no `what`).
    pub(crate) fn joint_motion_of(&self, j: JointId, what: &str) -> Result<(), Error> {
        self.motion(j, what).map(|_| ())
    }
    /// What joint `j` made when it attached its child; a loop-closing joint made none of its `what`.
    fn motion(&self, j: JointId, what: &str) -> Result<&Motion, Error> {
        let r = self.record(j)?;
        r.motion.as_ref().ok_or_else(|| Error::NotAttached {
            body: self.bodies[r.joint.child.0].name.clone(),
            needed_by: format!("the {what} of loop-closing joint `{}`", r.joint.name),
        })
    }
    pub(crate) fn joint_axis(&self, j: JointId, i: usize) -> Result<DofAxis, Error> {
        let r = self.record(j)?;
        let coords = self.coordinates(j)?;
        let axes = r.motion.as_ref().map_or(&[][..], |m| &m.axes[..]);
        match axes.get(i) {
            Some(Some(a)) => Ok(a.clone()),
            Some(None) => Err(Error::InvalidElement {
                element: "joint load",
                why: "no single load is conjugate to this joint coordinate (a spherical joint's angle): apply a TorqueActuator between the joint's frames",
                value: coords[i].name().to_string(),
            }),
            None => Err(Error::UnknownIndex { what: "joint coordinate", index: i, count: coords.len() }),
        }
    }

    /// Adds a force element's loads (and its potential energy, when it has one).
    ///
    /// # Errors
    /// Whatever the element reports.
    pub fn add(&mut self, element: &dyn ForceElement) -> Result<&mut System, Error> {
        let applied = element.apply(self)?;
        for (name, path, tension) in applied.pathways {
            // Numbered by kind so that two springs can be told apart on a page.
            let same = self
                .pathways
                .iter()
                .filter(|(n, _, _)| n.rsplit_once(' ').map_or(n.as_str(), |(h, _)| h) == name)
                .count();
            self.pathways.push((format!("{name} {}", same + 1), path, tension));
        }
        let element_number = self.elements_with_gaps + 1;
        if !applied.gaps.is_empty() {
            self.elements_with_gaps += 1;
        }
        for (name, gap) in applied.gaps {
            self.gaps.push((format!("{element_number}: {name}"), gap));
        }
        match applied.potential {
            Some(v) => self.conservative.push((v, applied.loads)),
            None => self.loads.extend(applied.loads),
        }
        Ok(self)
    }
    /// The pathways of the force elements added so far, to be drawn: each element's name (`linear
    /// spring 1`, `musculotendon 1`), its pathway and its tension (positive pulling the ends together).
    pub fn pathways(&self) -> &[(String, Pathway, Expr)] {
        &self.pathways
    }
    /// The signed gaps of the contacts and joint limits added so far (positive apart, negative in
    /// penetration), named `<element number>: <what>` (`1: sphere 0`, `2: lower limit`): the event
    /// functions of their onsets and releases, to compile with [`crate::numeric::Outputs`].
    pub fn gaps(&self) -> &[(String, Expr)] {
        &self.gaps
    }
    /// Adds a load.
    pub fn load(&mut self, l: Load) -> &mut System {
        self.loads.push(l);
        self
    }
    /// Uniform gravity `g` (an acceleration vector).
    pub fn gravity(&mut self, g: Vector) -> &mut System {
        self.gravity = Some(g);
        self
    }
    /// Declares the order of the constants.
    pub fn constants(&mut self, c: &[Symbol]) -> &mut System {
        self.constants.extend_from_slice(c);
        self
    }
    /// Declares the order of the specified inputs.
    pub fn inputs(&mut self, r: &[Symbol]) -> &mut System {
        self.inputs.extend_from_slice(r);
        self
    }
    /// Declares units of coordinates, speeds, inputs or constants, as
    /// [`crate::dynamics::ModelBuilder::units`] does: labels for plots and tables.
    pub fn units(&mut self, units: &[(&Symbol, &str)]) -> &mut System {
        self.units.extend(units.iter().map(|(s, u)| ((*s).clone(), u.to_string())));
        self
    }
    /// Configuration constraints of the user's own, beside the loops'.
    pub fn configuration_constraints(&mut self, h: &[Expr]) -> &mut System {
        self.configuration.extend_from_slice(h);
        self.user_configuration += h.len();
        self
    }
    /// Velocity (nonholonomic) constraints, linear in the speeds (or the coordinates' rates).
    pub fn velocity_constraints(&mut self, c: &[Expr]) -> &mut System {
        self.velocity.extend_from_slice(c);
        self
    }
    /// A first-order state beside the mechanical ones, `a' = rate` (a muscle's activation:
    /// [`super::FirstOrderActivation::rate`]); see [`ModelBuilder::first_order_states`].
    pub fn first_order_state(&mut self, a: &Symbol, rate: Expr) -> &mut System {
        self.first_order.push((a.clone(), rate));
        self
    }
    /// Names the dependent coordinates (one per configuration constraint) instead of choosing them.
    pub fn dependent_coordinates(&mut self, q: &[Symbol]) -> &mut System {
        self.dependent_coordinates.extend_from_slice(q);
        self
    }
    /// Names the dependent speeds (one per configuration and velocity constraint) instead of choosing.
    pub fn dependent_speeds(&mut self, u: &[Symbol]) -> &mut System {
        self.dependent_speeds.extend_from_slice(u);
        self
    }

    /// Every joint with what it made (`None` for a loop-closing joint), its parent's and child's body
    /// names (`None` for the ground), and whether the child is a particle.
    pub(crate) fn joint_records(&self) -> impl Iterator<Item = (&Joint, Option<&Motion>, Option<&str>, &str, bool)> {
        self.joints.iter().map(|r| {
            let parent = (r.joint.parent.0 != 0).then(|| self.bodies[r.joint.parent.0].name.as_str());
            let child = &self.bodies[r.joint.child.0];
            (&r.joint, r.motion.as_ref(), parent, child.name.as_str(), matches!(child.kind, BodyKind::Particle))
        })
    }

    fn motions(&self) -> impl Iterator<Item = &Motion> {
        self.joints.iter().filter_map(|r| r.motion.as_ref())
    }

    fn model_builder(&self) -> Result<ModelBuilder, Error> {
        let mut coordinates = Vec::new();
        let mut defs = Vec::new();
        let (mut speeds, mut qdot) = (Vec::new(), Vec::new());
        let direct = self.motions().any(|m| m.kinematics.is_some());
        for m in self.motions() {
            coordinates.extend(m.coordinates.iter().cloned());
            defs.extend(m.speeds.iter().cloned().zip(m.speed_definitions.iter().cloned()));
            speeds.extend(m.speeds.iter().cloned());
            match &m.kinematics {
                Some(k) => qdot.extend(k.iter().cloned()),
                None if direct => {
                    // A joint with definitions, beside a free joint: its own q' solved from them.
                    let rates: Vec<Expr> = m.coordinates.iter().map(|s| s.dt_n(1)).collect();
                    let pairs: Vec<(Symbol, Expr)> =
                        m.speeds.iter().cloned().zip(m.speed_definitions.iter().cloned()).collect();
                    qdot.extend(crate::dynamics::solve_speed_definitions(&m.coordinates, &rates, &pairs)?.1);
                }
                None => {}
            }
        }
        let mut bodies = Vec::new();
        for (i, b) in self.bodies.iter().enumerate().skip(1) {
            let (f, p) =
                self.attached(BodyId(i, self.tag), "System::build (every body must be attached by a joint)")?;
            bodies.push(match &b.kind {
                BodyKind::Rigid(inertia) => Body::rigid(&b.name, f, p, b.mass.clone(), inertia.dyadic(f)),
                _ => Body::particle(&b.name, p, b.mass.clone()),
            });
        }
        let mut mb = ModelBuilder::new(&self.newtonian).origin(&self.origin).coordinates(&coordinates);
        mb = if direct { mb.kinematic_equations(&speeds, &qdot) } else { mb.speeds(&defs) };
        for m in self.motions() {
            if let Some(e) = &m.quaternion {
                mb = mb.unit_quaternion(e.clone());
            }
        }
        // Angles are radians whatever else the units are: a rotational coordinate whose speed is its
        // rate gets rad and rad/s unless the user declared them.
        // (A speed that is a declared coordinate's rate takes that unit per second.)
        let mut units: Vec<(Symbol, String)> = self.units.clone();
        for m in self.motions() {
            for (i, axis) in m.axes.iter().enumerate() {
                let Some(q) = m.coordinates.get(i) else { continue };
                let rotation = matches!(axis, Some(DofAxis::Rotation { .. }));
                let declared = units.iter().find(|(s, _)| s == q).map(|(_, u)| u.clone());
                let unit = match (declared, rotation) {
                    (Some(u), _) => u,
                    (None, true) => {
                        units.push((q.clone(), "rad".into()));
                        "rad".into()
                    }
                    (None, false) => continue,
                };
                let is_rate = m.speed_definitions.get(i).is_some_and(|d| *d == q.dt_n(1));
                if let (Some(u), true) = (m.speeds.get(i), is_rate)
                    && !units.iter().any(|(s, _)| s == u)
                {
                    units.push((u.clone(), crate::numeric::eval::layout::per_second(&unit, 1)));
                }
            }
        }
        let units: Vec<(&Symbol, &str)> = units.iter().map(|(s, u)| (s, u.as_str())).collect();
        let mut mb = mb.bodies(bodies).constants(&self.constants).inputs(&self.inputs).units(&units);
        for l in &self.loads {
            mb = mb.load(l.clone());
        }
        for (v, loads) in &self.conservative {
            mb = mb.conservative(v.clone(), loads.clone());
        }
        if let Some(g) = &self.gravity {
            mb = mb.gravity(g.clone());
        }
        Ok(mb.first_order_states(&self.first_order))
    }

    /// The model: coordinates and speeds in joint order, bodies in the order added.
    ///
    /// # Errors
    /// [`Error::NotAttached`] for a body no joint attached; [`Error::LoopUnsolvable`] when the loops'
    /// constraints are not independent; every error of [`ModelBuilder::build`].
    pub fn build(&self) -> Result<Model, Error> {
        let mb = self.model_builder()?;
        if self.configuration.is_empty() && self.velocity.is_empty() {
            return mb.build();
        }
        // The kinematic equations, for the constraints' coefficients of the speeds.
        let trial = self.model_builder()?.build()?;
        let q: Vec<Expr> = trial.coordinates().to_vec();
        let dep_q: Vec<Symbol> = if !self.dependent_coordinates.is_empty() || self.configuration.is_empty() {
            self.dependent_coordinates.clone()
        } else {
            let chosen = self.choose(&self.configuration, &q, &[])?;
            chosen.into_iter().map(|j| trial.coordinate_symbols()[j].clone()).collect()
        };
        let dep_u: Vec<Expr> = if !self.dependent_speeds.is_empty() {
            self.dependent_speeds.iter().map(Symbol::expr).collect()
        } else {
            let to_u: Vec<(Expr, Expr)> =
                trial.coordinate_rates().iter().cloned().zip(trial.kinematic_equations().iter().cloned()).collect();
            let mut rows: Vec<Expr> = self.configuration.iter().map(|h| h.dt().subs(&to_u)).collect();
            rows.extend(self.velocity.iter().map(|c| c.subs(&to_u)));
            // The speeds that go with the dependent coordinates first (a joint's u is its q' for pins).
            let preferred: Vec<usize> =
                dep_q.iter().filter_map(|s| trial.coordinate_symbols().iter().position(|c| c == s)).collect();
            let chosen = self.choose(&rows, trial.speeds(), &preferred)?;
            chosen.into_iter().map(|j| trial.speeds()[j].clone()).collect()
        };
        mb.configuration_constraints(&self.configuration)
            .dependent_coordinates(&dep_q)
            .velocity_constraints(&self.velocity)
            .dependent_speeds(&dep_u)
            .build()
    }

    /// As many of `vars` as there are `rows`, whose Jacobian block is regular at a generic point:
    /// `preferred` first, then the others from the last back.
    fn choose(&self, rows: &[Expr], vars: &[Expr], preferred: &[usize]) -> Result<Vec<usize>, Error> {
        let p = rows.len();
        let mut entries = Vec::with_capacity(p * vars.len());
        for h in rows {
            for v in vars {
                entries.push(h.diff(v)?);
            }
        }
        let ev = Evaluator::new(&entries);
        let values = ev.generic_point(0.0);
        let mut jac = vec![0.0; entries.len()];
        let loops = self.joints.iter().filter(|r| r.motion.is_none()).map(|r| r.joint.name.clone()).collect::<Vec<_>>();
        let joint = loops.join("`, `");
        // The user's own constraints, when any are among the rows, are named as theirs: they were
        // reported as a loop closed by "(the velocity constraints)".
        let user_rows =
            self.user_configuration + if rows.len() > self.configuration.len() { self.velocity.len() } else { 0 };
        let subject = || {
            let mut parts = Vec::new();
            if !loops.is_empty() {
                parts.push(format!("the loops closed by joint `{joint}`"));
            }
            if self.user_configuration > 0 {
                parts.push(format!("the {} configuration constraints given", self.user_configuration));
            }
            if rows.len() > self.configuration.len() && !self.velocity.is_empty() {
                parts.push(format!("the {} velocity constraints given", self.velocity.len()));
            }
            parts.join(" and ")
        };
        ev.eval_leaves(&values, &mut jac).map_err(|e| {
            if user_rows > 0 {
                Error::ConstraintsUnsolvable { subject: subject(), count: p, rank: None, why: e.to_string() }
            } else {
                Error::LoopUnsolvable { joint: joint.clone(), why: e.to_string() }
            }
        })?;
        let n = vars.len();
        let column = |j: usize| -> Vec<f64> { (0..p).map(|i| jac[i * n + j]).collect() };
        let mut order: Vec<usize> = preferred.to_vec();
        order.extend((0..n).rev().filter(|j| !preferred.contains(j)));
        let mut chosen: Vec<usize> = Vec::new();
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let scale = jac.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
        for j in order {
            if chosen.len() == p {
                break;
            }
            // Gram-Schmidt against the chosen columns: a new direction raises the rank.
            let mut c = column(j);
            for b in &basis {
                let d: f64 = c.iter().zip(b).map(|(x, y)| x * y).sum();
                c.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
            let norm = c.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-9 * scale {
                c.iter_mut().for_each(|x| *x /= norm);
                basis.push(c);
                chosen.push(j);
            }
        }
        if chosen.len() < p && user_rows > 0 {
            return Err(Error::ConstraintsUnsolvable {
                subject: subject(),
                count: p,
                rank: Some(chosen.len()),
                why: "some are redundant (implied by the others, or by the joints) or contradict them: remove the dependent ones".into(),
            });
        }
        if chosen.len() < p {
            return Err(Error::LoopUnsolvable {
                joint,
                why: format!(
                    "its {p} constraints have rank {} at a generic configuration: the mechanism is over-constrained (close the loop with a joint that constrains fewer directions, a spherical or universal one)",
                    chosen.len()
                ),
            });
        }
        chosen.sort_unstable();
        Ok(chosen)
    }
}
