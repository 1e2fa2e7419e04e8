//! A model built through one validating step: coordinates, speeds and their kinematic differential
//! equations, bodies, loads and gravity; then immutable, with every body's kinematics computed once.

use super::body::Body;
use super::constraints::{ConstraintSpec, Constraints, check_configuration_leaves};
use super::load::Load;
use crate::Error;
use crate::kinematics::{Frame, Point, Vector, partial_velocities};
use crate::symbolic::{Expr, Limits, Symbol, SymbolKind, solve_linear_detailed, subs_many};
use nalgebra::DMatrix;
use std::collections::HashSet;
use std::sync::{Arc, OnceLock};

/// Builds a [`Model`]; nothing is checked until [`ModelBuilder::build`].
///
/// ```
/// use symdyn::dynamics::{Body, Load, ModelBuilder};
/// use symdyn::kinematics::{Frame, Point};
/// use symdyn::symbolic::Symbol;
/// let (x, m, k) = (Symbol::coordinate("x"), Symbol::constant("m"), Symbol::constant("k"));
/// let n = Frame::newtonian("N");
/// let o = Point::fixed_in("O", &n);
/// let p = o.locate("P", n.x() * x.expr());
/// let model = ModelBuilder::new(&n)
///     .origin(&o)
///     .coordinates(&[x.clone()])
///     .body(Body::particle("P", &p, m.expr()))
///     .load(Load::force(&p, n.x() * (-k.expr() * x.expr())))
///     .build()
///     .unwrap();
/// let eom = symdyn::dynamics::kane(&model).unwrap();
/// assert_eq!(eom.mass_matrix()[(0, 0)].to_string(), "m");
/// assert_eq!(eom.forcing()[0].to_string(), "-k*x");
/// ```
#[must_use = "a builder does nothing until `build` is called"]
pub struct ModelBuilder {
    newtonian: Frame,
    origin: Option<Point>,
    coordinates: Vec<Symbol>,
    speeds: Option<Vec<(Symbol, Expr)>>,
    direct: Option<(Vec<Symbol>, Vec<Expr>)>,
    unit_quaternions: Vec<[Symbol; 4]>,
    first_order: Vec<(Symbol, Expr)>,
    bodies: Vec<Body>,
    loads: Vec<Load>,
    conservative: Vec<(Expr, Vec<Load>)>,
    gravity: Option<Vector>,
    constants: Vec<Symbol>,
    inputs: Vec<Symbol>,
    configuration: Vec<Expr>,
    dependent_coordinates: Vec<Symbol>,
    velocity_constraints: Vec<Expr>,
    dependent_speeds: Vec<Expr>,
    auxiliary: Vec<Symbol>,
    units: Vec<(Symbol, String)>,
}

/// What Kane's method (and Newton-Euler) derives of one body, in terms of the speeds: computed once, the
/// first time it is asked for.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    /// The body.
    pub body: Body,
    /// The mass center's velocity in N, in terms of the speeds (auxiliary speeds included).
    pub velocity: Vector,
    /// The mass center's acceleration in N, in terms of speeds and their derivatives.
    pub acceleration: Vector,
    /// The body's angular velocity in N (rigid bodies), in terms of the speeds.
    pub ang_vel: Option<Vector>,
    /// The angular acceleration in N (rigid bodies).
    pub ang_acc: Option<Vector>,
    /// Partial velocities of the mass center, one per speed then one per auxiliary speed.
    pub partial_velocities: Vec<Vector>,
    /// Partial angular velocities, one per speed then one per auxiliary speed (rigid bodies).
    pub partial_ang_vels: Vec<Vector>,
}

/// What the model knows of one applied load.
#[derive(Clone, Debug)]
pub struct LoadKinematics {
    /// The load.
    pub load: Load,
    /// Partial velocities of its point (forces) or partial angular velocities of its frame (torques),
    /// one per speed then one per auxiliary speed.
    pub partials: Vec<Vector>,
}

/// Everything Kane's method and Newton-Euler derive from a model in terms of its speeds.
#[derive(Clone, Debug)]
pub struct SpeedKinematics {
    /// One per body, in the model's order.
    pub bodies: Vec<BodyKinematics>,
    /// One per applied load, in the model's order.
    pub loads: Vec<LoadKinematics>,
}

/// An immutable, validated multibody model: what the user defined (coordinates, speed definitions,
/// bodies, loads, gravity, constraints). What a formulation derives from it is derived by that
/// formulation: the kinematics in the speeds ([`Model::kinematics`]) once, on first use, for Kane's
/// method and Newton-Euler; those in the coordinate rates by Lagrange's method itself.
#[derive(Clone, Debug)]
pub struct Model {
    newtonian: Frame,
    origin: Option<Point>,
    coordinates: Vec<Symbol>,
    q: Vec<Expr>,
    qdot: Vec<Expr>,
    speeds: Vec<Expr>,
    speed_definitions: Vec<Expr>,
    speed_derivatives: Vec<Expr>,
    kinematic: Vec<Expr>,
    speeds_are_rates: bool,
    unit_quaternions: Vec<[usize; 4]>,
    bodies: Vec<Body>,
    loads: Vec<Load>,
    /// The conservative elements: each one's potential energy and the range of `loads` that are its
    /// forces (the negative gradient of that energy).
    conservative: Vec<(Expr, std::ops::Range<usize>)>,
    gravity: Option<Vector>,
    declared_constants: Vec<Symbol>,
    /// Every constant the model mentions (declared ones first, then the others canonically).
    constants: Vec<Symbol>,
    inputs: Vec<Symbol>,
    /// Units declared for coordinates, speeds, inputs and constants (for plots and tables only).
    units: Vec<(Symbol, String)>,
    auxiliary: Vec<Expr>,
    constraints: ConstraintSpec,
    in_speeds: OnceLock<Arc<SpeedKinematics>>,
    constraints_in_speeds: OnceLock<Option<Constraints>>,
}

impl ModelBuilder {
    /// A model in the Newtonian frame `n`.
    pub fn new(n: &Frame) -> ModelBuilder {
        ModelBuilder {
            newtonian: n.clone(),
            origin: None,
            coordinates: Vec::new(),
            speeds: None,
            direct: None,
            unit_quaternions: Vec::new(),
            first_order: Vec::new(),
            bodies: Vec::new(),
            loads: Vec::new(),
            conservative: Vec::new(),
            gravity: None,
            constants: Vec::new(),
            inputs: Vec::new(),
            configuration: Vec::new(),
            dependent_coordinates: Vec::new(),
            velocity_constraints: Vec::new(),
            dependent_speeds: Vec::new(),
            auxiliary: Vec::new(),
            units: Vec::new(),
        }
    }
    /// A point fixed in N from which potential energy is measured.
    pub fn origin(mut self, o: &Point) -> ModelBuilder {
        self.origin = Some(o.clone());
        self
    }
    /// The generalized coordinates, in order.
    pub fn coordinates(mut self, q: &[Symbol]) -> ModelBuilder {
        self.coordinates.extend_from_slice(q);
        self
    }
    /// Generalized speeds defined by `u_r = definition_r`, each linear in the coordinate rates
    /// (`u = W(q, t) q' + g(q, t)`); the kinematic differential equations are solved for `q'`. Without
    /// this, the speeds are the coordinate rates themselves (`u = q'`).
    pub fn speeds(mut self, defs: &[(Symbol, Expr)]) -> ModelBuilder {
        self.speeds = Some(defs.to_vec());
        self
    }
    /// The kinematic differential equations given directly, `q'_r = qdot[r]`, each linear in the
    /// `speeds` (`q' = N(q, t) u + n(q, t)`): for speeds that are not as many as the coordinates (a
    /// unit quaternion's four rates from three angular velocity components). Instead of
    /// [`ModelBuilder::speeds`]; Lagrange's method then refuses the model (its speeds have no
    /// definitions in the rates).
    pub fn kinematic_equations(mut self, speeds: &[Symbol], qdot: &[Expr]) -> ModelBuilder {
        self.direct = Some((speeds.to_vec(), qdot.to_vec()));
        self
    }
    /// First-order states beside the mechanical ones (a muscle's activation): each `(a, a')` with its
    /// rate in constants, time, inputs, the coordinates, the speeds and these states. They follow the
    /// coordinates in the state (`x = [q; a; u]`) with `a'` among the kinematic equations, so the
    /// evaluators (which take any numbers of coordinates and speeds), their systems and linearizations
    /// integrate and linearize them; the model needs its speeds defined ([`ModelBuilder::speeds`] or
    /// [`ModelBuilder::kinematic_equations`]), and Lagrange's method refuses it.
    pub fn first_order_states(mut self, states: &[(Symbol, Expr)]) -> ModelBuilder {
        self.first_order.extend_from_slice(states);
        self
    }
    /// Declares four coordinates a unit quaternion (the kinematic equations keep its norm; simulation
    /// projects it back to one after every step).
    pub fn unit_quaternion(mut self, e: [Symbol; 4]) -> ModelBuilder {
        self.unit_quaternions.push(e);
        self
    }
    /// Adds a body.
    pub fn body(mut self, b: impl Into<Body>) -> ModelBuilder {
        self.bodies.push(b.into());
        self
    }
    /// Adds several bodies.
    pub fn bodies(mut self, bodies: impl IntoIterator<Item = Body>) -> ModelBuilder {
        self.bodies.extend(bodies);
        self
    }
    /// Adds an applied load.
    pub fn load(mut self, l: Load) -> ModelBuilder {
        self.loads.push(l);
        self
    }
    /// Adds a conservative force element: the loads it applies and the potential energy `V(q, t)` they
    /// derive from (a spring's `k (L - L0)^2 / 2`). Kane's method and Newton-Euler take the loads;
    /// Lagrange's method takes either `-dV/dq` or the loads ([`crate::dynamics::Gravity`]), and
    /// [`Model::total_energy`] includes `V`.
    pub fn conservative(mut self, potential: Expr, loads: Vec<Load>) -> ModelBuilder {
        self.conservative.push((potential, loads));
        self
    }
    /// Uniform gravity: the acceleration vector `g`, applied to every body as `m g` at its mass center.
    pub fn gravity(mut self, g: Vector) -> ModelBuilder {
        self.gravity = Some(g);
        self
    }
    /// Declares the order of the constants in the equations of motion (those not declared follow, in
    /// canonical order).
    pub fn constants(mut self, c: &[Symbol]) -> ModelBuilder {
        self.constants.extend_from_slice(c);
        self
    }
    /// Declares the order of the specified inputs.
    pub fn inputs(mut self, r: &[Symbol]) -> ModelBuilder {
        self.inputs.extend_from_slice(r);
        self
    }
    /// Declares the units of coordinates, speeds, inputs or constants (`"m"`, `"rad"`, `"N"`): they
    /// label plots and tables and play no part in the equations. A speed that is a coordinate's rate
    /// takes that coordinate's unit per second unless it is given its own.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let cp = symdyn::models::cart_pole();
    /// assert_eq!(cp.model.unit_of(&cp.x), Some("m"));
    /// assert_eq!(cp.model.unit_of(&cp.f_c), Some("N"));
    /// assert_eq!(cp.model.unit_of(&Symbol::constant("unrelated")), None);
    /// ```
    ///
    /// A unit may be declared once per symbol: the build refuses a second with
    /// [`Error::DefinedTwice`], and an empty or multi-line unit with [`Error::InvalidOption`].
    pub fn units(mut self, units: &[(&Symbol, &str)]) -> ModelBuilder {
        self.units.extend(units.iter().map(|(s, u)| ((*s).clone(), u.to_string())));
        self
    }

    /// Configuration (holonomic) constraints `h(q, t) = 0`, one expression each, in the coordinates,
    /// constants and time; [`ModelBuilder::dependent_coordinates`] names as many coordinates to solve
    /// them for. Their time derivatives become velocity constraints.
    pub fn configuration_constraints(mut self, h: &[Expr]) -> ModelBuilder {
        self.configuration.extend_from_slice(h);
        self
    }
    /// The coordinates the configuration constraints are solved for, one per constraint.
    pub fn dependent_coordinates(mut self, q: &[Symbol]) -> ModelBuilder {
        self.dependent_coordinates.extend_from_slice(q);
        self
    }
    /// Velocity (nonholonomic) constraints, each an expression linear in the speeds (or in the
    /// coordinate rates, which are replaced by the kinematic differential equations) that must vanish.
    pub fn velocity_constraints(mut self, c: &[Expr]) -> ModelBuilder {
        self.velocity_constraints.extend_from_slice(c);
        self
    }
    /// The dependent speeds (speed symbols' expressions, or `q'` when the speeds are the rates): one per
    /// velocity constraint plus one per configuration constraint; the others are independent.
    pub fn dependent_speeds(mut self, u: &[Expr]) -> ModelBuilder {
        self.dependent_speeds.extend_from_slice(u);
        self
    }
    /// Auxiliary speeds: speed symbols the user has added to the velocities of points where chosen
    /// non-contributing forces (contact, joint reactions) act, so that Kane's method brings those forces
    /// into evidence ([`crate::dynamics::Eom::auxiliary_equations`]). They are zero in the motion.
    pub fn auxiliary_speeds(mut self, u: &[Symbol]) -> ModelBuilder {
        self.auxiliary.extend_from_slice(u);
        self
    }

    /// Validates and builds the model. Nothing a formulation derives is computed here beyond what the
    /// checks need: every body's velocity and angular velocity must exist in N.
    ///
    /// # Errors
    /// [`Error::NotACoordinate`], [`Error::NotASpeed`], [`Error::DefinedTwice`] (coordinates, speeds, bodies),
    /// [`Error::SpeedCountMismatch`], [`Error::MissingKinematicEquation`], [`Error::NotLinear`],
    /// [`Error::KinematicEquationsSingular`], the kinematics errors of any body or load whose velocity
    /// or angular velocity in N cannot be found; for constraints [`Error::ConstraintCountMismatch`],
    /// [`Error::InvalidConstraint`] and [`Error::DependentBlockSingular`].
    pub fn build(mut self) -> Result<Model, Error> {
        let n = self.newtonian.clone();
        let mut conservative = Vec::with_capacity(self.conservative.len());
        for (v, loads) in std::mem::take(&mut self.conservative) {
            check_potential(&v, &self.coordinates)?;
            let start = self.loads.len();
            self.loads.extend(loads);
            conservative.push((v, start..self.loads.len()));
        }
        let mut seen = HashSet::new();
        for q in &self.coordinates {
            if q.kind() != SymbolKind::Coordinate {
                return Err(Error::NotACoordinate { name: q.name().into() });
            }
            if !seen.insert(q.id()) {
                return Err(Error::DefinedTwice { what: "coordinate", name: q.name().into() });
            }
        }
        check_declarations(&self.constants, &self.inputs)?;
        let mut with_unit = HashSet::new();
        for (sym, unit) in &self.units {
            if !with_unit.insert(sym.id()) {
                return Err(Error::DefinedTwice { what: "unit", name: sym.name().into() });
            }
            if unit.trim().is_empty() || unit.contains(['\n', '\r']) {
                return Err(Error::InvalidOption { what: format!("unit {unit:?} of {}", sym.name()) });
            }
        }
        let mut names = HashSet::new();
        for b in &self.bodies {
            if !names.insert(b.name().to_string()) {
                return Err(Error::DefinedTwice { what: "body", name: b.name().into() });
            }
        }
        let q: Vec<Expr> = self.coordinates.iter().map(Symbol::expr).collect();
        let qdot: Vec<Expr> = self.coordinates.iter().map(|s| s.dt_n(1)).collect();
        let (speeds, kinematic, definitions, rates) = match (&self.speeds, &self.direct) {
            (Some(_), Some(_)) => {
                return Err(Error::DefinedTwice {
                    what: "speeds",
                    name: "(definitions and kinematic equations both given)".into(),
                });
            }
            (None, None) => (qdot.clone(), qdot.clone(), qdot.clone(), true),
            (Some(defs), None) => {
                let (u, k) = solve_speed_definitions(&self.coordinates, &qdot, defs)?;
                (u, k, defs.iter().map(|(_, d)| d.clone()).collect(), false)
            }
            (None, Some((u, k))) => {
                let u = check_direct_kinematics(&self.coordinates, u, k)?;
                (u, k.clone(), Vec::new(), false)
            }
        };
        let (mut q, mut qdot) = (q, qdot);
        let (mut kinematic, mut definitions) = (kinematic, definitions);
        if !self.first_order.is_empty() {
            if rates {
                return Err(Error::InvalidFirstOrderState {
                    name: self.first_order[0].0.name().into(),
                    why: "the model's speeds must be defined (ModelBuilder::speeds), not the rates themselves",
                });
            }
            let states: Vec<Symbol> = self.first_order.iter().map(|(a, _)| a.clone()).collect();
            for (a, rate) in &self.first_order {
                if !a.kind().is_function_of_time()
                    || matches!(a.kind(), SymbolKind::Coordinate | SymbolKind::Input)
                    || speeds.contains(&a.expr())
                {
                    return Err(Error::InvalidFirstOrderState {
                        name: a.name().into(),
                        why: "a state is a function of time that is not a coordinate, speed or input",
                    });
                }
                if !seen.insert(a.id()) {
                    return Err(Error::DefinedTwice { what: "first-order state", name: a.name().into() });
                }
                for leaf in rate.free_symbols() {
                    let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
                    let ok = k == 0
                        && match s.kind() {
                            SymbolKind::Constant | SymbolKind::Time | SymbolKind::Input => true,
                            SymbolKind::Coordinate => self.coordinates.contains(s),
                            _ => speeds.contains(&leaf) || states.contains(s),
                        };
                    if !ok {
                        return Err(Error::InvalidFirstOrderState {
                            name: a.name().into(),
                            why: "its rate may hold constants, time, inputs, coordinates, speeds and first-order states",
                        });
                    }
                }
            }
            for (a, rate) in &self.first_order {
                self.coordinates.push(a.clone());
                q.push(a.expr());
                qdot.push(a.dt_n(1));
                kinematic.push(rate.clone());
            }
            // Lagrange's method would take the states for coordinates: it has no definitions to use.
            definitions = Vec::new();
        }
        let mut unit_quaternions = Vec::with_capacity(self.unit_quaternions.len());
        for group in &self.unit_quaternions {
            let mut idx = [0; 4];
            for (k, s) in group.iter().enumerate() {
                idx[k] = self
                    .coordinates
                    .iter()
                    .position(|c| c == s)
                    .ok_or_else(|| Error::NotACoordinate { name: s.name().into() })?;
            }
            unit_quaternions.push(idx);
        }
        for a in &self.auxiliary {
            if !a.kind().is_function_of_time() || matches!(a.kind(), SymbolKind::Coordinate | SymbolKind::Input) {
                return Err(Error::NotASpeed { name: a.name().into() });
            }
            if speeds.contains(&a.expr()) || !seen.insert(a.id()) {
                return Err(Error::DefinedTwice { what: "speed", name: a.name().into() });
            }
        }
        let speed_derivatives: Vec<Expr> = speeds.iter().map(Expr::dt).collect();
        // The checks need every body's and load's velocity in N (in the coordinate rates): found here,
        // used, and not kept (each formulation derives what it needs).
        let mut leaves_by_body = Vec::with_capacity(self.bodies.len());
        let mut links = LinkLeaves::default();
        for b in &self.bodies {
            let mut leaves = motion_leaves(b.mass_center(), &n, &mut links)?;
            if let Body::Rigid(r) = b {
                leaves.extend(links.frame(&r.frame, &n)?);
                leaves.extend(r.inertia.terms_leaves());
            }
            leaves.extend(b.mass().free_symbols());
            leaves_by_body.push(leaves);
        }
        let aux: Vec<Expr> = self.auxiliary.iter().map(Symbol::expr).collect();
        let mut allowed = aux.clone();
        allowed.extend(speeds.iter().filter(|u| !rates && u.as_symbol().is_some_and(|(_, k)| k == 0)).cloned());
        check_time_functions(&self.bodies, &leaves_by_body, &self.coordinates, &allowed)?;
        let mut load_leaves = Vec::new();
        for l in &self.loads {
            match l {
                Load::Force { point, force } => {
                    point.vel(&n)?;
                    load_leaves.extend(vector_leaves(force));
                }
                Load::Torque { frame, torque } => {
                    frame.ang_vel_in(&n)?;
                    load_leaves.extend(vector_leaves(torque));
                }
            }
        }
        let constraints = self.constraint_spec(&speeds, &kinematic, rates)?;
        let mut leaves: Vec<Expr> = leaves_by_body.into_iter().flatten().collect();
        leaves.extend(load_leaves);
        // Every constant the model mentions is one of its parameters, whether or not it survives into
        // the equations (a moment of inertia about an axis the body never turns about cancels out, and
        // binding the model's own parameter set then failed with UnknownParameter).
        let mut all_leaves = leaves.clone();
        all_leaves.extend(conservative.iter().flat_map(|(v, _)| v.free_symbols()));
        if let Some(g) = &self.gravity {
            all_leaves.extend(vector_leaves(g));
        }
        all_leaves.extend(self.configuration.iter().chain(&self.velocity_constraints).flat_map(Expr::free_symbols));
        let mut mentioned: Vec<Symbol> = self.constants.clone();
        for leaf in crate::symbolic::free_symbols_many(&all_leaves) {
            if let Some((s, 0)) = leaf.as_symbol()
                && s.kind() == SymbolKind::Constant
                && !mentioned.contains(s)
            {
                mentioned.push(s.clone());
            }
        }
        check_names(&self, leaves, &speeds)?;
        let model = Model {
            newtonian: n,
            origin: self.origin,
            coordinates: self.coordinates,
            q,
            qdot,
            speeds,
            speed_definitions: definitions,
            speed_derivatives,
            kinematic,
            speeds_are_rates: rates,
            unit_quaternions,
            bodies: self.bodies,
            loads: self.loads,
            conservative,
            gravity: self.gravity,
            declared_constants: self.constants,
            constants: mentioned,
            inputs: self.inputs,
            units: self.units,
            auxiliary: aux,
            constraints,
            in_speeds: OnceLock::new(),
            constraints_in_speeds: OnceLock::new(),
        };
        // The split of the speeds is checked now, where the user made it.
        if !model.constraints.is_empty() {
            model.constraints_in_speeds()?;
        }
        Ok(model)
    }

    /// The constraints as declared, checked, with the velocity constraints in the speeds.
    fn constraint_spec(&self, speeds: &[Expr], kinematic: &[Expr], rates: bool) -> Result<ConstraintSpec, Error> {
        if self.configuration.is_empty()
            && self.velocity_constraints.is_empty()
            && self.dependent_coordinates.is_empty()
            && self.dependent_speeds.is_empty()
        {
            return Ok(ConstraintSpec::default());
        }
        if self.configuration.len() != self.dependent_coordinates.len() {
            return Err(Error::ConstraintCountMismatch {
                what: "configuration",
                what2: "coordinates",
                constraints: self.configuration.len(),
                dependent: self.dependent_coordinates.len(),
            });
        }
        let total = self.configuration.len() + self.velocity_constraints.len();
        if total != self.dependent_speeds.len() {
            return Err(Error::ConstraintCountMismatch {
                what: "velocity (configuration constraints included)",
                what2: "speeds",
                constraints: total,
                dependent: self.dependent_speeds.len(),
            });
        }
        check_configuration_leaves(&self.configuration, &self.coordinates)?;
        let mut dep_q = Vec::new();
        for s in &self.dependent_coordinates {
            let i = self
                .coordinates
                .iter()
                .position(|c| c == s)
                .ok_or_else(|| Error::NotACoordinate { name: s.name().into() })?;
            if dep_q.contains(&i) {
                return Err(Error::DefinedTwice { what: "dependent coordinate", name: s.name().into() });
            }
            dep_q.push(i);
        }
        // The configuration constraints must determine the dependent coordinates: their Jacobian in
        // them regular at a generic configuration (a constraint without its dependent coordinate
        // built, then failed at every state in the projection's Newton step).
        let p = self.configuration.len();
        if p > 0 {
            let mut block = Vec::with_capacity(p * p);
            for h in &self.configuration {
                for &j in &dep_q {
                    block.push(h.diff(&self.coordinates[j].expr())?);
                }
            }
            if !super::constraints::generic_rank_full(&block, p) {
                let names = dep_q.iter().map(|&j| self.coordinates[j].name().to_string()).collect::<Vec<_>>();
                return Err(Error::DependentBlockSingular { what: "coordinates", names: names.join(", ") });
            }
        }
        let mut dep_u = Vec::new();
        for u in &self.dependent_speeds {
            let i = speeds.iter().position(|c| c == u).ok_or_else(|| Error::NotASpeed { name: u.to_string() })?;
            if dep_u.contains(&i) {
                return Err(Error::DefinedTwice { what: "dependent speed", name: u.to_string() });
            }
            dep_u.push(i);
        }
        let to_u: Vec<(Expr, Expr)> = if rates {
            Vec::new()
        } else {
            self.coordinates.iter().map(|c| c.dt_n(1)).zip(kinematic.iter().cloned()).collect()
        };
        let mut velocity = Vec::with_capacity(self.velocity_constraints.len());
        for (i, c) in self.velocity_constraints.iter().enumerate() {
            let c = if to_u.is_empty() { c.clone() } else { c.subs(&to_u) };
            for leaf in c.free_symbols() {
                let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
                let ok = match s.kind() {
                    SymbolKind::Constant | SymbolKind::Time => k == 0,
                    SymbolKind::Coordinate => self.coordinates.contains(s) && (k == 0 || (rates && k == 1)),
                    _ => k == 0 && speeds.contains(&leaf),
                };
                if !ok {
                    return Err(Error::InvalidConstraint {
                        what: "velocity",
                        index: i,
                        leaf: leaf.to_string(),
                        why: "constants, time, coordinates and speeds (linearly)",
                    });
                }
            }
            velocity.push(c);
        }
        Ok(ConstraintSpec {
            configuration: self.configuration.clone(),
            dependent_coordinates: dep_q,
            velocity,
            dependent_speeds: dep_u,
        })
    }
}

/// The leaves a point's velocity in `n` is made of, without forming it: the offsets along its chain of
/// parent points and their rates, the links of the frames they are written in, down to a point fixed in
/// `n` or with a velocity set there (whose leaves are taken). Forming every body's velocity in the
/// Newtonian frame here cost a quarter of deriving a ten-link chain over its tree.
///
/// # Errors
/// [`Error::VelocityUnknown`] naming the point where no velocity is known; [`Error::FramesNotConnected`]
/// for a frame met with no path to `n`.
fn motion_leaves(p: &Point, n: &Frame, links: &mut LinkLeaves) -> Result<Vec<Expr>, Error> {
    let mut exprs = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let mut cur = p.clone();
    loop {
        if let Some(v) = cur.explicit_vel(n) {
            exprs.extend(v.terms().iter().flat_map(|(_, c)| c.iter().cloned()));
            break;
        }
        if cur.is_fixed_in(n) {
            break;
        }
        let Some((parent, offset)) = cur.parent() else {
            return Err(Error::VelocityUnknown { point: p.name().into(), frame: n.name().into() });
        };
        for (f, c) in offset.terms() {
            exprs.extend(c.iter().cloned());
            exprs.extend(crate::symbolic::dt_many(c));
            if !frames.contains(f) {
                frames.push(f.clone());
            }
        }
        cur = parent.clone();
    }
    let mut leaves = crate::symbolic::free_symbols_many(&exprs);
    for f in &frames {
        leaves.extend(links.frame(f, n)?);
    }
    Ok(leaves)
}

/// The leaves of each frame's own link, found once per frame.
#[derive(Default)]
struct LinkLeaves(std::collections::HashMap<u64, Vec<Expr>>);

impl LinkLeaves {
    /// The leaves of a frame's orientation and angular velocity in `n`: its links' up to `n`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] for a frame with no path to `n`.
    fn frame(&mut self, f: &Frame, n: &Frame) -> Result<Vec<Expr>, Error> {
        let lineage = f.lineage();
        let Some(top) = lineage.iter().position(|g| g == n) else {
            // Joined to `n` through a common ancestor above it (or not at all: the error).
            return Ok(vector_leaves(&f.ang_vel_in(n)?));
        };
        let mut out = Vec::new();
        for g in &lineage[..top] {
            let own = self.0.entry(g.id()).or_insert_with(|| crate::symbolic::free_symbols_many(&g.link_expressions()));
            out.extend(own.iter().cloned());
        }
        Ok(out)
    }
}

fn vector_leaves(v: &Vector) -> Vec<Expr> {
    let all: Vec<Expr> = v.terms().iter().flat_map(|(_, c)| c.iter().cloned()).collect();
    crate::symbolic::free_symbols_many(&all)
}

/// Every function of time a body's motion or mass depends on must be a declared coordinate (or a speed
/// or auxiliary speed, for velocities given directly): anything else would derive, then fail at evaluation with a message that points
/// elsewhere.
fn check_time_functions(bodies: &[Body], leaves: &[Vec<Expr>], coords: &[Symbol], aux: &[Expr]) -> Result<(), Error> {
    for (b, leaves) in bodies.iter().zip(leaves) {
        for leaf in leaves {
            let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
            if s.kind().is_function_of_time() && !coords.contains(s) && !(k == 0 && aux.contains(leaf)) {
                return Err(Error::UndeclaredTimeFunction { name: leaf.to_string(), body: b.name().into() });
            }
        }
    }
    Ok(())
}

/// A vector written with the speeds (a frame whose angular velocity was given as `u1 b_x + ...`)
/// rewritten in the coordinate rates, through [`Model::speeds_to_rates`].
pub(crate) fn in_rates(v: &Vector, to_rates: &[(Expr, Expr)]) -> Vector {
    if to_rates.is_empty() { v.clone() } else { v.subs(to_rates) }
}

/// A potential energy is a function of the configuration: constants, time and the model's coordinates.
fn check_potential(v: &Expr, coords: &[Symbol]) -> Result<(), Error> {
    for leaf in v.free_symbols() {
        let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
        let ok = k == 0
            && match s.kind() {
                SymbolKind::Constant | SymbolKind::Time => true,
                SymbolKind::Coordinate => coords.contains(s),
                _ => false,
            };
        if !ok {
            return Err(Error::InvalidPotential { leaf: leaf.to_string() });
        }
    }
    Ok(())
}

/// A symbol's name must print as one unambiguous token: not empty, no control characters (a newline
/// would split a CSV header and the printed equations), and no trailing `'`, which is how time
/// derivatives print (a coordinate `x'` beside `x` made the state names `x, x', x', x''`).
fn check_name(name: &str) -> Result<(), Error> {
    let why = if name.is_empty() {
        "it is empty"
    } else if name.chars().any(char::is_control) {
        "it holds a control character (a newline, a tab)"
    } else if name.ends_with('\'') {
        "a trailing `'` marks a time derivative"
    } else if name.chars().any(char::is_whitespace) {
        "it holds white space"
    } else {
        return Ok(());
    };
    Err(Error::InvalidName { name: name.escape_debug().to_string(), why })
}

/// Declared constants are constants and inputs are inputs, each declared once: a constant declared
/// twice could not be bound (by symbol it had no value, by name it named two slots), and an input
/// declared twice or a coordinate declared as an input was dropped without a word.
fn check_declarations(constants: &[Symbol], inputs: &[Symbol]) -> Result<(), Error> {
    let mut seen = HashSet::new();
    for c in constants {
        if c.kind() != SymbolKind::Constant {
            return Err(Error::WrongKind {
                name: c.name().into(),
                role: "a constant",
                kind: format!("{:?}", c.kind()).to_lowercase(),
                maker: "constant",
            });
        }
        if !seen.insert(c.id()) {
            return Err(Error::DefinedTwice { what: "constant", name: c.name().into() });
        }
    }
    for r in inputs {
        if !matches!(r.kind(), SymbolKind::Input | SymbolKind::Dynamic) {
            return Err(Error::WrongKind {
                name: r.name().into(),
                role: "an input",
                kind: format!("{:?}", r.kind()).to_lowercase(),
                maker: "input",
            });
        }
        if !seen.insert(r.id()) {
            return Err(Error::DefinedTwice { what: "input", name: r.name().into() });
        }
    }
    Ok(())
}

/// Two different symbols that print alike would be indistinguishable in printed equations and in
/// binding by name: refused at build.
fn check_names(m: &ModelBuilder, mut leaves: Vec<Expr>, speeds: &[Expr]) -> Result<(), Error> {
    leaves.extend(m.coordinates.iter().map(Symbol::expr));
    leaves.extend(m.constants.iter().map(Symbol::expr));
    leaves.extend(m.inputs.iter().map(Symbol::expr));
    leaves.extend(speeds.iter().cloned());
    leaves.extend(m.configuration.iter().flat_map(Expr::free_symbols));
    leaves.extend(m.velocity_constraints.iter().flat_map(Expr::free_symbols));
    if let Some(g) = &m.gravity {
        leaves.extend(vector_leaves(g));
    }
    let mut by_name: std::collections::HashMap<String, u64> = std::collections::HashMap::new();
    for leaf in leaves {
        let (s, _) = leaf.as_symbol().expect("free symbols are leaves");
        check_name(s.name())?;
        if let Some(id) = by_name.insert(s.name().to_string(), s.id())
            && id != s.id()
        {
            return Err(Error::AmbiguousName { name: s.name().to_string() });
        }
    }
    Ok(())
}

/// Kinematic equations given directly: one per coordinate, each in constants, time, coordinates and
/// the speeds, linear in the speeds; returns the speeds as expressions.
fn check_direct_kinematics(coords: &[Symbol], speeds: &[Symbol], qdot: &[Expr]) -> Result<Vec<Expr>, Error> {
    if qdot.len() != coords.len() {
        return Err(Error::LengthMismatch { what: "kinematic equations", expected: coords.len(), got: qdot.len() });
    }
    let mut seen = HashSet::new();
    for u in speeds {
        if !u.kind().is_function_of_time() || matches!(u.kind(), SymbolKind::Coordinate | SymbolKind::Input) {
            return Err(Error::NotASpeed { name: u.name().into() });
        }
        if !seen.insert(u.id()) {
            return Err(Error::DefinedTwice { what: "speed", name: u.name().into() });
        }
    }
    let u: Vec<Expr> = speeds.iter().map(Symbol::expr).collect();
    for (r, e) in qdot.iter().enumerate() {
        for leaf in e.free_symbols() {
            let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
            let ok = k == 0
                && match s.kind() {
                    SymbolKind::Constant | SymbolKind::Time => true,
                    SymbolKind::Coordinate => coords.contains(s),
                    _ => u.contains(&leaf),
                };
            if !ok {
                return Err(Error::InvalidSpeedDefinition { speed: coords[r].name().into(), leaf: leaf.to_string() });
            }
        }
        for v in &u {
            let d = e.diff(v)?;
            if u.iter().any(|w| d.contains(w)) {
                return Err(Error::NotLinear { var: v.to_string() });
            }
        }
    }
    Ok(u)
}

/// Solves `u_r = W(q) q' + g(q)` for `q'`; returns the speed leaves and `q'` in terms of them.
pub(crate) fn solve_speed_definitions(
    coords: &[Symbol],
    qdot: &[Expr],
    defs: &[(Symbol, Expr)],
) -> Result<(Vec<Expr>, Vec<Expr>), Error> {
    if defs.len() != coords.len() {
        return Err(Error::SpeedCountMismatch { speeds: defs.len(), coordinates: coords.len() });
    }
    let mut seen = HashSet::new();
    for (u, def) in defs {
        if !u.kind().is_function_of_time() || matches!(u.kind(), SymbolKind::Coordinate | SymbolKind::Input) {
            return Err(Error::NotASpeed { name: u.name().into() });
        }
        // A speed is linear in the coordinate rates, with coefficients in the coordinates, constants and
        // time: a q'', another function of time, or an input in its definition is refused by name.
        for leaf in def.free_symbols() {
            let (s, k) = leaf.as_symbol().expect("free symbols are leaves");
            let ok = match s.kind() {
                SymbolKind::Constant | SymbolKind::Time => k == 0,
                SymbolKind::Coordinate => k <= 1 && coords.contains(s),
                _ => false,
            };
            if !ok {
                return Err(Error::InvalidSpeedDefinition { speed: u.name().into(), leaf: leaf.to_string() });
            }
        }
        if !seen.insert(u.id()) {
            return Err(Error::DefinedTwice { what: "speed", name: u.name().into() });
        }
    }
    let n = coords.len();
    let exprs: Vec<Expr> = defs.iter().map(|(_, e)| e.clone()).collect();
    // W (u = W q' + g) is as sparse as the joints are independent: each definition is differentiated
    // only by the rates it holds, checked for linearity against its own leaves, and the system solved
    // block by block over W's connected rows and columns. Differentiating every definition by every
    // rate, testing every entry against every rate and eliminating the dense n x n matrix made
    // building n independent pendulums cubic (n = 2,000: 44 s).
    let rate_of: std::collections::HashMap<u64, usize> = qdot.iter().enumerate().map(|(j, v)| (v.id(), j)).collect();
    let mut entries: Vec<Vec<(usize, Expr)>> = vec![Vec::new(); n];
    let mut in_column = vec![false; n];
    for (i, def) in exprs.iter().enumerate() {
        let mut held: Vec<usize> = def.free_symbols().iter().filter_map(|l| rate_of.get(&l.id()).copied()).collect();
        held.sort_unstable();
        for j in held {
            let c = def.diff(&qdot[j])?;
            if c.is_zero() {
                continue;
            }
            if c.free_symbols().iter().any(|l| rate_of.contains_key(&l.id())) {
                return Err(Error::NotLinear { var: qdot[j].to_string() });
            }
            in_column[j] = true;
            entries[i].push((j, c));
        }
    }
    if let Some(j) = in_column.iter().position(|&c| !c) {
        return Err(Error::MissingKinematicEquation { coordinate: coords[j].name().into() });
    }
    let zero: Vec<(Expr, Expr)> = qdot.iter().map(|v| (v.clone(), Expr::zero())).collect();
    let g = subs_many(&exprs, &zero);
    let speeds: Vec<Expr> = defs.iter().map(|(u, _)| u.expr()).collect();
    let rhs: Vec<Expr> = speeds.iter().zip(&g).map(|(u, gi)| u - gi).collect();
    // Blocks: rows joined through the columns they share (union-find over rows; a column joins its rows).
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut first_row_of_col: Vec<Option<usize>> = vec![None; n];
    for (i, row) in entries.iter().enumerate() {
        for (j, _) in row {
            match first_row_of_col[*j] {
                None => first_row_of_col[*j] = Some(i),
                Some(r) => {
                    let (a, b) = (root(&mut parent, r), root(&mut parent, i));
                    parent[a] = b;
                }
            }
        }
    }
    let mut blocks: std::collections::BTreeMap<usize, (Vec<usize>, Vec<usize>)> = std::collections::BTreeMap::new();
    for i in 0..n {
        let r = root(&mut parent, i);
        blocks.entry(r).or_default().0.push(i);
    }
    for j in 0..n {
        let r = root(&mut parent, first_row_of_col[j].expect("every column holds an entry"));
        blocks.entry(r).or_default().1.push(j);
    }
    // A block with more rates than definitions makes W singular (and then another has fewer).
    if let Some((_, cols)) = blocks.values().find(|(rows, cols)| cols.len() > rows.len()) {
        return Err(Error::KinematicEquationsSingular { coordinate: coords[cols[0]].name().into() });
    }
    let mut sol = vec![Expr::zero(); n];
    for (rows, cols) in blocks.values() {
        let m = rows.len();
        let mut w = DMatrix::from_element(m, m, Expr::zero());
        for (bi, &i) in rows.iter().enumerate() {
            for (j, c) in &entries[i] {
                let bj = cols.iter().position(|x| x == j).expect("the block holds its columns");
                w[(bi, bj)] = c.clone();
            }
        }
        let b: Vec<Expr> = rows.iter().map(|&i| rhs[i].clone()).collect();
        let x = solve_linear_detailed(&w, &b).map_err(|(e, col)| match e {
            Error::Singular { .. } => {
                Error::KinematicEquationsSingular { coordinate: coords[cols[col.unwrap_or(0)]].name().into() }
            }
            other => other,
        })?;
        for (bj, &j) in cols.iter().enumerate() {
            sol[j] = x[bj].simplify()?;
        }
    }
    Ok((speeds, sol))
}

impl Model {
    /// The Newtonian frame.
    pub fn newtonian(&self) -> &Frame {
        &self.newtonian
    }
    /// The origin for potential energy, if given.
    pub fn origin(&self) -> Option<&Point> {
        self.origin.as_ref()
    }
    /// The coordinate symbols, in order.
    pub fn coordinate_symbols(&self) -> &[Symbol] {
        &self.coordinates
    }
    /// The coordinates as expressions.
    pub fn coordinates(&self) -> &[Expr] {
        &self.q
    }
    /// The coordinate rates `q'`.
    pub fn coordinate_rates(&self) -> &[Expr] {
        &self.qdot
    }
    /// The generalized speeds (the rates `q'` themselves when no speeds were defined).
    pub fn speeds(&self) -> &[Expr] {
        &self.speeds
    }
    /// The speeds' definitions in the coordinate rates (`u_r = W q' + g`; `q'` itself when `u = q'`;
    /// empty when the kinematic equations were given directly).
    pub fn speed_definitions(&self) -> &[Expr] {
        &self.speed_definitions
    }
    /// The time derivatives of the speeds.
    pub fn speed_derivatives(&self) -> &[Expr] {
        &self.speed_derivatives
    }
    /// The kinematic differential equations: `q'_r = kinematic_equations()[r]`, in terms of the speeds.
    pub fn kinematic_equations(&self) -> &[Expr] {
        &self.kinematic
    }
    /// The groups of four coordinates (indices) declared unit quaternions.
    pub fn unit_quaternions(&self) -> &[[usize; 4]] {
        &self.unit_quaternions
    }
    /// True when the speeds are the coordinate rates (`u = q'`).
    pub fn speeds_are_rates(&self) -> bool {
        self.speeds_are_rates
    }
    /// The auxiliary speeds, zero in the motion.
    pub fn auxiliary_speeds(&self) -> &[Expr] {
        &self.auxiliary
    }
    /// The bodies, as defined.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// The applied loads, as defined, then those of the conservative elements.
    pub fn loads(&self) -> &[Load] {
        &self.loads
    }
    /// The loads of the conservative elements ([`ModelBuilder::conservative`]): the indices into
    /// [`Model::loads`] that are theirs.
    pub fn is_conservative_load(&self, index: usize) -> bool {
        self.conservative.iter().any(|(_, r)| r.contains(&index))
    }
    /// The conservative elements' potential energies, one per element, in the order they were added.
    pub fn element_potentials(&self) -> Vec<Expr> {
        self.conservative.iter().map(|(v, _)| v.clone()).collect()
    }
    /// Uniform gravity, if any.
    pub fn gravity(&self) -> Option<&Vector> {
        self.gravity.as_ref()
    }
    /// The declared order of constants.
    pub fn declared_constants(&self) -> &[Symbol] {
        &self.declared_constants
    }
    /// Every constant the model mentions, declared ones first: each is a parameter of its equations
    /// (bindable by name) even where it cancels out of them.
    pub fn constants(&self) -> &[Symbol] {
        &self.constants
    }
    /// The declared order of inputs.
    pub fn declared_inputs(&self) -> &[Symbol] {
        &self.inputs
    }
    /// The unit declared for `s` by [`ModelBuilder::units`], if any.
    pub fn unit_of(&self, s: &Symbol) -> Option<&str> {
        self.units.iter().find(|(t, _)| t == s).map(|(_, u)| u.as_str())
    }
    /// Every declared unit, in declaration order.
    pub fn units(&self) -> &[(Symbol, String)] {
        &self.units
    }
    /// The body named `name`.
    pub fn body(&self, name: &str) -> Option<&Body> {
        self.bodies.iter().find(|b| b.name() == name)
    }
    /// True when the model has configuration or velocity constraints.
    pub fn is_constrained(&self) -> bool {
        !self.constraints.is_empty()
    }

    /// The kinematics of every body and load in terms of the speeds (velocities, accelerations, partial
    /// velocities with respect to the speeds then the auxiliary speeds): derived on first use, then kept.
    ///
    /// # Errors
    /// Kinematics errors; a simplification that hits its limit.
    pub fn kinematics(&self) -> Result<&SpeedKinematics, Error> {
        if let Some(k) = self.in_speeds.get() {
            return Ok(k);
        }
        let k = Arc::new(self.derive_in_speeds()?);
        Ok(self.in_speeds.get_or_init(|| k))
    }

    /// The rewriting of velocities written with `q'` into the speeds (nothing to do where the speeds are
    /// the rates).
    pub(crate) fn in_speeds(&self) -> InSpeeds {
        let to_u: Vec<(Expr, Expr)> = if self.speeds_are_rates {
            Vec::new()
        } else {
            self.qdot.iter().cloned().zip(self.kinematic.iter().cloned()).collect()
        };
        // Where every q' is one speed (joints' `u = q'`), the substitution renames leaves and brings in
        // no quotient to cancel: the trigonometric normal form is all that simplification would do.
        let renames = to_u.iter().all(|(_, k)| k.as_symbol().is_some_and(|(_, order)| order == 0));
        let by_rate = to_u.iter().enumerate().map(|(i, (q, _))| (q.id(), i)).collect();
        InSpeeds { to_u, by_rate, renames }
    }

    fn derive_in_speeds(&self) -> Result<SpeedKinematics, Error> {
        let n = &self.newtonian;
        let mut all_speeds = self.speeds.clone();
        all_speeds.extend(self.auxiliary.iter().cloned());
        let rule = self.in_speeds();
        let in_u = |v: &Vector| rule.apply(v);
        let mut bodies = Vec::with_capacity(self.bodies.len());
        for b in &self.bodies {
            let what = || format!("the motion of body `{}`", b.name());
            let velocity = in_u(&b.mass_center().vel(n)?).map_err(|e| e.deriving(what))?;
            let acceleration = in_u(&velocity.dt(n)?).map_err(|e| e.deriving(what))?;
            let pv = partial_velocities(&velocity, &all_speeds, n)?;
            let (ang_vel, ang_acc, partial_ang_vels) = match b {
                Body::Rigid(r) => {
                    let w = in_u(&r.frame.ang_vel_in(n)?)?;
                    let alpha = in_u(&w.dt(n)?)?;
                    let pw = partial_velocities(&w, &all_speeds, n)?;
                    (Some(w), Some(alpha), pw)
                }
                Body::Particle(_) => (None, None, Vec::new()),
            };
            bodies.push(BodyKinematics {
                body: b.clone(),
                velocity,
                acceleration,
                ang_vel,
                ang_acc,
                partial_velocities: pv,
                partial_ang_vels,
            });
        }
        Ok(SpeedKinematics { bodies, loads: self.load_kinematics(&rule, &all_speeds)? })
    }

    /// Each load with the partial velocities (or partial angular velocities) of where it acts, in
    /// `speeds`, its velocity rewritten by `rule`.
    pub(crate) fn load_kinematics(&self, rule: &InSpeeds, speeds: &[Expr]) -> Result<Vec<LoadKinematics>, Error> {
        let n = &self.newtonian;
        let mut loads = Vec::with_capacity(self.loads.len());
        for l in &self.loads {
            let v = match l {
                Load::Force { point, .. } => point.vel(n)?,
                Load::Torque { frame, .. } => frame.ang_vel_in(n)?,
            };
            let partials = partial_velocities(&rule.apply(&v)?, speeds, n)?;
            loads.push(LoadKinematics { load: l.clone(), partials });
        }
        Ok(loads)
    }

    /// The constraints in the model's speeds (for Kane's method), or `None` for an unconstrained model;
    /// derived once (when the model is built, to check the split), then kept.
    ///
    /// # Errors
    /// [`Error::NotLinear`] for a velocity constraint not linear in the speeds;
    /// [`Error::DependentBlockSingular`] for a split of the speeds that cannot be solved.
    pub fn constraints_in_speeds(&self) -> Result<Option<Constraints>, Error> {
        if let Some(c) = self.constraints_in_speeds.get() {
            return Ok(c.clone());
        }
        let c = self.derive_constraints_in_speeds()?;
        Ok(self.constraints_in_speeds.get_or_init(|| c).clone())
    }

    fn derive_constraints_in_speeds(&self) -> Result<Option<Constraints>, Error> {
        if self.constraints.is_empty() {
            return Ok(None);
        }
        let to_u: Vec<(Expr, Expr)> = if self.speeds_are_rates {
            Vec::new()
        } else {
            self.qdot.iter().cloned().zip(self.kinematic.iter().cloned()).collect()
        };
        let names: Vec<String> = self.speeds.iter().map(Expr::to_string).collect();
        let c = &self.constraints;
        Constraints::derive(
            &c.configuration,
            c.dependent_coordinates.clone(),
            &c.velocity,
            &self.speeds,
            &to_u,
            c.dependent_speeds.clone(),
            false,
            &names,
        )
        .map(Some)
    }

    /// The constraints in the coordinate rates (for Lagrange's method). The dependent rates are chosen:
    /// for each dependent speed that is a multiple of one rate, that rate; then the dependent
    /// coordinates' rates; then others, the first the constraints determine at a generic configuration.
    ///
    /// # Errors
    /// As for [`Model::constraints_in_speeds`]; [`Error::DependentBlockSingular`] when the constraints
    /// are not independent.
    pub fn constraints_in_rates(&self) -> Result<Option<Constraints>, Error> {
        if self.constraints.is_empty() {
            return Ok(None);
        }
        let c = &self.constraints;
        let to_defs = self.speeds_to_rates();
        let velocity = if to_defs.is_empty() { c.velocity.clone() } else { subs_many(&c.velocity, &to_defs) };
        // Preferred dependent rates: the rate each dependent speed is a multiple of (when it is one),
        // then the dependent coordinates' rates; the first that the constraints determine are chosen.
        let mut preference = Vec::new();
        for &d in &c.dependent_speeds {
            let rates: Vec<usize> =
                (0..self.qdot.len()).filter(|&j| self.speed_definitions[d].contains(&self.qdot[j])).collect();
            if let [j] = rates.as_slice()
                && !preference.contains(j)
            {
                preference.push(*j);
            }
        }
        for &q in &c.dependent_coordinates {
            if !preference.contains(&q) {
                preference.push(q);
            }
        }
        let names: Vec<String> = self.qdot.iter().map(Expr::to_string).collect();
        Constraints::derive(
            &c.configuration,
            c.dependent_coordinates.clone(),
            &velocity,
            &self.qdot,
            &[],
            preference,
            true,
            &names,
        )
        .map(Some)
    }

    /// The kinetic energy in N, in terms of the speeds: `sum m v.v / 2 + w.I.w / 2`.
    ///
    /// # Errors
    /// Kinematics errors for frames met that are not connected.
    pub fn kinetic_energy(&self) -> Result<Expr, Error> {
        let mut parts = Vec::new();
        for b in &self.kinematics()?.bodies {
            parts.push(b.body.mass() * b.velocity.dot(&b.velocity)? / 2);
            if let (Body::Rigid(r), Some(w)) = (&b.body, &b.ang_vel) {
                parts.push(w.dot(&r.inertia.dot(w)?)? / 2);
            }
        }
        Ok(Expr::sum(&parts))
    }

    /// The kinetic energy in terms of the coordinate rates (Lagrange's), from the definitions.
    pub(crate) fn kinetic_energy_in_rates(&self) -> Result<Expr, Error> {
        let n = &self.newtonian;
        let to_rates = self.speeds_to_rates();
        let mut parts = Vec::new();
        for b in &self.bodies {
            let v = in_rates(&b.mass_center().vel(n)?, &to_rates);
            parts.push(b.mass() * v.dot(&v)? / 2);
            if let Body::Rigid(r) = b {
                let w = in_rates(&r.frame.ang_vel_in(n)?, &to_rates);
                parts.push(w.dot(&r.inertia.dot(&w)?)? / 2);
            }
        }
        Ok(Expr::sum(&parts))
    }

    /// Each speed and its definition in the coordinate rates (empty when the speeds are the rates):
    /// what rewrites a load or a velocity written with the speeds for Lagrange's method.
    pub(crate) fn speeds_to_rates(&self) -> Vec<(Expr, Expr)> {
        if self.speeds_are_rates {
            return Vec::new();
        }
        self.speeds.iter().cloned().zip(self.speed_definitions.iter().cloned()).collect()
    }

    /// The potential energy: the conservative elements' ([`ModelBuilder::conservative`]) plus gravity's
    /// `-sum m g . r^{cm/O}` from the model's origin.
    ///
    /// # Errors
    /// [`Error::NoOrigin`] when the model has gravity but no origin; kinematics errors.
    pub fn potential_energy(&self) -> Result<Expr, Error> {
        let elements: Vec<Expr> = self.conservative.iter().map(|(v, _)| v.clone()).collect();
        Ok(self.gravity_potential()? + Expr::sum(&elements))
    }

    /// Gravity's potential energy alone, `-sum m g . r^{cm/O}` (zero without gravity).
    ///
    /// # Errors
    /// As for [`Model::potential_energy`].
    pub fn gravity_potential(&self) -> Result<Expr, Error> {
        let Some(g) = &self.gravity else { return Ok(Expr::zero()) };
        let o = self.origin.as_ref().ok_or(Error::NoOrigin)?;
        let mut parts = Vec::new();
        for b in &self.bodies {
            let r = b.mass_center().pos_from(o)?;
            parts.push(-(b.mass() * g.dot(&r)?));
        }
        Ok(Expr::sum(&parts))
    }

    /// The total mechanical energy, kinetic plus potential (gravity's and the conservative elements').
    ///
    /// # Errors
    /// As for [`Model::kinetic_energy`] and [`Model::potential_energy`].
    pub fn total_energy(&self) -> Result<Expr, Error> {
        Ok(self.kinetic_energy()? + self.potential_energy()?)
    }

    /// The linear momentum in N: `sum m v`.
    ///
    /// # Errors
    /// As for [`Model::kinematics`].
    pub fn linear_momentum(&self) -> Result<Vector, Error> {
        Ok(self.kinematics()?.bodies.iter().map(|b| b.velocity.scale(b.body.mass())).sum())
    }

    /// The angular momentum in N about a point `p`: `sum r^{cm/p} x m v + I . w`.
    ///
    /// # Errors
    /// Kinematics errors when `p` is not connected to the bodies.
    pub fn angular_momentum(&self, p: &Point) -> Result<Vector, Error> {
        let mut h = Vector::zero();
        for b in &self.kinematics()?.bodies {
            let r = b.body.mass_center().pos_from(p)?;
            h = &h + &r.cross(&b.velocity.scale(b.body.mass()))?;
            if let (Body::Rigid(rb), Some(w)) = (&b.body, &b.ang_vel) {
                h = &h + &rb.inertia.dot(w)?;
            }
        }
        Ok(h)
    }
}

/// The most terms a measure number's simplification into the speeds may build before it is kept as
/// substituted ([`InSpeeds::apply`]).
const IN_SPEEDS_TERMS: usize = 20_000;

/// `q' -> N(q) u` for vectors: see [`Model::in_speeds`].
pub(crate) struct InSpeeds {
    to_u: Vec<(Expr, Expr)>,
    /// Each rate's place in `to_u` by its expression's id: a vector is rewritten with the pairs of the
    /// rates it holds only (all of them, for each of n joints' links, was quadratic in n).
    by_rate: std::collections::HashMap<u64, usize>,
    renames: bool,
}

impl InSpeeds {
    /// `v` with every `q'` written in the speeds, each measure number simplified: w = W(q) W(q)^-1 u must
    /// come out as u. A measure number whose simplification would pass [`IN_SPEEDS_TERMS`] terms is
    /// kept as substituted: it is right as it is, and such sizes come from products of rotations that
    /// need no cancelling (three nested free joints, whose quaternion kinematics are rational in `e`:
    /// expanding their accelerations passed 200,000 terms and the derivation failed).
    pub(crate) fn apply(&self, v: &Vector) -> Result<Vector, Error> {
        let limits = Limits { max_terms: IN_SPEEDS_TERMS };
        let or_kept = |e: &Expr, r: Result<Expr, Error>| match r {
            Err(Error::LimitExceeded { .. }) => Ok(e.clone()),
            other => other,
        };
        if self.to_u.is_empty() {
            return Ok(v.clone());
        }
        let leaves = crate::symbolic::free_symbols_many(
            &v.terms().iter().flat_map(|(_, c)| c.iter().cloned()).collect::<Vec<_>>(),
        );
        let pairs: Vec<(Expr, Expr)> =
            leaves.iter().filter_map(|l| self.by_rate.get(&l.id())).map(|&i| self.to_u[i].clone()).collect();
        if pairs.is_empty() {
            return Ok(v.clone());
        }
        if self.renames {
            v.subs(&pairs).try_map(|e| or_kept(e, e.trig_reduce_with(&limits)))
        } else {
            v.subs(&pairs).try_map(|e| or_kept(e, e.simplify_with(&limits)))
        }
    }

    /// Whether there is nothing to rewrite (the speeds are the rates).
    pub(crate) fn is_identity(&self) -> bool {
        self.to_u.is_empty()
    }
}
