//! A model built through one validating step: coordinates, speeds and their kinematic differential
//! equations, bodies, loads and gravity; then immutable, with every body's kinematics computed once.

use super::body::Body;
use super::load::Load;
use crate::Error;
use crate::kinematics::{Frame, Point, Vector, partial_velocities};
use crate::symbolic::{Expr, Symbol, SymbolKind, diff_many, solve_linear_detailed, subs_many};
use nalgebra::DMatrix;
use std::collections::HashSet;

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
    bodies: Vec<Body>,
    loads: Vec<Load>,
    gravity: Option<Vector>,
    constants: Vec<Symbol>,
    inputs: Vec<Symbol>,
}

/// What the model knows of one body, computed once when it is built.
#[derive(Clone, Debug)]
pub struct BodyKinematics {
    /// The body.
    pub body: Body,
    /// The mass center's velocity in N, in terms of the speeds.
    pub velocity: Vector,
    /// The mass center's velocity in N, in terms of the coordinate rates (for Lagrange's method).
    pub velocity_qdot: Vector,
    /// The mass center's acceleration in N, in terms of speeds and their derivatives.
    pub acceleration: Vector,
    /// The body's angular velocity in N (rigid bodies), in terms of the speeds.
    pub ang_vel: Option<Vector>,
    /// The angular velocity in terms of the coordinate rates.
    pub ang_vel_qdot: Option<Vector>,
    /// The angular acceleration in N (rigid bodies).
    pub ang_acc: Option<Vector>,
    /// Partial velocities of the mass center, one per speed.
    pub partial_velocities: Vec<Vector>,
    /// Partial angular velocities, one per speed (rigid bodies).
    pub partial_ang_vels: Vec<Vector>,
}

/// What the model knows of one applied load.
#[derive(Clone, Debug)]
pub struct LoadKinematics {
    /// The load.
    pub load: Load,
    /// Partial velocities of its point (forces) or partial angular velocities of its frame (torques),
    /// one per speed.
    pub partials: Vec<Vector>,
    /// The same with respect to the coordinate rates (for Lagrange's method).
    pub partials_qdot: Vec<Vector>,
}

/// An immutable, validated multibody model.
#[derive(Clone, Debug)]
pub struct Model {
    newtonian: Frame,
    origin: Option<Point>,
    coordinates: Vec<Symbol>,
    q: Vec<Expr>,
    qdot: Vec<Expr>,
    speeds: Vec<Expr>,
    speed_derivatives: Vec<Expr>,
    kinematic: Vec<Expr>,
    speeds_are_rates: bool,
    bodies: Vec<BodyKinematics>,
    loads: Vec<LoadKinematics>,
    gravity: Option<Vector>,
    constants: Vec<Symbol>,
    inputs: Vec<Symbol>,
}

impl ModelBuilder {
    /// A model in the Newtonian frame `n`.
    pub fn new(n: &Frame) -> ModelBuilder {
        ModelBuilder {
            newtonian: n.clone(),
            origin: None,
            coordinates: Vec::new(),
            speeds: None,
            bodies: Vec::new(),
            loads: Vec::new(),
            gravity: None,
            constants: Vec::new(),
            inputs: Vec::new(),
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
    /// Adds a body.
    pub fn body(mut self, b: impl Into<Body>) -> ModelBuilder {
        self.bodies.push(b.into());
        self
    }
    /// Adds an applied load.
    pub fn load(mut self, l: Load) -> ModelBuilder {
        self.loads.push(l);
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

    /// Validates and builds the model.
    ///
    /// # Errors
    /// [`Error::NotACoordinate`], [`Error::NotASpeed`], [`Error::DefinedTwice`] (coordinates, speeds, bodies),
    /// [`Error::SpeedCountMismatch`], [`Error::MissingKinematicEquation`], [`Error::NotLinear`],
    /// [`Error::KinematicEquationsSingular`], and the kinematics errors of any body or load whose velocity
    /// or angular velocity in N cannot be found.
    pub fn build(self) -> Result<Model, Error> {
        let n = self.newtonian.clone();
        let mut seen = HashSet::new();
        for q in &self.coordinates {
            if q.kind() != SymbolKind::Coordinate {
                return Err(Error::NotACoordinate { name: q.name().into() });
            }
            if !seen.insert(q.id()) {
                return Err(Error::DefinedTwice { what: "coordinate", name: q.name().into() });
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
        let (speeds, kinematic, rates) = match &self.speeds {
            None => (qdot.clone(), qdot.clone(), true),
            Some(defs) => {
                let (u, k) = solve_speed_definitions(&self.coordinates, &qdot, defs)?;
                (u, k, false)
            }
        };
        let speed_derivatives: Vec<Expr> = speeds.iter().map(Expr::dt).collect();
        // q' -> its expression in the speeds, for velocities and accelerations.
        let to_u: Vec<(Expr, Expr)> =
            if rates { Vec::new() } else { qdot.iter().cloned().zip(kinematic.iter().cloned()).collect() };
        // After the substitution, each measure number is simplified: w = W(q) W(q)^-1 u must come out as u.
        // A simplification that hits its limit is reported, not swallowed: the unsimplified form would
        // still be right, but `w = u` would silently not come out and every later step would pay for it.
        let in_u = |v: &Vector| -> Result<Vector, Error> {
            if to_u.is_empty() { Ok(v.clone()) } else { v.subs(&to_u).try_map(|e| e.simplify()) }
        };

        let mut bodies = Vec::with_capacity(self.bodies.len());
        for b in &self.bodies {
            let cm = b.mass_center();
            let velocity_qdot = cm.vel(&n)?;
            let velocity = in_u(&velocity_qdot)?;
            let acceleration = in_u(&velocity.dt(&n)?)?;
            let partial_velocities = partial_velocities(&velocity, &speeds, &n)?;
            let (ang_vel, ang_vel_qdot, ang_acc, partial_ang_vels) = match b {
                Body::Rigid(r) => {
                    let wq = r.frame.ang_vel_in(&n)?;
                    let w = in_u(&wq)?;
                    let alpha = in_u(&w.dt(&n)?)?;
                    let pw = crate::kinematics::partial_velocities(&w, &speeds, &n)?;
                    (Some(w), Some(wq), Some(alpha), pw)
                }
                Body::Particle(_) => (None, None, None, Vec::new()),
            };
            bodies.push(BodyKinematics {
                body: b.clone(),
                velocity,
                velocity_qdot,
                acceleration,
                ang_vel,
                ang_vel_qdot,
                ang_acc,
                partial_velocities,
                partial_ang_vels,
            });
        }
        check_time_functions(&bodies, &self.coordinates)?;
        let mut loads = Vec::with_capacity(self.loads.len());
        for l in &self.loads {
            let vq = match l {
                Load::Force { point, .. } => point.vel(&n)?,
                Load::Torque { frame, .. } => frame.ang_vel_in(&n)?,
            };
            let partials = partial_velocities(&in_u(&vq)?, &speeds, &n)?;
            let partials_qdot = partial_velocities(&vq, &qdot, &n)?;
            loads.push(LoadKinematics { load: l.clone(), partials, partials_qdot });
        }
        check_names(&self, &bodies, &loads, &speeds)?;
        Ok(Model {
            newtonian: n,
            origin: self.origin,
            coordinates: self.coordinates,
            q,
            qdot,
            speeds,
            speed_derivatives,
            kinematic,
            speeds_are_rates: rates,
            bodies,
            loads,
            gravity: self.gravity,
            constants: self.constants,
            inputs: self.inputs,
        })
    }
}

fn vector_leaves(v: &Vector) -> Vec<Expr> {
    let all: Vec<Expr> = v.terms().iter().flat_map(|(_, c)| c.iter().cloned()).collect();
    crate::symbolic::free_symbols_many(&all)
}

/// Every function of time a body's motion or mass depends on must be a declared coordinate: anything
/// else would derive, then fail at evaluation with a message that points elsewhere.
fn check_time_functions(bodies: &[BodyKinematics], coords: &[Symbol]) -> Result<(), Error> {
    for b in bodies {
        let mut leaves = vector_leaves(&b.velocity_qdot);
        if let Some(w) = &b.ang_vel_qdot {
            leaves.extend(vector_leaves(w));
        }
        leaves.extend(b.body.mass().free_symbols());
        for leaf in leaves {
            let (s, _) = leaf.as_symbol().expect("free symbols are leaves");
            if s.kind().is_function_of_time() && !coords.contains(s) {
                return Err(Error::UndeclaredTimeFunction { name: leaf.to_string(), body: b.body.name().into() });
            }
        }
    }
    Ok(())
}

/// Two different symbols that print alike would be indistinguishable in printed equations and in
/// binding by name: refused at build.
fn check_names(
    m: &ModelBuilder,
    bodies: &[BodyKinematics],
    loads: &[LoadKinematics],
    speeds: &[Expr],
) -> Result<(), Error> {
    let mut leaves: Vec<Expr> = m.coordinates.iter().map(Symbol::expr).collect();
    leaves.extend(m.constants.iter().map(Symbol::expr));
    leaves.extend(m.inputs.iter().map(Symbol::expr));
    leaves.extend(speeds.iter().cloned());
    for b in bodies {
        leaves.extend(vector_leaves(&b.velocity_qdot));
        leaves.extend(b.body.mass().free_symbols());
        if let (Body::Rigid(r), Some(w)) = (&b.body, &b.ang_vel_qdot) {
            leaves.extend(vector_leaves(w));
            leaves.extend(r.inertia.terms_leaves());
        }
    }
    for l in loads {
        match &l.load {
            Load::Force { force, .. } => leaves.extend(vector_leaves(force)),
            Load::Torque { torque, .. } => leaves.extend(vector_leaves(torque)),
        }
    }
    if let Some(g) = &m.gravity {
        leaves.extend(vector_leaves(g));
    }
    let mut by_name: std::collections::HashMap<String, u64> = std::collections::HashMap::new();
    for leaf in leaves {
        let (s, _) = leaf.as_symbol().expect("free symbols are leaves");
        if let Some(id) = by_name.insert(s.name().to_string(), s.id())
            && id != s.id()
        {
            return Err(Error::AmbiguousName { name: s.name().to_string() });
        }
    }
    Ok(())
}

/// Solves `u_r = W(q) q' + g(q)` for `q'`; returns the speed leaves and `q'` in terms of them.
fn solve_speed_definitions(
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
    let mut w = DMatrix::from_element(n, n, Expr::zero());
    for (j, qd) in qdot.iter().enumerate() {
        let (s, k) = qd.as_symbol().expect("coordinate rates are leaves");
        let col = diff_many(&exprs, s, k);
        if col.iter().all(Expr::is_zero) {
            return Err(Error::MissingKinematicEquation { coordinate: coords[j].name().into() });
        }
        for (i, c) in col.into_iter().enumerate() {
            if qdot.iter().any(|v| c.contains(v)) {
                return Err(Error::NotLinear { var: qd.to_string() });
            }
            w[(i, j)] = c;
        }
    }
    let zero: Vec<(Expr, Expr)> = qdot.iter().map(|v| (v.clone(), Expr::zero())).collect();
    let g = subs_many(&exprs, &zero);
    let speeds: Vec<Expr> = defs.iter().map(|(u, _)| u.expr()).collect();
    let rhs: Vec<Expr> = speeds.iter().zip(&g).map(|(u, gi)| u - gi).collect();
    let sol = solve_linear_detailed(&w, &rhs).map_err(|(e, col)| match e {
        Error::Singular { .. } => {
            Error::KinematicEquationsSingular { coordinate: coords[col.unwrap_or(0)].name().into() }
        }
        other => other,
    })?;
    let sol = sol.iter().map(Expr::simplify).collect::<Result<Vec<_>, _>>()?;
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
    /// The time derivatives of the speeds.
    pub fn speed_derivatives(&self) -> &[Expr] {
        &self.speed_derivatives
    }
    /// The kinematic differential equations: `q'_r = kinematic_equations()[r]`, in terms of the speeds.
    pub fn kinematic_equations(&self) -> &[Expr] {
        &self.kinematic
    }
    /// True when the speeds are the coordinate rates (`u = q'`).
    pub fn speeds_are_rates(&self) -> bool {
        self.speeds_are_rates
    }
    /// The bodies with their kinematics.
    pub fn bodies(&self) -> &[BodyKinematics] {
        &self.bodies
    }
    /// The applied loads with their partial velocities.
    pub fn loads(&self) -> &[LoadKinematics] {
        &self.loads
    }
    /// Uniform gravity, if any.
    pub fn gravity(&self) -> Option<&Vector> {
        self.gravity.as_ref()
    }
    /// The declared order of constants.
    pub fn declared_constants(&self) -> &[Symbol] {
        &self.constants
    }
    /// The declared order of inputs.
    pub fn declared_inputs(&self) -> &[Symbol] {
        &self.inputs
    }
    /// The body named `name`.
    pub fn body(&self, name: &str) -> Option<&BodyKinematics> {
        self.bodies.iter().find(|b| b.body.name() == name)
    }

    /// The kinetic energy in N, in terms of the speeds: `sum m v.v / 2 + w.I.w / 2`.
    ///
    /// # Errors
    /// Kinematics errors for frames met that are not connected.
    pub fn kinetic_energy(&self) -> Result<Expr, Error> {
        self.kinetic_energy_of(false)
    }

    pub(crate) fn kinetic_energy_of(&self, in_rates: bool) -> Result<Expr, Error> {
        let mut parts = Vec::new();
        for b in &self.bodies {
            let v = if in_rates { &b.velocity_qdot } else { &b.velocity };
            parts.push(b.body.mass() * v.dot(v)? / 2);
            if let (Body::Rigid(r), Some(w), Some(wq)) = (&b.body, &b.ang_vel, &b.ang_vel_qdot) {
                let w = if in_rates { wq } else { w };
                parts.push(w.dot(&r.inertia.dot(w)?)? / 2);
            }
        }
        Ok(Expr::sum(&parts))
    }

    /// The gravitational potential energy `-sum m g . r^{cm/O}` from the model's origin (zero without
    /// gravity).
    ///
    /// # Errors
    /// [`Error::NoOrigin`] when the model has gravity but no origin; kinematics errors.
    pub fn potential_energy(&self) -> Result<Expr, Error> {
        let Some(g) = &self.gravity else { return Ok(Expr::zero()) };
        let o = self.origin.as_ref().ok_or(Error::NoOrigin)?;
        let mut parts = Vec::new();
        for b in &self.bodies {
            let r = b.body.mass_center().pos_from(o)?;
            parts.push(-(b.body.mass() * g.dot(&r)?));
        }
        Ok(Expr::sum(&parts))
    }

    /// The total mechanical energy, kinetic plus gravitational potential.
    ///
    /// # Errors
    /// As for [`Model::kinetic_energy`] and [`Model::potential_energy`].
    pub fn total_energy(&self) -> Result<Expr, Error> {
        Ok(self.kinetic_energy()? + self.potential_energy()?)
    }

    /// The linear momentum in N: `sum m v`.
    pub fn linear_momentum(&self) -> Vector {
        self.bodies.iter().map(|b| b.velocity.scale(b.body.mass())).sum()
    }

    /// The angular momentum in N about a point `p`: `sum r^{cm/p} x m v + I . w`.
    ///
    /// # Errors
    /// Kinematics errors when `p` is not connected to the bodies.
    pub fn angular_momentum(&self, p: &Point) -> Result<Vector, Error> {
        let mut h = Vector::zero();
        for b in &self.bodies {
            let r = b.body.mass_center().pos_from(p)?;
            h = &h + &r.cross(&b.velocity.scale(b.body.mass()))?;
            if let (Body::Rigid(rb), Some(w)) = (&b.body, &b.ang_vel) {
                h = &h + &rb.inertia.dot(w)?;
            }
        }
        Ok(h)
    }
}
