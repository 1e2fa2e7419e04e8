//! Particles and rigid bodies.

use crate::Error;
use crate::kinematics::{Dyadic, Frame, Point};
use crate::symbolic::Expr;

/// A point mass.
#[derive(Clone, Debug)]
pub struct Particle {
    /// The name (unique in a model).
    pub name: String,
    /// Where the mass is.
    pub point: Point,
    /// The mass.
    pub mass: Expr,
}

/// A rigid body: a frame fixed in it, a mass center, a mass and the central inertia dyadic.
#[derive(Clone, Debug)]
pub struct RigidBody {
    /// The name (unique in a model).
    pub name: String,
    /// A frame fixed in the body.
    pub frame: Frame,
    /// The mass center.
    pub mass_center: Point,
    /// The mass.
    pub mass: Expr,
    /// The inertia dyadic about the mass center.
    pub inertia: Dyadic,
}

impl RigidBody {
    /// A rigid body from its central inertia.
    pub fn new(name: impl Into<String>, frame: &Frame, mass_center: &Point, mass: Expr, inertia: Dyadic) -> RigidBody {
        RigidBody { name: name.into(), frame: frame.clone(), mass_center: mass_center.clone(), mass, inertia }
    }

    /// A rigid body from its inertia about another point `about`, converted to the mass center by the
    /// parallel-axis theorem (`I_cm = I_about - m ((r . r) U - r r)` with `r = r^{cm/about}`).
    ///
    /// # Errors
    /// [`Error::PointsNotConnected`] or [`Error::FramesNotConnected`] when the points or frames met are
    /// not related.
    pub fn with_inertia_about(
        name: impl Into<String>,
        frame: &Frame,
        mass_center: &Point,
        mass: Expr,
        inertia: Dyadic,
        about: &Point,
    ) -> Result<RigidBody, Error> {
        let r = mass_center.pos_from(about)?;
        let shift = Dyadic::point_mass(&mass, &r, frame)?;
        let central = &inertia + &shift.scale(&Expr::int(-1));
        Ok(RigidBody::new(name, frame, mass_center, mass, central))
    }
}

/// A particle or a rigid body.
#[derive(Clone, Debug)]
pub enum Body {
    /// A particle.
    Particle(Particle),
    /// A rigid body.
    Rigid(RigidBody),
}

impl Body {
    /// A particle.
    pub fn particle(name: impl Into<String>, point: &Point, mass: Expr) -> Body {
        Body::Particle(Particle { name: name.into(), point: point.clone(), mass })
    }

    /// A rigid body from its central inertia.
    pub fn rigid(name: impl Into<String>, frame: &Frame, mass_center: &Point, mass: Expr, inertia: Dyadic) -> Body {
        Body::Rigid(RigidBody::new(name, frame, mass_center, mass, inertia))
    }

    /// The name.
    pub fn name(&self) -> &str {
        match self {
            Body::Particle(p) => &p.name,
            Body::Rigid(r) => &r.name,
        }
    }

    /// The mass.
    pub fn mass(&self) -> &Expr {
        match self {
            Body::Particle(p) => &p.mass,
            Body::Rigid(r) => &r.mass,
        }
    }

    /// The point where the mass is (the particle, or the mass center).
    pub fn mass_center(&self) -> &Point {
        match self {
            Body::Particle(p) => &p.point,
            Body::Rigid(r) => &r.mass_center,
        }
    }
}

impl From<Particle> for Body {
    fn from(p: Particle) -> Body {
        Body::Particle(p)
    }
}
impl From<RigidBody> for Body {
    fn from(r: RigidBody) -> Body {
        Body::Rigid(r)
    }
}
