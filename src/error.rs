//! The one error type of the crate: every variant names the offending thing and, where there is one, the fix.

use thiserror::Error;

/// Everything that can go wrong with user input, as a typed value (never a panic).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A symbol leaf had no value at evaluation.
    #[error("symbol `{name}` has no value: bind it before evaluating")]
    UnboundSymbol {
        /// The leaf as printed (`x'` for a derivative).
        name: String,
    },
    /// An exact division by zero was asked for.
    #[error("division of `{numerator}` by an exact zero")]
    DivisionByZero {
        /// The numerator as printed.
        numerator: String,
    },
    /// An undefined expression was evaluated.
    #[error("undefined expression: {reason}")]
    Undefined {
        /// Why it is undefined.
        reason: &'static str,
    },
    /// Evaluation produced NaN or an infinity.
    #[error("evaluation gave a non-finite value ({value}) for `{expr}`")]
    NonFinite {
        /// The value.
        value: f64,
        /// The expression as printed (abbreviated).
        expr: String,
    },
    /// A derivative or binding was asked for with respect to something that is not a symbol leaf.
    #[error("`{expr}` is not a symbol or a symbol's time derivative")]
    NotASymbol {
        /// The expression as printed.
        expr: String,
    },
    /// A linear-coefficient extraction met an expression that is not linear in the variable.
    #[error("expression is not linear in `{var}`")]
    NotLinear {
        /// The variable as printed.
        var: String,
    },
    /// A bounded simplification pass hit its limit.
    #[error("{pass} stopped at its limit of {limit} terms")]
    LimitExceeded {
        /// The pass.
        pass: &'static str,
        /// The limit that was hit.
        limit: usize,
    },
    /// A slice or list had the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    LengthMismatch {
        /// What was measured.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// Two frames share no chain of orientations.
    #[error("frames `{a}` and `{b}` are not connected: orient one from the other (or both from a common frame)")]
    FramesNotConnected {
        /// One frame.
        a: String,
        /// The other.
        b: String,
    },
    /// Two points share no chain of positions.
    #[error("points `{a}` and `{b}` are not connected: locate one from the other (or both from a common point)")]
    PointsNotConnected {
        /// One point.
        a: String,
        /// The other.
        b: String,
    },
    /// A point's velocity in a frame cannot be found from what was defined.
    #[error(
        "the velocity of point `{point}` in frame `{frame}` cannot be found: set it, fix the point (or one it is \
         located from) in `{frame}`, or locate it from a point whose velocity in `{frame}` is known"
    )]
    VelocityUnknown {
        /// The point.
        point: String,
        /// The frame.
        frame: String,
    },
    /// A rotation sequence was not one of the twelve valid ones.
    #[error("`{given}` is not a rotation sequence: give three axes 1, 2, 3 (or x, y, z), no two consecutive alike")]
    InvalidRotationSequence {
        /// What was given.
        given: String,
    },
    /// A point said to be fixed in a frame moves in it.
    #[error("point `{point}` is not fixed in frame `{frame}` relative to `{other}`, as the two-point theorem needs")]
    NotFixedInFrame {
        /// The point.
        point: String,
        /// The other point.
        other: String,
        /// The frame.
        frame: String,
    },
    /// A zero vector was normalized (or had no direction where one was needed).
    #[error("{what} is the zero vector")]
    ZeroVector {
        /// What it was.
        what: String,
    },
    /// A model item was defined twice.
    #[error("{what} `{name}` is defined twice")]
    DefinedTwice {
        /// What kind of item.
        what: &'static str,
        /// Its name.
        name: String,
    },
    /// A symbol used as a generalized coordinate is not of the coordinate kind.
    #[error("`{name}` is used as a generalized coordinate but is not one: make it with `Symbol::coordinate`")]
    NotACoordinate {
        /// The symbol.
        name: String,
    },
    /// A symbol defined as a generalized speed is not a function of time.
    #[error("`{name}` is defined as a generalized speed but is not one: make it with `Symbol::speed`")]
    NotASpeed {
        /// The symbol.
        name: String,
    },
    /// A coordinate has no kinematic differential equation.
    #[error(
        "coordinate `{coordinate}` has no kinematic differential equation: no speed definition involves `{coordinate}'`"
    )]
    MissingKinematicEquation {
        /// The coordinate.
        coordinate: String,
    },
    /// The number of speeds differs from the number of coordinates.
    #[error("{speeds} generalized speeds were defined for {coordinates} coordinates")]
    SpeedCountMismatch {
        /// Speeds given.
        speeds: usize,
        /// Coordinates given.
        coordinates: usize,
    },
    /// The kinematic differential equations cannot be solved for the coordinate rates.
    #[error("the speed definitions cannot be solved for the coordinate rates (singular at `{coordinate}'`)")]
    KinematicEquationsSingular {
        /// The coordinate whose rate has no pivot.
        coordinate: String,
    },
    /// The mass matrix (or another linear system) is singular at the state given.
    #[error("the {what} is singular at this state")]
    Singular {
        /// Which matrix.
        what: &'static str,
    },
    /// A state, parameter or input value is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFiniteValue {
        /// Which slice.
        what: &'static str,
        /// The index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The potential energy was asked for without an origin point fixed in the Newtonian frame.
    #[error("the potential energy needs an origin: give the model a point fixed in the Newtonian frame")]
    NoOrigin,
    /// A Newton-Euler load could not be assigned to a body.
    #[error("the load at point `{point}` acts on no body of the model: apply it with an explicit body")]
    UnassignedLoad {
        /// The point.
        point: String,
    },
    /// A named body does not exist in the model.
    #[error("the model has no body named `{name}`")]
    UnknownBody {
        /// The name.
        name: String,
    },
    /// A linear system has more or fewer independent equations than unknowns.
    #[error("{equations} non-trivial equations for {unknowns} unknowns")]
    NotSquare {
        /// Equations.
        equations: usize,
        /// Unknowns.
        unknowns: usize,
    },
    /// A parameter name or symbol that the layout does not have.
    #[error("`{name}` is not a parameter of this layout (its parameters: {known})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The layout's parameter names.
        known: String,
    },
    /// Parameters of the layout given no value, every one of them named.
    #[error("{} without a value: {}; bind {} by name or symbol", if names.len() == 1 { "a parameter" } else { "parameters" }, names.join(", "), if names.len() == 1 { "it" } else { "them" })]
    MissingParameter {
        /// The parameters, in the layout's order.
        names: Vec<String>,
    },
    /// A name that two different symbols print as, so that binding by name cannot tell them apart.
    #[error("`{name}` names two different symbols: bind by symbol, or give them distinct names")]
    AmbiguousName {
        /// The shared name.
        name: String,
    },
    /// Values bound for one layout were passed to a function compiled with another.
    #[error("the parameters were bound for a different layout: bind them with this function's layout")]
    LayoutMismatch,
    /// A symbol's name cannot be printed or read back unambiguously.
    #[error("the name `{name}` cannot be used: {why}")]
    InvalidName {
        /// The name, escaped.
        name: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A workspace made by another compiled function was passed: its slots hold the other function's
    /// constants, so the answer would be the other's.
    #[error("this workspace was made by another {what}: make one with this {what}'s `{maker}()`")]
    ForeignWorkspace {
        /// The kind of compiled function.
        what: &'static str,
        /// The method that makes its workspaces (`workspace`, `batch_workspace`).
        maker: &'static str,
    },
    /// An error of one state of a batch ([`crate::numeric::StateDerivative::eval_batch`]).
    #[error("state {index} of the batch: {source}")]
    InBatch {
        /// The state's index in the batch.
        index: usize,
        /// What is wrong with it.
        source: Box<Error>,
    },
    /// A state component is NaN or infinite.
    #[error("state `{name}` is not finite ({value})")]
    NonFiniteState {
        /// The state's name from the layout.
        name: String,
        /// The value.
        value: f64,
    },
    /// The right-hand side of an ODE returned NaN or an infinity for a component.
    #[error("the right-hand side gave {value} for the derivative of `{name}` at t = {t}")]
    NonFiniteDerivative {
        /// The state whose derivative it is.
        name: String,
        /// The time of the evaluation.
        t: f64,
        /// The value.
        value: f64,
    },
    /// Nothing of the kind asked for has that name (a layout's state, a trajectory's column).
    #[error("no {what} is named `{name}` (the names: {known})")]
    UnknownName {
        /// What was looked up: "state", "column".
        what: &'static str,
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// The mass matrix is singular (a zero or negative pivot) at a state.
    #[error("the mass matrix is singular at {state}")]
    SingularMassMatrix {
        /// The state, as `name=value` pairs.
        state: String,
    },
    /// The mass matrix is too badly conditioned for the accelerations to be trusted.
    #[error("the mass matrix is badly conditioned (estimate {estimate:.3e} > limit {limit:.1e}) at {state}")]
    IllConditioned {
        /// The condition estimate from the factorization's pivots.
        estimate: f64,
        /// The limit in force.
        limit: f64,
        /// The state, as `name=value` pairs.
        state: String,
    },
    /// The JIT (feature `jit`) failed to compile a tape.
    #[error("JIT compilation failed: {reason}")]
    Jit {
        /// The code generator's message.
        reason: String,
    },
    /// An option or argument outside what the method accepts.
    #[error("invalid option: {what}")]
    InvalidOption {
        /// What was wrong.
        what: String,
    },
    /// An adaptive integrator's step fell below what the time resolution allows.
    #[error("the step size fell to {h:e} at t = {t}: the problem is stiff or singular there")]
    StepSizeUnderflow {
        /// Time.
        t: f64,
        /// The step size.
        h: f64,
    },
    /// An adaptive integrator took its maximum number of steps.
    #[error("{steps} steps taken by t = {t} without reaching the end: raise the limit or the tolerances")]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The limit.
        steps: usize,
    },
    /// A scene could not be drawn: a shape, mesh or trajectory that does not fit the model.
    #[error("scene: {problem}")]
    Scene {
        /// What is wrong, naming the shape or file.
        problem: String,
    },
    /// Reading or writing failed.
    #[error("i/o error: {reason}")]
    Io {
        /// The system's message.
        reason: String,
    },
    /// A file did not parse.
    #[error("line {line}: {reason}")]
    Parse {
        /// The line (1-based).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A simple rotation's axis moves in the parent frame.
    #[error(
        "the rotation axis of frame `{frame}` is not fixed in `{parent}`: give an axis with constant components in `{parent}`"
    )]
    AxisNotFixed {
        /// The new frame.
        frame: String,
        /// Its parent.
        parent: String,
    },
    /// A matrix given as a rotation is not orthonormal.
    #[error("{what} is not orthonormal (M Mᵀ ≠ I)")]
    NotOrthonormal {
        /// Which matrix.
        what: String,
    },
    /// A generalized speed's definition uses something other than coordinates, their rates, constants and
    /// time.
    #[error(
        "the definition of speed `{speed}` uses `{leaf}`: a speed is linear in the coordinate rates, with coefficients in the coordinates, constants and time"
    )]
    InvalidSpeedDefinition {
        /// The speed.
        speed: String,
        /// The offending leaf.
        leaf: String,
    },
    /// A body's motion or mass depends on a function of time that is not a declared coordinate.
    #[error(
        "body `{body}` depends on `{name}`, a function of time that is not a coordinate of the model: declare it with `ModelBuilder::coordinates`"
    )]
    UndeclaredTimeFunction {
        /// The leaf.
        name: String,
        /// The body.
        body: String,
    },
    /// An LQR weight that is not what the problem needs (Q symmetric positive semidefinite, R symmetric
    /// positive definite).
    #[error("LQR weight {what}")]
    InvalidWeight {
        /// What is wrong.
        what: String,
    },
    /// The Riccati equation has no stabilizing solution (the pair (A, B) is not stabilizable, or (Q, A)
    /// has an unobservable mode on the imaginary axis).
    #[error("no stabilizing Riccati solution: {reason}")]
    NotStabilizable {
        /// What failed.
        reason: String,
    },
    /// The numbers of constraints and of dependent coordinates or speeds differ.
    #[error("{constraints} {what} constraints were given with {dependent} dependent {what2}: the counts must match")]
    ConstraintCountMismatch {
        /// `configuration` or `velocity`.
        what: &'static str,
        /// What the dependent quantities are (`coordinates`, `speeds`).
        what2: &'static str,
        /// Constraints given (for speeds: velocity constraints plus configuration constraints).
        constraints: usize,
        /// Dependent coordinates or speeds given.
        dependent: usize,
    },
    /// A constraint uses something it may not (a configuration constraint with a rate or a speed; a
    /// velocity constraint with an acceleration or an input).
    #[error("{what} constraint {index} uses `{leaf}`, which it may not: {why}")]
    InvalidConstraint {
        /// `configuration` or `velocity`.
        what: &'static str,
        /// Its index among those given.
        index: usize,
        /// The offending leaf.
        leaf: String,
        /// What such a constraint may use.
        why: &'static str,
    },
    /// The chosen dependent speeds (or coordinates) cannot be solved for from the constraints: their
    /// block of the constraint Jacobian is singular at a generic configuration, so the split is wrong.
    #[error(
        "the constraints cannot be solved for the dependent {what} [{names}]: their Jacobian block is singular; choose other dependent {what}"
    )]
    DependentBlockSingular {
        /// `speeds` or `coordinates`.
        what: &'static str,
        /// The dependent quantities chosen.
        names: String,
    },
    /// At this state the constraint Jacobian's dependent block is singular (a configuration where the
    /// split into independent and dependent quantities fails, such as a four-bar at a dead point).
    #[error("the constraint Jacobian for the dependent {what} is singular at state {state:?}")]
    ConstraintSingular {
        /// `speeds` or `coordinates`.
        what: &'static str,
        /// The state.
        state: Vec<f64>,
    },
    /// A Newton solve could not satisfy the configuration constraints from the state given.
    #[error(
        "could not satisfy the configuration constraints: residual {residual:e} after {iterations} Newton iterations"
    )]
    InconsistentConstraints {
        /// The largest constraint residual reached.
        residual: f64,
        /// Iterations taken.
        iterations: usize,
    },
    /// Equations with constraints were given to a function for unconstrained ones.
    #[error("these equations carry constraints: use {instead}")]
    ConstrainedEquations {
        /// What to use instead.
        instead: &'static str,
    },
    /// An iterative method did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// Which method.
        what: &'static str,
        /// Iterations taken.
        iterations: usize,
    },
    /// A potential energy depends on something other than the configuration.
    #[error("a potential energy must be a function of constants, time and the coordinates; it holds `{leaf}`")]
    InvalidPotential {
        /// The offending leaf as printed.
        leaf: String,
    },
    /// A joint joins a body to itself.
    #[error("joint `{joint}` joins body `{body}` to itself")]
    JointToItself {
        /// The joint.
        joint: String,
        /// The body.
        body: String,
    },
    /// A body is used before a joint attaches it to the ground (through other bodies).
    #[error("body `{body}` is not attached yet: join it to an attached body first (needed by {needed_by})")]
    NotAttached {
        /// The body.
        body: String,
        /// What needed it.
        needed_by: String,
    },
    /// A joint's child is already attached and the joint constrains nothing that closes a loop.
    #[error("body `{body}` is already attached, and joint `{joint}` constrains no direction, so it closes no loop")]
    AttachedTwice {
        /// The body.
        body: String,
        /// The joint.
        joint: String,
    },
    /// A pathway whose ends coincide: its direction is undefined.
    #[error("the pathway {what} has zero length: its ends `{a}` and `{b}` coincide")]
    ZeroLengthPathway {
        /// The pathway kind.
        what: &'static str,
        /// One end.
        a: String,
        /// The other end.
        b: String,
    },
    /// A force element's parameter is outside what the element allows.
    #[error("{element}: {why} (given `{value}`)")]
    InvalidElement {
        /// The element.
        element: &'static str,
        /// What is required.
        why: &'static str,
        /// The value as printed.
        value: String,
    },
    /// A body, joint or coordinate index that the system does not hold.
    #[error("the system has no {what} {index} (it holds {count})")]
    UnknownIndex {
        /// What was looked up.
        what: &'static str,
        /// The index.
        index: usize,
        /// How many there are.
        count: usize,
    },
    /// A kinematic loop whose constraints cannot be solved for any choice of dependent coordinates.
    #[error("the loop closed by joint `{joint}` cannot be solved: {why}")]
    LoopUnsolvable {
        /// The loop-closing joint.
        joint: String,
        /// Why.
        why: String,
    },
    /// Lagrange's method was asked of a model with no definitions of its speeds in the rates.
    #[error(
        "Lagrange's method needs the speeds defined from the coordinate rates; this model gives q' = N(q) u directly ({coordinates} coordinates, {speeds} speeds, as a free joint's quaternion does): use Kane's method"
    )]
    LagrangeNeedsRates {
        /// Coordinates.
        coordinates: usize,
        /// Speeds.
        speeds: usize,
    },
    /// A first-order state (a muscle's activation) that cannot be one.
    #[error("first-order state `{name}`: {why}")]
    InvalidFirstOrderState {
        /// The state.
        name: String,
        /// What is wrong.
        why: &'static str,
    },
    /// A symbol declared in a role its kind cannot take (a coordinate passed as an input).
    #[error("`{name}` is declared as {role} but is a {kind} symbol: make it with `Symbol::{maker}`")]
    WrongKind {
        /// The symbol.
        name: String,
        /// The role it was declared in ("a constant", "an input").
        role: &'static str,
        /// Its kind as made.
        kind: String,
        /// The constructor that makes a symbol of the role's kind.
        maker: &'static str,
    },
    /// A handle (a body or joint id) made by another [`crate::system::System`].
    #[error("{what} {index} belongs to another System: use the ids this System returned")]
    ForeignHandle {
        /// "body" or "joint".
        what: &'static str,
        /// Its index in the system that made it.
        index: usize,
    },
    /// A URDF document that cannot be read as a robot: the element, its line (0 when the problem is
    /// not at one place) and what is wrong.
    #[error("URDF: {element} {problem} (line {line})")]
    Urdf {
        /// The element, as `joint \`elbow\`` or `link \`base\``.
        element: String,
        /// Its line in the file, from 1; 0 when the problem is not at one place.
        line: u32,
        /// What is wrong.
        problem: String,
    },
    /// A name owned by the system itself (the ground's frame).
    #[error("the name `{name}` is taken by {owner}: choose another")]
    ReservedName {
        /// The name.
        name: String,
        /// What owns it.
        owner: &'static str,
    },
    /// A joint whose speeds the user named without saying whether they are the angles' rates or the
    /// angular velocity's measure numbers (the two give different equations, both plausible).
    #[error(
        "joint `{joint}` names its speeds but not what they are: add `.speeds_as(JointSpeeds::Rates)` (the angles' rates, u = q', as sympy's joints) or `.speeds_as(JointSpeeds::AngularVelocity)` (the angular velocity in the child's joint frame, the default for unnamed speeds)"
    )]
    SpeedsUnstated {
        /// The joint.
        joint: String,
    },
    /// A bounded pass hit its limit while deriving a named quantity.
    #[error("deriving {quantity}: {source}")]
    Deriving {
        /// The quantity (`the acceleration of point `P``).
        quantity: String,
        /// What stopped it.
        source: Box<Error>,
    },
    /// A parameter given a value that is not finite.
    #[error("parameter `{name}` must be finite, got {value}")]
    NonFiniteParameter {
        /// The parameter.
        name: String,
        /// The value given.
        value: f64,
    },
    /// A long computation stopped by the caller (a signal: Ctrl-C in Python).
    #[error("interrupted")]
    Interrupted,
    /// Constraints the user gave (with any loops') that cannot be solved for dependent coordinates or
    /// speeds: named, with their count and generic rank.
    #[error("{subject} cannot be solved: {count} constraints{} at a generic configuration; {why}", rank.map(|r| format!(" of rank {r}")).unwrap_or_default())]
    ConstraintsUnsolvable {
        /// Which constraints (the user's configuration or velocity constraints, loops' joints).
        subject: String,
        /// How many rows.
        count: usize,
        /// Their rank at a generic point, when it could be found.
        rank: Option<usize>,
        /// What to do.
        why: String,
    },
}

impl Error {
    /// A limit error wrapped with the quantity being derived; any other error as it is (and a limit
    /// error already wrapped keeps its innermost quantity).
    pub(crate) fn deriving(self, quantity: impl FnOnce() -> String) -> Error {
        match self {
            e @ Error::LimitExceeded { .. } => Error::Deriving { quantity: quantity(), source: Box::new(e) },
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Error;

    #[test]
    fn a_limit_error_names_the_quantity_it_stopped_and_others_pass_through() {
        let limit = Error::LimitExceeded { pass: "expand", limit: 10 };
        let e = limit.clone().deriving(|| "the motion of body `b2`".into());
        assert_eq!(e, Error::Deriving { quantity: "the motion of body `b2`".into(), source: Box::new(limit) });
        assert_eq!(e.to_string(), "deriving the motion of body `b2`: expand stopped at its limit of 10 terms");
        // Wrapped once: the innermost quantity stays.
        assert_eq!(e.clone().deriving(|| "outer".into()), e);
        let other = Error::NoOrigin;
        assert_eq!(other.clone().deriving(|| "x".into()), other);
    }
}
