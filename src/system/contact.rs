//! Contact as force elements: a body's spheres, capsules and boxes against a ground plane, and
//! spheres against spheres and capsules of other bodies. The normal force is Hunt and Crossley's,
//! `k d^n (1 + c d')` on the penetration `d` (never pulling); friction is Coulomb's, regularized near
//! zero slip, with an optional Stribeck rise to a static coefficient for stick-slip. Each contact also
//! gives its signed gap (positive apart, negative in penetration), the function whose zero crossings
//! are its onset and release: an [`crate::integrate::Event::step_onto`] on it makes the integrator
//! step exactly onto them.
//!
//! Nonsmooth parts are written with `abs`: `max(x, 0) = (x + |x|) / 2`. A force applied at a contact
//! point acts on its body at a point of that body with the couple of the offset, so that only points
//! fixed in bodies carry loads.

use super::System;
use super::body::BodyId;
use super::elements::{Applied, ForceElement, not_negative, positive};
use crate::Error;
use crate::dynamics::Load;
use crate::kinematics::{Frame, Point, Vector};
use crate::symbolic::Expr;

/// `max(x, 0)`.
pub(crate) fn ramp(x: &Expr) -> Expr {
    (x + x.abs()) / 2
}

/// `min(max(x, 0), 1)`.
fn clamp01(x: &Expr) -> Expr {
    (x.abs() - (x - Expr::one()).abs() + Expr::one()) / 2
}

/// A contact geometry fixed in a body.
#[derive(Clone, Debug)]
pub enum Collider {
    /// A sphere of `radius` about `center` (a point fixed in the body).
    Sphere {
        /// Its centre.
        center: Point,
        /// Its radius (zero for a point).
        radius: Expr,
    },
    /// A capsule: the points within `radius` of the segment from `a` to `b` (points fixed in the body).
    Capsule {
        /// One end of the axis.
        a: Point,
        /// The other end.
        b: Point,
        /// Its radius.
        radius: Expr,
    },
    /// A box about `center` with half-extents along the body frame's axes; it touches the ground at
    /// its eight corners.
    Box {
        /// Its centre.
        center: Point,
        /// Half its extent along the body frame's x, y and z.
        half_extents: [Expr; 3],
    },
}

impl Collider {
    /// A sphere.
    pub fn sphere(center: &Point, radius: impl Into<Expr>) -> Collider {
        Collider::Sphere { center: center.clone(), radius: radius.into() }
    }
    /// A capsule about the segment `a`-`b`.
    pub fn capsule(a: &Point, b: &Point, radius: impl Into<Expr>) -> Collider {
        Collider::Capsule { a: a.clone(), b: b.clone(), radius: radius.into() }
    }
    /// A box.
    pub fn cuboid(center: &Point, half_extents: [Expr; 3]) -> Collider {
        Collider::Box { center: center.clone(), half_extents }
    }

    fn kind(&self) -> &'static str {
        match self {
            Collider::Sphere { .. } => "sphere",
            Collider::Capsule { .. } => "capsule",
            Collider::Box { .. } => "box",
        }
    }

    /// The spheres that stand for it against a plane: the sphere itself, a capsule's two end
    /// spheres (its lowest point is at an end unless it lies flat), a box's corners.
    fn plane_spheres(&self, frame: &Frame) -> Vec<(Point, Expr)> {
        match self {
            Collider::Sphere { center, radius } => vec![(center.clone(), radius.clone())],
            Collider::Capsule { a, b, radius } => vec![(a.clone(), radius.clone()), (b.clone(), radius.clone())],
            Collider::Box { center, half_extents: [hx, hy, hz] } => (0..8)
                .map(|k| {
                    let s = |bit: usize, h: &Expr| if k & bit == 0 { -h } else { h.clone() };
                    let offset = Vector::new(frame, [s(1, hx), s(2, hy), s(4, hz)]);
                    (center.locate(format!("{}_corner{k}", center.name()), offset), Expr::zero())
                })
                .collect(),
        }
    }

    fn check(&self, el: &'static str) -> Result<(), Error> {
        match self {
            Collider::Sphere { radius, .. } | Collider::Capsule { radius, .. } => {
                not_negative(el, "a radius must not be negative", radius)
            }
            Collider::Box { half_extents, .. } => {
                half_extents.iter().try_for_each(|h| not_negative(el, "a half-extent must not be negative", h))
            }
        }
    }
}

/// A plane fixed in the ground: a point on it and its unit normal (pointing out of the solid side).
#[derive(Clone, Debug)]
pub struct Plane {
    point: Point,
    normal: Vector,
}

impl Plane {
    /// The plane through `point` with `normal` (normalized here).
    ///
    /// # Errors
    /// [`Error::ZeroVector`] when the normal is zero.
    pub fn new(point: &Point, normal: Vector) -> Result<Plane, Error> {
        if normal.is_zero() {
            return Err(Error::ZeroVector { what: "the normal of a contact plane".into() });
        }
        Ok(Plane { point: point.clone(), normal: normal.normalize()? })
    }
}

/// Hunt and Crossley's normal force `k d^n (1 + c d')` on the penetration `d`, never pulling: the
/// stiffness `k`, exponent `n` (3/2 for Hertz's spheres) and dissipation `c` (s/m; the coefficient of
/// restitution from an impact speed `v` is about `1 - 2 c v / 3`, exactly the root of
/// `c (v_out + v) = ln((1 + c v) / (1 - c v_out))`).
#[derive(Clone, Debug)]
pub struct HuntCrossley {
    /// `k`.
    pub stiffness: Expr,
    /// `n`.
    pub exponent: Expr,
    /// `c`.
    pub dissipation: Expr,
}

impl HuntCrossley {
    /// Stiffness, exponent and dissipation.
    pub fn new(stiffness: impl Into<Expr>, exponent: impl Into<Expr>, dissipation: impl Into<Expr>) -> HuntCrossley {
        HuntCrossley { stiffness: stiffness.into(), exponent: exponent.into(), dissipation: dissipation.into() }
    }

    /// The force's magnitude on a penetration `d >= 0` with rate `rate`.
    pub(crate) fn magnitude(&self, d: &Expr, rate: &Expr) -> Expr {
        let elastic = if self.exponent == Expr::one() { d.clone() } else { d.pow_expr(&self.exponent) };
        ramp(&(&self.stiffness * elastic * (Expr::one() + &self.dissipation * rate)))
    }

    pub(crate) fn check(&self, el: &'static str) -> Result<(), Error> {
        positive(el, "the stiffness must be positive", &self.stiffness)?;
        positive(el, "the exponent must be positive", &self.exponent)?;
        not_negative(el, "the dissipation must not be negative", &self.dissipation)
    }
}

/// Coulomb friction at a contact: `-mu N v_t / sqrt(|v_t|^2 + eps^2)` on the slip velocity `v_t`,
/// regularized below the slip speed `eps`; with [`Friction::stribeck`], `mu` rises from the kinetic
/// coefficient to a static one below the Stribeck speed, which gives stick-slip.
#[derive(Clone, Debug)]
pub struct Friction {
    kinetic: Expr,
    regularization: Expr,
    stribeck: Option<(Expr, Expr)>,
}

impl Friction {
    /// Kinetic coefficient `mu` and the regularizing slip speed `eps` (m/s).
    pub fn new(mu: impl Into<Expr>, eps: impl Into<Expr>) -> Friction {
        Friction { kinetic: mu.into(), regularization: eps.into(), stribeck: None }
    }
    /// A static coefficient `mu_s` reached below the Stribeck speed `v_s`:
    /// `mu(v) = mu + (mu_s - mu) exp(-(v / v_s)^2)`.
    pub fn stribeck(mut self, mu_s: impl Into<Expr>, v_s: impl Into<Expr>) -> Friction {
        self.stribeck = Some((mu_s.into(), v_s.into()));
        self
    }

    /// The friction force for normal force `normal` and slip velocity `slip` (tangent to the contact).
    fn force(&self, normal: &Expr, slip: &Vector) -> Result<Vector, Error> {
        let speed2 = slip.dot(slip)?;
        let mut mu = self.kinetic.clone();
        if let Some((mu_s, v_s)) = &self.stribeck {
            mu += (mu_s - &self.kinetic) * (-(&speed2 / v_s.powi(2))).exp();
        }
        let scale = -(mu * normal) / (speed2 + self.regularization.powi(2)).sqrt();
        Ok(slip.scale(&scale))
    }

    fn check(&self, el: &'static str) -> Result<(), Error> {
        not_negative(el, "the friction coefficient must not be negative", &self.kinetic)?;
        positive(el, "the regularizing slip speed must be positive", &self.regularization)?;
        if let Some((mu_s, v_s)) = &self.stribeck {
            not_negative(el, "the static coefficient must not be negative", mu_s)?;
            positive(el, "the Stribeck speed must be positive", v_s)?;
        }
        Ok(())
    }
}

/// What the other side of a contact is.
#[derive(Clone, Debug)]
enum Against {
    Ground(Plane),
    Body(BodyId, Collider),
}

/// A contact force element: a body's collider against the ground plane or another body's.
///
/// ```
/// use symdyn::dynamics::kane;
/// use symdyn::symbolic::Symbol;
/// use symdyn::system::{Collider, Contact, HuntCrossley, Inertia, Joint, Plane, System, xyz};
/// let [m, r, k, c, g] = ["m", "r", "k", "c", "g"].map(Symbol::constant);
/// let mut sys = System::new();
/// let ball = sys.particle("ball", &m)?;
/// let drop = sys.join(Joint::prismatic("drop", sys.ground(), ball).axis(xyz(0, 0, 1)))?;
/// let floor = Plane::new(sys.origin(), sys.newtonian().z())?;
/// let contact = Contact::with_ground(ball, Collider::sphere(&sys.mass_center(ball)?, &r), floor, HuntCrossley::new(&k, 1, &c));
/// sys.add(&contact)?;
/// let g_down = -(sys.newtonian().z() * &g);
/// sys.gravity(g_down);
/// // The gap: the height of the ball's lowest point.
/// let (name, gap) = &sys.gaps()[0];
/// assert_eq!((name.as_str(), gap.to_string().as_str()), ("1: sphere 0", "-r + q_drop"));
/// let eom = kane(&sys.build()?)?;
/// # let _ = (eom, drop);
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Contact {
    body: BodyId,
    collider: Collider,
    against: Against,
    normal: HuntCrossley,
    friction: Option<Friction>,
}

impl Contact {
    /// `body`'s `collider` against the ground's `plane`.
    pub fn with_ground(body: BodyId, collider: Collider, plane: Plane, normal: HuntCrossley) -> Contact {
        Contact { body, collider, against: Against::Ground(plane), normal, friction: None }
    }
    /// `body`'s sphere against `other`'s sphere or capsule.
    pub fn between(body: BodyId, sphere: Collider, other: BodyId, collider: Collider, normal: HuntCrossley) -> Contact {
        Contact { body, collider: sphere, against: Against::Body(other, collider), normal, friction: None }
    }
    /// The same with friction.
    pub fn friction(mut self, friction: Friction) -> Contact {
        self.friction = Some(friction);
        self
    }

    /// The contact's point pairs: each with its name, unit normal (pointing to `body`), signed gap,
    /// and the contact point's offsets from a point of each body that the loads act at.
    fn pairs(&self, sys: &System) -> Result<Vec<PointPair>, Error> {
        let frame = sys.frame(self.body)?;
        let mut out = Vec::new();
        match &self.against {
            Against::Ground(plane) => {
                for (i, (center, r)) in self.collider.plane_spheres(&frame).into_iter().enumerate() {
                    let gap = center.pos_from(&plane.point)?.dot(&plane.normal)? - &r;
                    let offset = plane.normal.scale(&-&r);
                    out.push(PointPair {
                        name: format!("{} {i}", self.collider.kind()),
                        normal: plane.normal.clone(),
                        gap,
                        on: (center, frame.clone(), offset),
                        other: None,
                    });
                }
            }
            Against::Body(other, collider) => {
                let Collider::Sphere { center: c1, radius: r1 } = &self.collider else {
                    return Err(Error::InvalidElement {
                        element: "contact",
                        why: "between bodies, the first collider must be a sphere",
                        value: self.collider.kind().into(),
                    });
                };
                let other_frame = sys.frame(*other)?;
                // The other side's nearest point: a sphere's centre, or the capsule axis's point
                // nearest c1; `base` is a point of that body the load acts at.
                let (base, to_nearest, r2) = match collider {
                    Collider::Sphere { center, radius } => (center.clone(), Vector::zero(), radius.clone()),
                    Collider::Capsule { a, b, radius } => {
                        let ab = b.pos_from(a)?;
                        let s = clamp01(&(c1.pos_from(a)?.dot(&ab)? / ab.dot(&ab)?));
                        (a.clone(), ab.scale(&s), radius.clone())
                    }
                    Collider::Box { .. } => {
                        return Err(Error::InvalidElement {
                            element: "contact",
                            why: "a box touches only the ground plane",
                            value: "box".into(),
                        });
                    }
                };
                let between = c1.pos_from(&base)? - to_nearest.clone();
                let distance = between.magnitude()?;
                let normal = between.scale(&(Expr::one() / &distance));
                let gap = &distance - r1 - &r2;
                // The contact point on sphere 1's surface, from c1 and from the other body's base.
                let offset = normal.scale(&-r1);
                let other_offset = to_nearest + normal.scale(&(&distance - r1));
                out.push(PointPair {
                    name: format!("sphere-{}", collider.kind()),
                    normal,
                    gap,
                    on: (c1.clone(), frame.clone(), offset),
                    other: Some((base, other_frame, other_offset)),
                });
            }
        }
        Ok(out)
    }
}

/// One point of contact: the body's point and frame and the contact point's offset from that point,
/// the same for the other body (none for the ground).
struct PointPair {
    name: String,
    normal: Vector,
    gap: Expr,
    on: (Point, Frame, Vector),
    other: Option<(Point, Frame, Vector)>,
}

/// The velocity, in the ground's frame, of the material point of a body at `offset` from `point`.
fn material_velocity(n: &Frame, (point, frame, offset): &(Point, Frame, Vector)) -> Result<Vector, Error> {
    Ok(point.vel(n)? + frame.ang_vel_in(n)?.cross(offset)?)
}

impl ForceElement for Contact {
    fn apply(&self, sys: &System) -> Result<Applied, Error> {
        let el = "contact";
        self.collider.check(el)?;
        if let Against::Body(other, c) = &self.against {
            c.check(el)?;
            if *other == self.body {
                return Err(Error::InvalidElement {
                    element: "contact",
                    why: "a body cannot touch itself",
                    value: format!("{other:?}"),
                });
            }
        }
        self.normal.check(el)?;
        if let Some(f) = &self.friction {
            f.check(el)?;
        }
        let n = sys.newtonian().clone();
        let mut applied = Applied::default();
        for pair in self.pairs(sys)? {
            let d = ramp(&-&pair.gap);
            let rate = d.dt();
            let fn_ = self.normal.magnitude(&d, &rate);
            let mut force = pair.normal.scale(&fn_);
            if let Some(friction) = &self.friction {
                let mut v = material_velocity(&n, &pair.on)?;
                if let Some(other) = &pair.other {
                    v = v - material_velocity(&n, other)?;
                }
                let slip = v.clone() - pair.normal.scale(&v.dot(&pair.normal)?);
                force = force + friction.force(&fn_, &slip)?;
            }
            let (point, frame, offset) = &pair.on;
            applied.loads.push(Load::force(point, force.clone()));
            let couple = offset.cross(&force)?;
            if !couple.is_zero() {
                applied.loads.push(Load::torque(frame, couple));
            }
            if let Some((point, frame, offset)) = &pair.other {
                let reaction = force.scale(&Expr::int(-1));
                applied.loads.push(Load::force(point, reaction.clone()));
                let couple = offset.cross(&reaction)?;
                if !couple.is_zero() {
                    applied.loads.push(Load::torque(frame, couple));
                }
            }
            applied.gaps.push((pair.name, pair.gap));
        }
        Ok(applied)
    }
}
