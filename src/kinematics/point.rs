//! Points: located from a parent point by a position vector; velocity and acceleration in any frame, by
//! definition, by the two-point and one-point theorems, or as set explicitly.

use super::frame::{Frame, lock};
use super::vector::Vector;
use crate::Error;
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

struct PointData {
    id: u64,
    name: String,
    parent: Option<(Point, Vector)>,
    fixed_in: Vec<Frame>,
    velocities: Vec<(Frame, Vector)>,
    accelerations: Vec<(Frame, Vector)>,
    /// Velocities already found, keyed weakly by frame (an entry dies with its frame).
    vel_cache: Mutex<Vec<(std::sync::Weak<super::frame::FrameData>, Vector)>>,
}

/// A point. Immutable once made: its parent point and position from it, the frames it is fixed in, and
/// any velocities or accelerations set explicitly.
///
/// ```
/// use symdyn::kinematics::{Frame, Point};
/// use symdyn::symbolic::Symbol;
/// let (x, theta, l) = (Symbol::coordinate("x"), Symbol::coordinate("theta"), Symbol::constant("L"));
/// let n = Frame::newtonian("N");
/// let b = n.orient_axis("B", &-n.z(), &theta.expr()).unwrap();
/// let no = Point::fixed_in("No", &n);
/// let a = no.locate("A", n.x() * x.expr());
/// let bcm = a.locate("Bcm", b.y() * l.expr());
/// assert_eq!(bcm.pos_from(&no).unwrap().to_string(), "x n_x + L b_y");
/// assert_eq!(bcm.vel(&n).unwrap().to_string(), "x' n_x + L*theta' b_x");
/// ```
#[derive(Clone)]
pub struct Point(Arc<PointData>);

static NEXT_POINT_ID: AtomicU64 = AtomicU64::new(1);

/// Builds a point with any combination of parent, fixed frames and explicit velocities.
#[must_use = "a builder does nothing until `build` is called"]
pub struct PointBuilder {
    name: String,
    parent: Option<(Point, Vector)>,
    fixed_in: Vec<Frame>,
    velocities: Vec<(Frame, Vector)>,
    accelerations: Vec<(Frame, Vector)>,
}

impl PointBuilder {
    /// Locates the point from `parent` by `offset` (the position of the new point from `parent`).
    pub fn from(mut self, parent: &Point, offset: Vector) -> PointBuilder {
        self.parent = Some((parent.clone(), offset));
        self
    }
    /// Declares the point fixed in `frame` (its velocity there is zero).
    pub fn fixed_in(mut self, frame: &Frame) -> PointBuilder {
        self.fixed_in.push(frame.clone());
        self
    }
    /// Sets the point's velocity in `frame`.
    pub fn velocity(mut self, frame: &Frame, v: Vector) -> PointBuilder {
        self.velocities.push((frame.clone(), v));
        self
    }
    /// Sets the point's acceleration in `frame`.
    pub fn acceleration(mut self, frame: &Frame, a: Vector) -> PointBuilder {
        self.accelerations.push((frame.clone(), a));
        self
    }
    /// The point.
    pub fn build(self) -> Point {
        Point(Arc::new(PointData {
            id: NEXT_POINT_ID.fetch_add(1, Ordering::Relaxed),
            name: self.name,
            parent: self.parent,
            fixed_in: self.fixed_in,
            velocities: self.velocities,
            accelerations: self.accelerations,
            vel_cache: Mutex::new(Vec::new()),
        }))
    }
}

impl Point {
    /// A builder for a point named `name`.
    pub fn builder(name: impl Into<String>) -> PointBuilder {
        PointBuilder {
            name: name.into(),
            parent: None,
            fixed_in: Vec::new(),
            velocities: Vec::new(),
            accelerations: Vec::new(),
        }
    }

    /// A root point about which nothing is known.
    pub fn new(name: impl Into<String>) -> Point {
        Point::builder(name).build()
    }

    /// A root point fixed in `frame` (e.g. the Newtonian origin `No`).
    pub fn fixed_in(name: impl Into<String>, frame: &Frame) -> Point {
        Point::builder(name).fixed_in(frame).build()
    }

    /// A new point at `offset` from this one.
    pub fn locate(&self, name: impl Into<String>, offset: Vector) -> Point {
        Point::builder(name).from(self, offset).build()
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.0.name
    }

    /// A unique id.
    pub fn id(&self) -> u64 {
        self.0.id
    }

    /// The velocity set explicitly in `frame`, if one was.
    pub(crate) fn explicit_vel(&self, frame: &Frame) -> Option<&Vector> {
        self.0.velocities.iter().find(|(f, _)| f == frame).map(|(_, v)| v)
    }

    /// Whether the point was declared fixed in `frame`.
    pub(crate) fn is_fixed_in(&self, frame: &Frame) -> bool {
        self.0.fixed_in.contains(frame)
    }

    /// The parent point and the position from it.
    pub fn parent(&self) -> Option<(&Point, &Vector)> {
        self.0.parent.as_ref().map(|(p, v)| (p, v))
    }

    fn chain(&self) -> Vec<Point> {
        let mut v = vec![self.clone()];
        let mut cur = self.clone();
        while let Some((p, _)) = cur.parent() {
            let p = p.clone();
            v.push(p.clone());
            cur = p;
        }
        v
    }

    /// The position vector of this point from `other`.
    ///
    /// # Errors
    /// [`Error::PointsNotConnected`] when the points share no chain of positions.
    pub fn pos_from(&self, other: &Point) -> Result<Vector, Error> {
        let mine = self.chain();
        let theirs = other.chain();
        for (j, q) in theirs.iter().enumerate() {
            if let Some(i) = mine.iter().position(|p| p == q) {
                let up: Vector = mine[..i].iter().rev().map(|p| p.parent().expect("below common").1.clone()).sum();
                let down: Vector = theirs[..j].iter().rev().map(|p| p.parent().expect("below common").1.clone()).sum();
                return Ok(&up - &down);
            }
        }
        Err(Error::PointsNotConnected { a: self.name().into(), b: other.name().into() })
    }

    /// The velocity in `frame`: as set explicitly, zero where the point is fixed, or else the parent's
    /// velocity plus the time derivative in `frame` of the position from the parent (the definition,
    /// applied link by link).
    ///
    /// # Errors
    /// [`Error::VelocityUnknown`] naming the point and frame when neither the point nor a point it is
    /// located from has a known velocity there.
    pub fn vel(&self, frame: &Frame) -> Result<Vector, Error> {
        if let Some((_, v)) = self.0.velocities.iter().find(|(f, _)| f == frame) {
            return Ok(v.clone());
        }
        if self.0.fixed_in.contains(frame) {
            return Ok(Vector::zero());
        }
        if let Some((_, v)) = lock(&self.0.vel_cache).iter().find(|(w, _)| frame.is(w)) {
            return Ok(v.clone());
        }
        let v = match &self.0.parent {
            Some((p, r)) => match p.vel(frame) {
                Ok(vp) => &vp + &r.dt(frame)?,
                Err(Error::VelocityUnknown { .. }) => {
                    return Err(Error::VelocityUnknown { point: self.name().into(), frame: frame.name().into() });
                }
                Err(e) => return Err(e),
            },
            None => return Err(Error::VelocityUnknown { point: self.name().into(), frame: frame.name().into() }),
        };
        {
            let mut c = lock(&self.0.vel_cache);
            c.retain(|(w, _)| w.strong_count() > 0);
            c.push((frame.weak(), v.clone()));
        }
        Ok(v)
    }

    /// The acceleration in `frame`: as set explicitly, or the time derivative in `frame` of the velocity.
    ///
    /// # Errors
    /// As for [`Point::vel`].
    pub fn acc(&self, frame: &Frame) -> Result<Vector, Error> {
        if let Some((_, a)) = self.0.accelerations.iter().find(|(f, _)| f == frame) {
            return Ok(a.clone());
        }
        self.vel(frame)?.dt(frame)
    }

    fn check_fixed(&self, other: &Point, body: &Frame) -> Result<Vector, Error> {
        let r = self.pos_from(other)?;
        if !vanishes(&r.dt(body)?, body)? {
            return Err(Error::NotFixedInFrame {
                point: self.name().into(),
                other: other.name().into(),
                frame: body.name().into(),
            });
        }
        Ok(r)
    }

    /// The two-point theorem for this point and `other`, both fixed in `body`:
    /// `^F v^P = ^F v^O + ^F w^B x r^{P/O}`.
    ///
    /// # Errors
    /// [`Error::NotFixedInFrame`] when `r^{P/O}` changes in `body`; the errors of [`Point::vel`].
    pub fn v2pt(&self, other: &Point, frame: &Frame, body: &Frame) -> Result<Vector, Error> {
        let r = self.check_fixed(other, body)?;
        Ok(&other.vel(frame)? + &body.ang_vel_in(frame)?.cross(&r)?)
    }

    /// The two-point theorem for accelerations:
    /// `^F a^P = ^F a^O + ^F alpha^B x r + ^F w^B x (^F w^B x r)`.
    ///
    /// # Errors
    /// As for [`Point::v2pt`].
    pub fn a2pt(&self, other: &Point, frame: &Frame, body: &Frame) -> Result<Vector, Error> {
        let r = self.check_fixed(other, body)?;
        let w = body.ang_vel_in(frame)?;
        let alpha = body.ang_acc_in(frame)?;
        Ok(&(&other.acc(frame)? + &alpha.cross(&r)?) + &w.cross(&w.cross(&r)?)?)
    }

    /// The one-point theorem for this point moving on `body`, with `other` fixed in `body`:
    /// `^F v^P = ^B v^P + ^F v^O + ^F w^B x r^{P/O}`, where `^B v^P` is the derivative in `body` of `r`.
    ///
    /// # Errors
    /// [`Error::NotFixedInFrame`] when `other` moves in `body`; the errors of [`Point::vel`].
    pub fn v1pt(&self, other: &Point, frame: &Frame, body: &Frame) -> Result<Vector, Error> {
        if !vanishes(&other.vel(body)?, body)? {
            return Err(Error::NotFixedInFrame {
                point: other.name().into(),
                other: other.name().into(),
                frame: body.name().into(),
            });
        }
        let r = self.pos_from(other)?;
        let v_rel = r.dt(body)?;
        Ok(&(&v_rel + &other.vel(frame)?) + &body.ang_vel_in(frame)?.cross(&r)?)
    }
}

/// Whether a vector is identically zero: its components in `frame`, evaluated at three generic points
/// (every symbol and derivative bound to a different value in [0.3, 1.7]), are zero to rounding. An
/// analytic function that is not identically zero vanishes at such points with probability zero, and the
/// test costs one evaluation where trigonometric reduction of a large expression took seconds; when a
/// component cannot be evaluated (an undefined part), the symbolic reduction decides.
fn vanishes(v: &crate::kinematics::Vector, frame: &Frame) -> Result<bool, Error> {
    if v.is_zero() {
        return Ok(true);
    }
    let c = v.components_in(frame)?;
    let leaves = crate::symbolic::free_symbols_many(&c);
    let ev = crate::symbolic::Evaluator::new(&c);
    for k in 0..3u64 {
        let mut b = crate::symbolic::Bindings::new();
        for (i, leaf) in leaves.iter().enumerate() {
            let h =
                (i as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(k.wrapping_mul(0xbf58_476d_1ce4_e5b9));
            let _ = b.set_leaf(leaf, 0.3 + 1.4 * ((h >> 11) as f64 / (1u64 << 53) as f64));
        }
        match ev.eval(&b) {
            Ok(vals) => {
                if vals.iter().any(|x| x.abs() > 1e-9) {
                    return Ok(false);
                }
            }
            Err(_) => return Ok(v.trig_reduce()?.is_zero()),
        }
    }
    Ok(true)
}

impl PartialEq for Point {
    fn eq(&self, other: &Point) -> bool {
        self.0.id == other.0.id
    }
}
impl Eq for Point {}
impl std::hash::Hash for Point {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.0.id.hash(h)
    }
}
impl fmt::Debug for Point {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Point({})", self.0.name)
    }
}
impl fmt::Display for Point {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0.name)
    }
}
