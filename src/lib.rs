//! # symdyn
//!
//! Symbolic multibody dynamics: describe reference frames, points, particles, rigid bodies, forces and
//! torques; derive the equations of motion by Kane's method and by Lagrange's; check them against
//! Newton-Euler free-body equations; evaluate them numerically.
//!
//! The crate is built in layers, each knowing only the ones before it:
//! [`symbolic`] (canonical shared scalar expressions) -> [`kinematics`] (frames, vectors, dyadics,
//! points) -> [`dynamics`] (bodies, loads, models, Kane, Lagrange, Newton-Euler) -> [`numeric`]
//! (explicit layouts, compiled tapes, the state derivative, emitted Rust, a JIT). [`system`] describes
//! a mechanism by bodies, joints and force elements and builds its [`dynamics::Model`]; [`models`]
//! holds ready-made systems.
//!
//! ## The cart-pole of the textbook chapter, end to end
//!
//! The problem (figure, symbols, values, sign conventions, results) is stated in the repository's
//! `docs/cart-pole.md`.
//!
//! ```
//! use symdyn::dynamics::{Body, Gravity, Load, ModelBuilder, kane, lagrange};
//! use symdyn::kinematics::{Dyadic, Frame, Point};
//! use symdyn::symbolic::{Expr, Symbol};
//!
//! # fn main() -> Result<(), symdyn::Error> {
//! let (x, theta) = (Symbol::coordinate("x"), Symbol::coordinate("theta"));
//! let (m_a, m_b, l, i_zz, g) =
//!     (Symbol::constant("m_A"), Symbol::constant("m_B"), Symbol::constant("L"), Symbol::constant("I_zz"), Symbol::constant("g"));
//! let f_c = Symbol::input("F_c");
//!
//! // Frames: B is N rotated by theta about -n_z (theta from n_y to b_y, -n_z sense).
//! let n = Frame::newtonian("N");
//! let b = n.orient_axis("B", &-n.z(), &theta.expr())?;
//! assert_eq!(b.ang_vel_in(&n)?.to_string(), "-theta' b_z");
//!
//! // Points: the cart A at x n_x from No, the pole's mass center at L b_y from A.
//! let no = Point::fixed_in("No", &n);
//! let a = no.locate("A", n.x() * x.expr());
//! let bcm = a.locate("Bcm", b.y() * l.expr());
//! assert_eq!(bcm.vel(&n)?.to_string(), "x' n_x + L*theta' b_x");
//!
//! // The model: a particle, a rigid body, the control force and gravity.
//! let z = Expr::zero;
//! let model = ModelBuilder::new(&n)
//!     .origin(&no)
//!     .coordinates(&[x.clone(), theta.clone()])
//!     .body(Body::particle("A", &a, m_a.expr()))
//!     .body(Body::rigid("B", &b, &bcm, m_b.expr(), Dyadic::inertia(&b, [z(), z(), i_zz.expr(), z(), z(), z()])))
//!     .load(Load::force(&a, n.x() * f_c.expr()))
//!     .gravity(n.y() * -g.expr())
//!     .build()?;
//!
//! // Kane's and Lagrange's equations, M u' = f (section 30.11).
//! let kane_eom = kane(&model)?;
//! let lagrange_eom = lagrange(&model, Gravity::Potential)?;
//! assert_eq!(kane_eom.mass_matrix()[(0, 1)].to_string(), "L*m_B*cos(theta)");
//! assert_eq!(kane_eom.forcing()[0].to_string(), "F_c + L*m_B*sin(theta)*theta'^2");
//! assert_eq!(lagrange_eom.forcing()[1].to_string(), "g*L*m_B*sin(theta)");
//!
//! // Numbers: the state derivative x' = [q'; u'] compiled, parameters bound by name.
//! let rhs = symdyn::numeric::StateDerivative::new(&kane_eom)?;
//! assert_eq!(rhs.layout().state_names(), ["x", "theta", "x'", "theta'"]);
//! let p = rhs.layout().bind().set("m_A", 10.0).set("m_B", 1.0).set("L", 0.5).set("I_zz", 0.08333).set("g", 9.8).finish()?;
//! let mut ws = rhs.workspace();
//! let mut xdot = [0.0; 4];
//! rhs.eval(&mut ws, 0.0, &[0.0, 0.1, 0.0, 0.0], &[0.0], &p, &mut xdot)?;
//! assert!(xdot[3] > 0.0); // the pole falls away from upright
//! # Ok(())
//! # }
//! ```
//!
//! ## Constrained systems
//!
//! Configuration constraints (with dependent coordinates) and velocity constraints (with dependent
//! speeds) are declared on the [`dynamics::ModelBuilder`]; [`numeric::StateDerivative`]
//! evaluates Kane's equations in the independent speeds, projects states onto the constraints and
//! linearizes exactly in the independent states. The Whipple bicycle of the benchmark, from its bodies
//! and rolling constraints to the published matrices:
//!
//! ```
//! # fn main() -> Result<(), symdyn::Error> {
//! let bike = symdyn::models::bicycle();
//! let rhs = symdyn::numeric::StateDerivative::new(&symdyn::dynamics::kane(&bike.model)?)?;
//! let p = rhs.layout().parameters_from(&bike.benchmark())?;
//! let m = bike.benchmark_matrices(&rhs, &p)?;
//! assert!((m.m[(0, 0)] - 80.81722).abs() < 1e-10);   // Meijaard et al. (2007), eq. 5.4
//! assert!((m.weave_speed(9.81, 3.0, 5.0)? - 4.29238253634111).abs() < 1e-9);
//! # Ok(())
//! # }
//! ```
//!
//! ## Conventions
//! - Direction cosine matrices: `b.dcm(&n)` is the chapter's `^bR^n`, row `i` holding `b_i` in `n`.
//! - Kane's equations are written as the chapter writes them, `F_r = F_r*` with `F_r*` built from the
//!   effective forces `m a`; sympy's `Fr + Fr* = 0` has the opposite sign on `F_r*`.
//! - User input never panics: every failure is an [`Error`] naming what is wrong.
#![deny(missing_docs)]

pub mod dynamics;
pub mod error;
pub mod integrate;
pub mod kinematics;
pub mod models;
pub mod numeric;
#[cfg(feature = "plot")]
pub mod plot;
pub mod symbolic;
pub mod system;
pub mod urdf;
#[cfg(feature = "viz")]
pub mod viz;

/// The README's code, run as doctests so that what a newcomer reads first stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

pub use error::Error;

/// The nalgebra this crate is built with (its matrices are in the API: `A`, `B`, `Q`, `R`, `M`), so
/// that a user builds them and reads them without matching its version by hand.
///
/// ```
/// use symdyn::nalgebra::DMatrix;
/// let q = DMatrix::<f64>::identity(4, 4);
/// assert_eq!(q.nrows(), 4);
/// ```
pub use nalgebra;

/// The examples of `docs/robots.md`, compiled as doctests so that the guide stays true.
#[cfg(doctest)]
#[doc = include_str!("../docs/robots.md")]
struct RobotsGuide;
