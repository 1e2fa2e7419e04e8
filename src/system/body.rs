//! The bodies of a [`super::System`]: what the user says of each (mass, central inertia), and the
//! handle by which joints, points and loads refer to it.

use crate::kinematics::{Dyadic, Frame};
use crate::symbolic::Expr;

/// A body of a [`super::System`], by its place in it. The ground is [`super::System::ground`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BodyId(pub(crate) usize, pub(crate) u64);

/// A body's inertia about its mass centre, as measure numbers in its own frame.
///
/// ```
/// use symdyn::system::Inertia;
/// use symdyn::symbolic::Symbol;
/// let (a, c) = (Symbol::constant("A"), Symbol::constant("C"));
/// let disc = Inertia::principal(&a, &a, &c);
/// assert_eq!(disc.measure_numbers()[2].to_string(), "C");
/// ```
#[derive(Clone, Debug)]
pub struct Inertia([Expr; 6]);

impl Inertia {
    /// Principal moments `Ixx, Iyy, Izz` (no products).
    pub fn principal(ixx: impl Into<Expr>, iyy: impl Into<Expr>, izz: impl Into<Expr>) -> Inertia {
        Inertia([ixx.into(), iyy.into(), izz.into(), Expr::zero(), Expr::zero(), Expr::zero()])
    }
    /// Moments and products `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]`.
    pub fn new(i: [Expr; 6]) -> Inertia {
        Inertia(i)
    }
    /// No rotational inertia (a point mass carried by a frame).
    pub fn zero() -> Inertia {
        Inertia(std::array::from_fn(|_| Expr::zero()))
    }
    /// The six measure numbers `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]`.
    pub fn measure_numbers(&self) -> &[Expr; 6] {
        &self.0
    }
    pub(crate) fn dyadic(&self, frame: &Frame) -> Dyadic {
        Dyadic::inertia(frame, self.0.clone())
    }
}

/// Whether a body has rotational inertia.
#[derive(Clone, Debug)]
pub(crate) enum BodyKind {
    Rigid(Inertia),
    Particle,
    Ground,
}

/// A body as the system holds it: what the user gave, and, once a joint has attached it, its frame and
/// mass centre.
#[derive(Clone, Debug)]
pub(crate) struct BodyDef {
    pub name: String,
    pub mass: Expr,
    pub kind: BodyKind,
    pub frame: Option<Frame>,
    pub mass_center: Option<crate::kinematics::Point>,
}
