//! Pathways: the geometry a force element acts along. A pathway knows its length, its extension
//! velocity and the loads that a force along it applies, to its ends and to any obstacle between.
//!
//! Sign convention (sympy's): a positive force along a pathway pushes its ends apart (expansile); a
//! spring stretched past its free length pulls them together with a negative force `-k (L - L0)`. The
//! power a force `F` puts into the system is `F L'`.

use super::elements::positive;
use crate::Error;
use crate::dynamics::Load;
use crate::kinematics::{Point, Vector};
use crate::symbolic::{Evaluator, Expr};

/// What a force element acts along.
///
/// ```
/// use symdyn::kinematics::{Frame, Point};
/// use symdyn::symbolic::Symbol;
/// use symdyn::system::Pathway;
/// let x = Symbol::coordinate("x");
/// let n = Frame::newtonian("N");
/// let o = Point::fixed_in("O", &n);
/// let p = o.locate("P", n.x() * x.expr());
/// let path = Pathway::linear(&o, &p)?;
/// // d/dt sqrt(x^2)
/// assert_eq!(path.extension_velocity()?.to_string(), "x*x'/sqrt(x^2)");
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub enum Pathway {
    /// The straight line between two points.
    Linear {
        /// One end.
        a: Point,
        /// The other end.
        b: Point,
    },
    /// Straight segments through a chain of points (the inner ones are frictionless obstacles: eyelets,
    /// pulleys of no radius).
    ObstacleSet {
        /// The points, end to end.
        points: Vec<Point>,
    },
    /// The shortest path over a sphere between two points on its surface (a great circle).
    Sphere {
        /// One end, on the surface.
        a: Point,
        /// The other end, on the surface.
        b: Point,
        /// The sphere's centre (the obstacle's point, which takes the reaction).
        center: Point,
        /// The radius.
        radius: Expr,
    },
    /// The shortest path over a cylinder between two points on its surface (a helix), wound right-handed
    /// about the axis from `a` to `b`.
    Cylinder {
        /// One end, on the surface.
        a: Point,
        /// The other end, on the surface.
        b: Point,
        /// A point on the cylinder's axis (which takes the reaction).
        center: Point,
        /// The axis direction (fixed in the cylinder's body; normalized here).
        axis: Vector,
        /// The radius.
        radius: Expr,
    },
}

/// Refuses an end off a wrapping surface: `residual` (its squared distance from the surface's
/// axis or centre less the squared radius) must vanish identically, or at least at two generic points
/// of its leaves where simplification cannot show it (a geodesic between points off the surface has
/// no meaning: the length came out as if they were on it).
fn on_surface(element: &'static str, end: &Point, residual: &Expr, radius: &Expr) -> Result<(), Error> {
    if residual.is_equivalent(&Expr::zero())? {
        return Ok(());
    }
    let r2 = radius.powi(2);
    let ev = Evaluator::new(&[residual.clone(), r2]);
    let mut out = [0.0; 2];
    for shift in [0.0, 0.29] {
        let values = ev.generic_point(shift);
        ev.eval_leaves(&values, &mut out)?;
        if out[0].is_nan() || out[0].abs() > 1e-9 * out[1].abs().max(f64::MIN_POSITIVE) {
            return Err(Error::InvalidElement {
                element,
                why: "each end must lie on the surface (its distance from the centre or axis equal to the radius)",
                value: end.name().to_string(),
            });
        }
    }
    Ok(())
}

fn distinct(what: &'static str, a: &Point, b: &Point) -> Result<(), Error> {
    if a == b || b.pos_from(a).is_ok_and(|r| r.is_zero()) {
        return Err(Error::ZeroLengthPathway { what, a: a.name().into(), b: b.name().into() });
    }
    Ok(())
}

impl Pathway {
    /// The straight line from `a` to `b`.
    ///
    /// # Errors
    /// [`Error::ZeroLengthPathway`] when the points coincide.
    pub fn linear(a: &Point, b: &Point) -> Result<Pathway, Error> {
        distinct("linear", a, b)?;
        Ok(Pathway::Linear { a: a.clone(), b: b.clone() })
    }
    /// Segments through `points`, end to end.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for fewer than two points; [`Error::ZeroLengthPathway`] when two
    /// consecutive points coincide.
    pub fn obstacle_set(points: &[Point]) -> Result<Pathway, Error> {
        if points.len() < 2 {
            return Err(Error::LengthMismatch {
                what: "obstacle-set points (at least)",
                expected: 2,
                got: points.len(),
            });
        }
        for w in points.windows(2) {
            distinct("obstacle set", &w[0], &w[1])?;
        }
        Ok(Pathway::ObstacleSet { points: points.to_vec() })
    }
    /// Over a sphere of `radius` centred at `center`, from `a` to `b` (both on its surface).
    ///
    /// # Errors
    /// [`Error::ZeroLengthPathway`] when the ends coincide; [`Error::InvalidElement`] for a radius that
    /// is a number not positive, or for an end off the surface.
    pub fn sphere(a: &Point, b: &Point, center: &Point, radius: impl Into<Expr>) -> Result<Pathway, Error> {
        let radius = radius.into();
        distinct("over a sphere", a, b)?;
        positive("sphere pathway", "the radius must be positive", &radius)?;
        for end in [a, b] {
            let r = end.pos_from(center)?;
            on_surface("sphere pathway", end, &(r.dot(&r)? - radius.powi(2)), &radius)?;
        }
        Ok(Pathway::Sphere { a: a.clone(), b: b.clone(), center: center.clone(), radius })
    }
    /// Over a cylinder of `radius` about `axis` through `center`, from `a` to `b` (both on its surface).
    ///
    /// # Errors
    /// As for [`Pathway::sphere`]; [`Error::ZeroVector`] for a zero axis.
    pub fn cylinder(
        a: &Point,
        b: &Point,
        center: &Point,
        axis: &Vector,
        radius: impl Into<Expr>,
    ) -> Result<Pathway, Error> {
        let radius = radius.into();
        distinct("over a cylinder", a, b)?;
        positive("cylinder pathway", "the radius must be positive", &radius)?;
        if axis.is_zero() {
            return Err(Error::ZeroVector { what: "the axis of a cylinder pathway".into() });
        }
        let axis = axis.normalize()?;
        for end in [a, b] {
            let r = end.pos_from(center)?;
            let along = r.dot(&axis)?;
            on_surface("cylinder pathway", end, &(r.dot(&r)? - along.powi(2) - radius.powi(2)), &radius)?;
        }
        Ok(Pathway::Cylinder { a: a.clone(), b: b.clone(), center: center.clone(), axis, radius })
    }

    /// The pathway's length.
    ///
    /// # Errors
    /// [`Error::PointsNotConnected`] for points with no chain of positions between them.
    pub fn length(&self) -> Result<Expr, Error> {
        match self {
            Pathway::Linear { a, b } => b.pos_from(a)?.magnitude(),
            Pathway::ObstacleSet { points } => {
                let parts =
                    points.windows(2).map(|w| w[1].pos_from(&w[0])?.magnitude()).collect::<Result<Vec<_>, _>>()?;
                Ok(Expr::sum(&parts))
            }
            Pathway::Sphere { a, b, center, radius } => Ok(radius * sphere_angle(a, b, center)?),
            Pathway::Cylinder { a, b, center, axis, radius } => {
                let h = cylinder_geometry(a, b, center, axis)?;
                Ok((radius.powi(2) * h.angle.powi(2) + h.rise.powi(2)).sqrt())
            }
        }
    }

    /// Points along the pathway, end to end, for drawing it as a polyline: its own points for straight
    /// segments; `segments` pieces over a wrapping surface (the great circle over a sphere, taken
    /// through normalized chords; the helix over a cylinder, exactly).
    ///
    /// ```
    /// use symdyn::kinematics::{Frame, Point};
    /// use symdyn::symbolic::Expr;
    /// use symdyn::system::Pathway;
    /// let n = Frame::newtonian("N");
    /// let c = Point::fixed_in("C", &n);
    /// let two = Expr::float(2.0);
    /// let (a, b) = (c.locate("A", n.x() * two.clone()), c.locate("B", n.y() * two.clone()));
    /// let points = Pathway::sphere(&a, &b, &c, two)?.polyline(4)?;
    /// assert_eq!(points.len(), 5);
    /// // Every point is on the sphere, the middle one half way round.
    /// for p in &points {
    ///     let r = p.pos_from(&c)?.magnitude()?.eval(&Default::default())?;
    ///     assert!((r - 2.0).abs() < 1e-12);
    /// }
    /// let mid = points[2].pos_from(&c)?;
    /// let x = mid.dot(&n.x())?.eval(&Default::default())?;
    /// assert!((x - 2f64.sqrt()).abs() < 1e-12);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::PointsNotConnected`] for points with no chain of positions between them;
    /// [`Error::InvalidOption`] for no segments.
    pub fn polyline(&self, segments: usize) -> Result<Vec<Point>, Error> {
        if segments == 0 {
            return Err(Error::InvalidOption { what: "a pathway drawn in 0 segments".into() });
        }
        let fraction = |k: usize| Expr::float(k as f64 / segments as f64);
        match self {
            Pathway::Linear { a, b } => Ok(vec![a.clone(), b.clone()]),
            Pathway::ObstacleSet { points } => Ok(points.clone()),
            Pathway::Sphere { a, b, center, radius } => {
                let (r1, r2) = (a.pos_from(center)?, b.pos_from(center)?);
                let mut out = vec![a.clone()];
                for k in 1..segments {
                    let s = fraction(k);
                    let chord = &r1.scale(&(Expr::one() - &s)) + &r2.scale(&s);
                    let to = chord.scale(&(radius / chord.magnitude()?));
                    out.push(center.locate(format!("{}~{}({k})", a.name(), b.name()), to));
                }
                out.push(b.clone());
                Ok(out)
            }
            Pathway::Cylinder { a, b, center, axis, radius: _ } => {
                let h = cylinder_geometry(a, b, center, axis)?;
                let h1 = a.pos_from(center)?.dot(axis)?;
                let across = axis.cross(&h.p1)?;
                let mut out = vec![a.clone()];
                for k in 1..segments {
                    let s = fraction(k);
                    let phi = &h.angle * &s;
                    let to =
                        &(&h.p1.scale(&phi.cos()) + &across.scale(&phi.sin())) + &axis.scale(&(&h1 + &h.rise * &s));
                    out.push(center.locate(format!("{}~{}({k})", a.name(), b.name()), to));
                }
                out.push(b.clone());
                Ok(out)
            }
        }
    }

    /// The rate of change of the length, `L'` (in the coordinates and their rates; a model rewrites the
    /// rates in its speeds).
    ///
    /// # Errors
    /// As for [`Pathway::length`].
    pub fn extension_velocity(&self) -> Result<Expr, Error> {
        Ok(self.length()?.dt())
    }

    /// The loads of a force `force` along the pathway (positive pushes the ends apart): on the ends,
    /// and on every obstacle the path bends over.
    ///
    /// # Errors
    /// As for [`Pathway::length`].
    pub fn loads(&self, force: &Expr) -> Result<Vec<Load>, Error> {
        self.loads_with(force, None)
    }

    /// [`Pathway::loads`], with the length when the caller has found it already.
    pub(crate) fn loads_with(&self, force: &Expr, length: Option<&Expr>) -> Result<Vec<Load>, Error> {
        let mut out = Vec::new();
        match self {
            Pathway::Linear { a, b } => segment(a, b, force, length, &mut out)?,
            Pathway::ObstacleSet { points } => {
                for w in points.windows(2) {
                    segment(&w[0], &w[1], force, None, &mut out)?;
                }
            }
            Pathway::Sphere { a, b, center, radius } => {
                let (r1, r2) = (a.pos_from(center)?, b.pos_from(center)?);
                let r2sq = radius.powi(2);
                let cos = r1.dot(&r2)? / &r2sq;
                let sin = r1.cross(&r2)?.magnitude()? / &r2sq;
                // The great circle's tangents at the ends, each pointing along the path to the other end.
                let scale = (radius * &sin).powi(-1);
                let t1 = (&r2 - &r1.scale(&cos)).scale(&scale);
                let t2 = (&r1 - &r2.scale(&cos)).scale(&scale);
                ends(a, b, center, &t1, &t2, force, &mut out);
            }
            Pathway::Cylinder { a, b, center, axis, radius } => {
                let h = cylinder_geometry(a, b, center, axis)?;
                let len = match length {
                    Some(l) => l.clone(),
                    None => self.length()?,
                };
                let inv = len.powi(-1);
                let e1 = axis.cross(&h.p1)?.scale(&radius.powi(-1));
                let e2 = axis.cross(&h.p2)?.scale(&radius.powi(-1));
                let wrap = radius * &h.angle;
                let t1 = (&e1.scale(&wrap) + &axis.scale(&h.rise)).scale(&inv);
                let t2 = -(&e2.scale(&wrap) + &axis.scale(&h.rise)).scale(&inv);
                ends(a, b, center, &t1, &t2, force, &mut out);
            }
        }
        Ok(out)
    }
}

/// `F e` on `b`, `-F e` on `a`, `e` the unit vector from `a` to `b` (of the given length, if known).
fn segment(a: &Point, b: &Point, force: &Expr, length: Option<&Expr>, out: &mut Vec<Load>) -> Result<(), Error> {
    let r = b.pos_from(a)?;
    let len = match length {
        Some(l) => l.clone(),
        None => r.magnitude()?,
    };
    let e = r.scale(&len.powi(-1));
    out.push(Load::force(b, e.scale(force)));
    out.push(Load::force(a, e.scale(&-force)));
    Ok(())
}

/// Forces `-F t1` at `a`, `-F t2` at `b`, and their balance `F (t1 + t2)` on the obstacle.
fn ends(a: &Point, b: &Point, center: &Point, t1: &Vector, t2: &Vector, force: &Expr, out: &mut Vec<Load>) {
    out.push(Load::force(a, t1.scale(&-force)));
    out.push(Load::force(b, t2.scale(&-force)));
    out.push(Load::force(center, (t1 + t2).scale(force)));
}

/// The angle at the centre between the ends: `atan2(|r1 x r2|, r1 . r2)`.
fn sphere_angle(a: &Point, b: &Point, center: &Point) -> Result<Expr, Error> {
    let (r1, r2) = (a.pos_from(center)?, b.pos_from(center)?);
    Ok(r1.cross(&r2)?.magnitude()?.atan2(&r1.dot(&r2)?))
}

struct Helix {
    /// The ends' positions from the axis, across it.
    p1: Vector,
    p2: Vector,
    /// The angle wound about the axis from `a` to `b`, in [0, 2 pi).
    angle: Expr,
    /// The distance along the axis from `a` to `b`.
    rise: Expr,
}

fn cylinder_geometry(a: &Point, b: &Point, center: &Point, axis: &Vector) -> Result<Helix, Error> {
    let (r1, r2) = (a.pos_from(center)?, b.pos_from(center)?);
    let (h1, h2) = (r1.dot(axis)?, r2.dot(axis)?);
    let p1 = &r1 - &axis.scale(&h1);
    let p2 = &r2 - &axis.scale(&h2);
    let cos = p1.dot(&p2)?;
    let sin = p1.cross(&p2)?.dot(axis)?;
    // pi - atan2(s, -c) is the angle right-handed about the axis, in [0, 2 pi) (sympy's choice: ends
    // at the same angle wind not at all).
    let angle = Expr::float(std::f64::consts::PI) - sin.atan2(&-&cos);
    Ok(Helix { p1, p2, angle, rise: h2 - h1 })
}
