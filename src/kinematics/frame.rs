//! Reference frames: orientation relative to a parent, direction cosine matrices between any two frames
//! that share a path, angular velocity and angular acceleration.
//!
//! A frame is immutable once made: it knows its parent, how it is oriented relative to it, and its angular
//! velocity in it. Paths between frames go through parents. Direction cosine matrices follow the chapter's
//! convention: `dcm(b, n)` is `^bR^n`, whose row `i` holds `b_i` expressed in `n_x, n_y, n_z`.
//! Consecutive simple rotations about one shared axis compose into one rotation by the sum of the angles,
//! so a planar chain gives `cos(q1 + q2)`, never products of products.

use super::vector::{Vector, mat_vec};
use crate::Error;
use crate::symbolic::{Expr, dt_many};
use nalgebra::Matrix3;
use std::fmt;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// A 3x3 matrix of expressions.
pub type Mat3 = Matrix3<Expr>;

/// How a child frame is oriented relative to its parent.
#[derive(Clone, Debug)]
pub enum Orientation {
    /// A simple rotation by `angle` about `axis`, a unit vector fixed in both frames (either sense:
    /// the chapter's theta about `-n_z` is `axis = -n.z()`, `angle = theta`).
    Axis {
        /// The axis (expressible in the parent frame).
        axis: Vector,
        /// The rotation angle, right-handed about `axis`.
        angle: Expr,
    },
    /// Three successive rotations about axes fixed in the rotating frame (`sequence` holds axis indices
    /// 0, 1, 2 for x, y, z; e.g. `[2, 1, 0]` is the 3-2-1 sequence).
    BodyFixed {
        /// Axis indices.
        sequence: [usize; 3],
        /// The three angles, in order.
        angles: [Expr; 3],
    },
    /// Three successive rotations about axes fixed in the parent frame.
    SpaceFixed {
        /// Axis indices.
        sequence: [usize; 3],
        /// The three angles, in order.
        angles: [Expr; 3],
    },
    /// A given direction cosine matrix `^childR^parent` (row `i`: the child's `i`-th unit vector in the
    /// parent's).
    Dcm(Mat3),
    /// Euler parameters `(q0, q1, q2, q3)` (a unit quaternion, scalar first) of the rotation taking the
    /// parent's unit vectors to the child's.
    Quaternion([Expr; 4]),
}

#[derive(Clone, Debug)]
enum Rotation {
    /// About an axis with these components (the same in parent and child), by an angle.
    Axis([Expr; 3], Expr),
    General,
}

struct Link {
    parent: Frame,
    rotation: Rotation,
    /// `^childR^parent`.
    dcm: Mat3,
    /// The angular velocity of the child in the parent.
    ang_vel: AngularVelocity,
}

/// An angular velocity given for a new frame instead of the one derived from its orientation.
#[derive(Clone, Debug)]
pub enum AngularVelocity {
    /// Measure numbers along the new frame's own unit vectors (e.g. generalized speeds `u1, u2, u3`).
    InChild([Expr; 3]),
    /// A vector in frames that already exist.
    Vector(Vector),
}

impl Link {
    fn ang_vel(&self, child: &Frame) -> Vector {
        match &self.ang_vel {
            AngularVelocity::InChild(w) => Vector::new(child, w.clone()),
            AngularVelocity::Vector(v) => v.clone(),
        }
    }
}

pub(crate) struct FrameData {
    id: u64,
    name: String,
    units: [String; 3],
    latex_units: [String; 3],
    link: Option<Link>,
    /// DCMs to other frames already computed, keyed weakly by the other frame: an entry dies with it
    /// (pruned on the next insertion), and a weak key makes no cycle.
    dcm_cache: Mutex<Vec<(std::sync::Weak<FrameData>, Arc<Mat3>)>>,
}

/// A reference frame with right-handed orthogonal unit vectors `x`, `y`, `z` fixed in it.
///
/// ```
/// use symdyn::kinematics::Frame;
/// use symdyn::symbolic::Symbol;
/// let theta = Symbol::coordinate("theta");
/// let n = Frame::newtonian("N");
/// let b = n.orient_axis("B", &-n.z(), &theta.expr()).unwrap();
/// assert_eq!(b.ang_vel_in(&n).unwrap().to_string(), "-theta' b_z");
/// assert_eq!(b.x().dot(&n.y()).unwrap().to_string(), "-sin(theta)");
/// ```
#[derive(Clone)]
pub struct Frame(Arc<FrameData>);

static NEXT_FRAME_ID: AtomicU64 = AtomicU64::new(1);

fn unit_names(name: &str) -> ([String; 3], [String; 3]) {
    let lower = name.to_lowercase();
    let plain = ["x", "y", "z"].map(|a| format!("{lower}_{a}"));
    let latex = ["x", "y", "z"].map(|a| match lower.split_once('_') {
        Some((base, sub)) => format!("\\hat{{{base}}}_{{{sub},{a}}}"),
        None => format!("\\hat{{{lower}}}_{a}"),
    });
    (plain, latex)
}

/// `^childR^parent` for a right-handed rotation by `angle` about the unit axis `l` (components fixed in
/// both frames): `cos(a) I + (1 - cos(a)) l l^T - sin(a) [l]x`.
pub(crate) fn axis_dcm(l: &[Expr; 3], angle: &Expr) -> Mat3 {
    let (c, s) = (angle.cos(), angle.sin());
    let one_c = Expr::one() - &c;
    Mat3::from_fn(|i, j| {
        let diag = if i == j { c.clone() } else { Expr::zero() };
        // [l]x has (i, j) entry eps_{i k j} l_k.
        let skew = match (i, j) {
            (0, 1) => -&l[2],
            (0, 2) => l[1].clone(),
            (1, 0) => l[2].clone(),
            (1, 2) => -&l[0],
            (2, 0) => -&l[1],
            (2, 1) => l[0].clone(),
            _ => Expr::zero(),
        };
        diag + &one_c * &l[i] * &l[j] - &s * skew
    })
}

fn unit(i: usize) -> [Expr; 3] {
    std::array::from_fn(|k| if k == i { Expr::one() } else { Expr::zero() })
}

/// `a * b`, skipping products with a zero factor.
pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    Mat3::from_fn(|i, j| {
        let parts: Vec<Expr> = (0..3)
            .filter(|k| !a[(i, *k)].is_zero() && !b[(*k, j)].is_zero())
            .map(|k| &a[(i, k)] * &b[(k, j)])
            .collect();
        Expr::sum(&parts)
    })
}

/// Parses a rotation sequence such as `"321"`, `"3-2-1"`, `"zyx"` or `"XYZ"` into axis indices.
///
/// # Errors
/// [`Error::InvalidRotationSequence`] unless it names three axes with no two consecutive alike.
pub fn parse_sequence(s: &str) -> Result<[usize; 3], Error> {
    let axes: Vec<usize> = s
        .chars()
        .filter(|c| *c != '-' && !c.is_whitespace())
        .map(|c| match c.to_ascii_lowercase() {
            '1' | 'x' => Some(0),
            '2' | 'y' => Some(1),
            '3' | 'z' => Some(2),
            _ => None,
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| Error::InvalidRotationSequence { given: s.to_string() })?;
    match axes[..] {
        [a, b, c] if a != b && b != c => Ok([a, b, c]),
        _ => Err(Error::InvalidRotationSequence { given: s.to_string() }),
    }
}

impl Frame {
    /// A root frame (a Newtonian frame, or any frame not yet related to another).
    pub fn newtonian(name: impl Into<String>) -> Frame {
        Frame::make(name.into(), None)
    }

    fn make(name: String, link: Option<Link>) -> Frame {
        let (units, latex_units) = unit_names(&name);
        Frame(Arc::new(FrameData {
            id: NEXT_FRAME_ID.fetch_add(1, Ordering::Relaxed),
            name,
            units,
            latex_units,
            link,
            dcm_cache: Mutex::new(Vec::new()),
        }))
    }

    /// A new frame oriented relative to `self`, with its angular velocity in `self` derived from the
    /// orientation.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when an axis vector cannot be expressed in `self`.
    pub fn orient(&self, name: impl Into<String>, orientation: Orientation) -> Result<Frame, Error> {
        self.orient_impl(name.into(), orientation, None)
    }

    /// A new frame oriented relative to `self` whose angular velocity in `self` is given (e.g. in terms of
    /// generalized speeds) instead of derived.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when an axis vector cannot be expressed in `self`.
    pub fn orient_with_ang_vel(
        &self,
        name: impl Into<String>,
        orientation: Orientation,
        ang_vel: AngularVelocity,
    ) -> Result<Frame, Error> {
        self.orient_impl(name.into(), orientation, Some(ang_vel))
    }

    /// A simple rotation by `angle` about `axis` (a unit vector fixed in both frames).
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when `axis` cannot be expressed in `self`.
    pub fn orient_axis(&self, name: impl Into<String>, axis: &Vector, angle: &Expr) -> Result<Frame, Error> {
        self.orient(name, Orientation::Axis { axis: axis.clone(), angle: angle.clone() })
    }

    /// A body-fixed three-angle sequence such as `"3-2-1"` or `"313"`.
    ///
    /// # Errors
    /// [`Error::InvalidRotationSequence`] for a bad sequence.
    pub fn orient_body_fixed(&self, name: impl Into<String>, seq: &str, angles: [Expr; 3]) -> Result<Frame, Error> {
        self.orient(name, Orientation::BodyFixed { sequence: parse_sequence(seq)?, angles })
    }

    /// A space-fixed three-angle sequence.
    ///
    /// # Errors
    /// [`Error::InvalidRotationSequence`] for a bad sequence.
    pub fn orient_space_fixed(&self, name: impl Into<String>, seq: &str, angles: [Expr; 3]) -> Result<Frame, Error> {
        self.orient(name, Orientation::SpaceFixed { sequence: parse_sequence(seq)?, angles })
    }

    fn orient_impl(
        &self,
        name: String,
        orientation: Orientation,
        given: Option<AngularVelocity>,
    ) -> Result<Frame, Error> {
        let (rotation, dcm, w): (Rotation, Mat3, [Expr; 3]) = match &orientation {
            Orientation::Axis { axis, angle } => {
                let l = unit_axis(axis.components_in(self)?, &name, self)?;
                let w = std::array::from_fn(|i| &l[i] * angle.dt());
                (Rotation::Axis(l.clone(), angle.clone()), axis_dcm(&l, angle), w)
            }
            Orientation::BodyFixed { sequence, angles } => body_fixed(sequence, angles),
            Orientation::SpaceFixed { sequence, angles } => {
                let seq = [sequence[2], sequence[1], sequence[0]];
                let a = [angles[2].clone(), angles[1].clone(), angles[0].clone()];
                body_fixed(&seq, &a)
            }
            Orientation::Dcm(m) => {
                check_orthonormal(m, &name)?;
                let w = ang_vel_from_dcm(m);
                (Rotation::General, m.clone(), w)
            }
            Orientation::Quaternion(q) => quaternion(&unit_quaternion(q, &name)?),
        };
        let ang_vel = given.unwrap_or(AngularVelocity::InChild(w));
        Ok(Frame::make(name, Some(Link { parent: self.clone(), rotation, dcm, ang_vel })))
    }

    /// The frame's name.
    pub fn name(&self) -> &str {
        &self.0.name
    }

    /// A unique id (creation order).
    pub fn id(&self) -> u64 {
        self.0.id
    }

    /// The parent frame, if any.
    pub fn parent(&self) -> Option<&Frame> {
        self.0.link.as_ref().map(|l| &l.parent)
    }

    /// The angular velocity of this frame in its parent (the link's own term of the addition theorem).
    pub(crate) fn link_ang_vel(&self) -> Option<Vector> {
        self.0.link.as_ref().map(|l| l.ang_vel(self))
    }

    /// The expressions of this frame's own link: its direction cosines in the parent and its angular
    /// velocity in it (nothing for a root frame).
    pub(crate) fn link_expressions(&self) -> Vec<Expr> {
        let Some(l) = &self.0.link else { return Vec::new() };
        let mut out: Vec<Expr> = l.dcm.iter().cloned().collect();
        for (_, c) in l.ang_vel(self).terms() {
            out.extend(c.iter().cloned());
        }
        out
    }

    /// The frames from this one up to the root, this one first.
    pub(crate) fn lineage(&self) -> Vec<Frame> {
        self.ancestors()
    }

    /// The plain-text name of unit vector `i` (`n_x`; `i` is taken modulo 3, as in [`Frame::unit`]).
    pub fn unit_name(&self, i: usize) -> &str {
        &self.0.units[i % 3]
    }

    /// The LaTeX name of unit vector `i` (`\hat{n}_x`; `i` modulo 3).
    pub fn unit_latex(&self, i: usize) -> &str {
        &self.0.latex_units[i % 3]
    }

    /// The unit vector `x` fixed in this frame.
    pub fn x(&self) -> Vector {
        Vector::new(self, unit(0))
    }
    /// The unit vector `y` fixed in this frame.
    pub fn y(&self) -> Vector {
        Vector::new(self, unit(1))
    }
    /// The unit vector `z` fixed in this frame.
    pub fn z(&self) -> Vector {
        Vector::new(self, unit(2))
    }
    /// Unit vector `i` (0, 1, 2 for x, y, z).
    pub fn unit(&self, i: usize) -> Vector {
        Vector::new(self, unit(i % 3))
    }

    fn ancestors(&self) -> Vec<Frame> {
        let mut v = vec![self.clone()];
        let mut cur = self.clone();
        while let Some(p) = cur.parent().cloned() {
            v.push(p.clone());
            cur = p;
        }
        v
    }

    /// The links from `self` up to (not including) the first common ancestor with `other`, and those
    /// from `other` up to it.
    fn paths(&self, other: &Frame) -> Result<(Vec<Frame>, Vec<Frame>), Error> {
        let mine = self.ancestors();
        let theirs = other.ancestors();
        for (j, f) in theirs.iter().enumerate() {
            if let Some(i) = mine.iter().position(|g| g == f) {
                return Ok((mine[..i].to_vec(), theirs[..j].to_vec()));
            }
        }
        Err(Error::FramesNotConnected { a: self.name().to_string(), b: other.name().to_string() })
    }

    /// The direction cosine matrix `^selfR^other` (row `i`: this frame's unit vector `i` in `other`'s).
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when the frames share no path.
    pub fn dcm(&self, other: &Frame) -> Result<Mat3, Error> {
        Ok((*self.dcm_shared(other)?).clone())
    }

    /// [`Frame::dcm`] without copying the matrix (the cached value itself).
    pub(crate) fn dcm_shared(&self, other: &Frame) -> Result<Arc<Mat3>, Error> {
        if self == other {
            return Ok(Arc::new(Mat3::identity()));
        }
        if let Some((_, m)) =
            lock(&self.0.dcm_cache).iter().find(|(w, _)| std::ptr::eq(w.as_ptr(), Arc::as_ptr(&other.0)))
        {
            return Ok(m.clone());
        }
        let (down, up) = self.paths(other)?;
        // Elementary rotations in the order they map `other`'s components to `self`'s: up from `other`
        // (transposed links, i.e. negated axis angles), then down to `self`.
        let mut steps: Vec<(Rotation, Mat3)> = Vec::new();
        for f in &up {
            let l = f.0.link.as_ref().expect("below the common ancestor");
            let r = match &l.rotation {
                Rotation::Axis(ax, a) => Rotation::Axis(ax.clone(), -a),
                Rotation::General => Rotation::General,
            };
            steps.push((r, l.dcm.transpose()));
        }
        for f in down.iter().rev() {
            let l = f.0.link.as_ref().expect("below the common ancestor");
            steps.push((l.rotation.clone(), l.dcm.clone()));
        }
        // Merge consecutive rotations about the same axis; a merged step's matrix is formed once, at the
        // end, from the summed angle (`None` marks one still to form).
        let mut merged: Vec<(Rotation, Option<Mat3>)> = Vec::new();
        for (r, m) in steps {
            if let (Some((Rotation::Axis(ax0, a0), m0)), Rotation::Axis(ax1, a1)) = (merged.last_mut(), &r)
                && ax0 == ax1
            {
                *a0 = &*a0 + a1;
                *m0 = None;
                continue;
            }
            merged.push((r, Some(m)));
        }
        let mut m = Mat3::identity();
        for (r, s) in merged {
            let s = match (s, r) {
                (Some(s), _) => s,
                (None, Rotation::Axis(ax, a)) => axis_dcm(&ax, &a),
                (None, Rotation::General) => unreachable!("only axis steps merge"),
            };
            m = mat_mul(&s, &m);
        }
        let m = Arc::new(m);
        self.remember(other, m.clone());
        other.remember(self, Arc::new(m.transpose()));
        Ok(m)
    }

    /// The angular velocity of this frame in `other`, by the addition theorem along the path.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when the frames share no path.
    pub fn ang_vel_in(&self, other: &Frame) -> Result<Vector, Error> {
        if self == other {
            return Ok(Vector::zero());
        }
        let (down, up) = self.paths(other)?;
        let mut w = Vector::zero();
        for f in &down {
            w = &w + &f.0.link.as_ref().expect("below the common ancestor").ang_vel(f);
        }
        for f in &up {
            w = &w - &f.0.link.as_ref().expect("below the common ancestor").ang_vel(f);
        }
        Ok(w)
    }

    /// The angular acceleration of this frame in `other`: the time derivative in `other` of the angular
    /// velocity (equal to the derivative in `self`).
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when the frames share no path.
    pub fn ang_acc_in(&self, other: &Frame) -> Result<Vector, Error> {
        self.ang_vel_in(other)?.dt(other)
    }
}

impl Frame {
    /// Caches `m` as the DCM to `other`, first dropping the entries of frames that no longer exist.
    fn remember(&self, other: &Frame, m: Arc<Mat3>) {
        let mut c = lock(&self.0.dcm_cache);
        c.retain(|(w, _)| w.strong_count() > 0);
        c.push((Arc::downgrade(&other.0), m));
    }

    /// Number of live entries in this frame's DCM cache (for tests of memory use).
    #[doc(hidden)]
    pub fn cached_dcm_count(&self) -> usize {
        lock(&self.0.dcm_cache).iter().filter(|(w, _)| w.strong_count() > 0).count()
    }

    pub(crate) fn weak(&self) -> std::sync::Weak<FrameData> {
        Arc::downgrade(&self.0)
    }

    pub(crate) fn is(&self, w: &std::sync::Weak<FrameData>) -> bool {
        std::ptr::eq(w.as_ptr(), Arc::as_ptr(&self.0))
    }
}

/// Locks a cache, recovering it if another thread panicked while holding it (a cache stays valid).
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn body_fixed(seq: &[usize; 3], q: &[Expr; 3]) -> (Rotation, Mat3, [Expr; 3]) {
    let c: Vec<Mat3> = (0..3).map(|k| axis_dcm(&unit(seq[k]), &q[k])).collect();
    let dcm = mat_mul(&c[2], &mat_mul(&c[1], &c[0]));
    // w = q3' e3 + C3 (q2' e2) + C3 C2 (q1' e1), in the child.
    let scaled = |k: usize| unit(seq[k]).map(|e| e * q[k].dt());
    let t2 = mat_vec(&c[2], &scaled(1));
    let t1 = mat_vec(&c[2], &mat_vec(&c[1], &scaled(0)));
    let t3 = scaled(2);
    let w = std::array::from_fn(|i| Expr::sum(&[t1[i].clone(), t2[i].clone(), t3[i].clone()]));
    (Rotation::General, dcm, w)
}

/// Values of the free symbols of `exprs` at two pseudo-random points, for numeric checks.
fn sample_points(exprs: &[Expr]) -> Vec<crate::symbolic::Bindings> {
    let leaves = crate::symbolic::free_symbols_many(exprs);
    (0..2)
        .map(|k| {
            let mut b = crate::symbolic::Bindings::new();
            for (i, leaf) in leaves.iter().enumerate() {
                // A constant named `π` is pi (the Python layer writes sympy's pi so): given any other
                // value, an exact rotation such as `sin(π/2)` would be judged by a wrong number.
                let is_pi = leaf.as_symbol().is_some_and(|(s, order)| order == 0 && s.name() == "π");
                let v = if is_pi { std::f64::consts::PI } else { 0.37 + 0.71 * ((i * 7 + k * 13) % 11) as f64 / 11.0 };
                let _ = b.set_leaf(leaf, v);
            }
            b
        })
        .collect()
}

/// The axis of a simple rotation as a unit vector of constant components in the parent: a zero axis and an
/// axis that moves in the parent are errors (the angular velocity would be wrong); any other length is
/// normalized.
fn unit_axis(l: [Expr; 3], name: &str, parent: &Frame) -> Result<[Expr; 3], Error> {
    if l.iter().all(Expr::is_zero) {
        return Err(Error::ZeroVector { what: format!("the rotation axis of frame `{name}`") });
    }
    if l.iter().any(Expr::is_time_dependent) {
        return Err(Error::AxisNotFixed { frame: name.to_string(), parent: parent.name().to_string() });
    }
    let n2 = Expr::sum(&[l[0].powi(2), l[1].powi(2), l[2].powi(2)]).trig_reduce()?;
    if n2.is_one() {
        return Ok(l);
    }
    if let Some(n) = n2.as_number()
        && n.is_zero()
    {
        return Err(Error::ZeroVector { what: format!("the rotation axis of frame `{name}`") });
    }
    let inv = n2.powr(-1, 2);
    Ok(l.map(|c| c * &inv))
}

/// A direction cosine matrix must be orthonormal: `M Mᵀ = I`, checked exactly where the entries reduce
/// to numbers and numerically at sample values of their symbols otherwise.
fn check_orthonormal(m: &Mat3, name: &str) -> Result<(), Error> {
    let mut products = Vec::with_capacity(9);
    for i in 0..3 {
        for j in 0..3 {
            products.push(Expr::sum(&[&m[(i, 0)] * &m[(j, 0)], &m[(i, 1)] * &m[(j, 1)], &m[(i, 2)] * &m[(j, 2)]]));
        }
    }
    for b in sample_points(&products) {
        for (k, p) in products.iter().enumerate() {
            let want = if k % 4 == 0 { 1.0 } else { 0.0 };
            match p.eval(&b) {
                Ok(v) if (v - want).abs() <= 1e-9 => {}
                _ => {
                    return Err(Error::NotOrthonormal {
                        what: format!("the direction cosine matrix of frame `{name}`"),
                    });
                }
            }
        }
    }
    Ok(())
}

/// A rotation quaternion of unit length: zero is an error, any other length is normalized.
fn unit_quaternion(q: &[Expr; 4], name: &str) -> Result<[Expr; 4], Error> {
    let zero = || Error::ZeroVector { what: format!("the quaternion of frame `{name}`") };
    if q.iter().all(Expr::is_zero) {
        return Err(zero());
    }
    let n2 = Expr::sum(&[q[0].powi(2), q[1].powi(2), q[2].powi(2), q[3].powi(2)]).trig_reduce()?;
    if n2.is_one() {
        return Ok(q.clone());
    }
    for b in sample_points(std::slice::from_ref(&n2)) {
        if n2.eval(&b).map(|v| v.abs() < 1e-300).unwrap_or(true) {
            return Err(zero());
        }
    }
    let inv = n2.powr(-1, 2);
    Ok(q.clone().map(|c| c * &inv))
}

fn quaternion(q: &[Expr; 4]) -> (Rotation, Mat3, [Expr; 3]) {
    let [q0, q1, q2, q3] = q;
    let two = Expr::int(2);
    // R = (q0^2 - v.v) I + 2 v v^T + 2 q0 [v]x takes parent unit vectors to the child's; ^cR^p = R^T.
    let v = [q1, q2, q3];
    let s = q0.powi(2) - q1.powi(2) - q2.powi(2) - q3.powi(2);
    let r = Mat3::from_fn(|i, j| {
        let diag = if i == j { s.clone() } else { Expr::zero() };
        let skew = match (i, j) {
            (0, 1) => -v[2],
            (0, 2) => v[1].clone(),
            (1, 0) => v[2].clone(),
            (1, 2) => -v[0],
            (2, 0) => -v[1],
            (2, 1) => v[0].clone(),
            _ => Expr::zero(),
        };
        diag + &two * v[i] * v[j] + &two * q0 * skew
    });
    // Body-frame angular velocity: w = 2 (q0 v' - q0' v - v x v').
    let d = dt_many(&[q0.clone(), q1.clone(), q2.clone(), q3.clone()]);
    let (dq0, dv) = (&d[0], [&d[1], &d[2], &d[3]]);
    let cross = [v[1] * dv[2] - v[2] * dv[1], v[2] * dv[0] - v[0] * dv[2], v[0] * dv[1] - v[1] * dv[0]];
    let w = std::array::from_fn(|i| &two * (q0 * dv[i] - dq0 * v[i] - &cross[i]));
    (Rotation::General, r.transpose(), w)
}

/// The angular velocity (components in the child) from `^cR^p` and its time derivative:
/// with `W = R' R^T`, `w = (W_yz, W_zx, W_xy)`.
pub(crate) fn ang_vel_from_dcm(m: &Mat3) -> [Expr; 3] {
    let entries: Vec<Expr> = m.iter().cloned().collect();
    let d = dt_many(&entries);
    let dm = Mat3::from_column_slice(&d);
    let w = mat_mul(&dm, &m.transpose());
    [w[(1, 2)].clone(), w[(2, 0)].clone(), w[(0, 1)].clone()]
}

impl PartialEq for Frame {
    fn eq(&self, other: &Frame) -> bool {
        self.0.id == other.0.id
    }
}
impl Eq for Frame {}
impl std::hash::Hash for Frame {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.0.id.hash(h)
    }
}
impl fmt::Debug for Frame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Frame({})", self.0.name)
    }
}
impl fmt::Display for Frame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0.name)
    }
}
