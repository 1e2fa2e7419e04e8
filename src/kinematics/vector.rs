//! Frame-aware vectors: sums of measure numbers along the unit vectors of one or more frames, kept in
//! the frames they were written in.
//!
//! Dot and cross products between terms of different frames use direction-cosine entries only where the
//! two frames meet, so results stay as short as the chapter's: `b_y . n_x = sin(theta)`, not a 3x3 product.

use super::frame::{Frame, Mat3};
use crate::Error;
use crate::symbolic::{Expr, Node, diff_many, dt_many, subs_many};
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

/// A vector: measure numbers per frame, in the order the frames first appeared.
///
/// ```
/// use symdyn::kinematics::Frame;
/// use symdyn::symbolic::Symbol;
/// let (x, theta, l) = (Symbol::coordinate("x"), Symbol::coordinate("theta"), Symbol::constant("L"));
/// let n = Frame::newtonian("N");
/// let b = n.orient_axis("B", &-n.z(), &theta.expr()).unwrap();
/// let r = n.x() * x.expr() + b.y() * l.expr();
/// assert_eq!(r.to_string(), "x n_x + L b_y");
/// assert_eq!(r.dt(&n).unwrap().to_string(), "x' n_x + L*theta' b_x");
/// ```
#[derive(Clone, Default)]
pub struct Vector {
    terms: Vec<(Frame, [Expr; 3])>,
}

fn is_zero3(c: &[Expr; 3]) -> bool {
    c.iter().all(Expr::is_zero)
}

fn dot3(a: &[Expr; 3], b: &[Expr; 3]) -> Expr {
    Expr::sum(&[&a[0] * &b[0], &a[1] * &b[1], &a[2] * &b[2]])
}

pub(crate) fn cross3(a: &[Expr; 3], b: &[Expr; 3]) -> [Expr; 3] {
    [&a[1] * &b[2] - &a[2] * &b[1], &a[2] * &b[0] - &a[0] * &b[2], &a[0] * &b[1] - &a[1] * &b[0]]
}

/// `m * v` for the components `v`, skipping zero components.
pub(crate) fn mat_vec(m: &Mat3, v: &[Expr; 3]) -> [Expr; 3] {
    std::array::from_fn(|i| {
        let parts: Vec<Expr> = (0..3).filter(|j| !v[*j].is_zero()).map(|j| &m[(i, j)] * &v[j]).collect();
        Expr::sum(&parts)
    })
}

impl Vector {
    /// The zero vector.
    pub fn zero() -> Vector {
        Vector::default()
    }

    /// The vector with measure numbers `c` along `frame`'s unit vectors.
    pub fn new(frame: &Frame, c: [Expr; 3]) -> Vector {
        if is_zero3(&c) { Vector::zero() } else { Vector { terms: vec![(frame.clone(), c)] } }
    }

    /// The per-frame measure numbers.
    pub fn terms(&self) -> &[(Frame, [Expr; 3])] {
        &self.terms
    }

    /// True when every measure number is exactly zero (in the frames written; a vector may also be zero
    /// only after expressing in one frame and simplifying).
    pub fn is_zero(&self) -> bool {
        self.terms.iter().all(|(_, c)| is_zero3(c))
    }

    fn push(&mut self, f: &Frame, c: &[Expr; 3], scale: Option<&Expr>) {
        let c: [Expr; 3] = match scale {
            Some(s) => std::array::from_fn(|i| &c[i] * s),
            None => c.clone(),
        };
        match self.terms.iter_mut().find(|(g, _)| g == f) {
            Some((_, d)) => {
                for i in 0..3 {
                    d[i] = &d[i] + &c[i];
                }
            }
            None => self.terms.push((f.clone(), c)),
        }
    }

    fn cleaned(mut self) -> Vector {
        self.terms.retain(|(_, c)| !is_zero3(c));
        self
    }

    /// Multiplies every measure number by `s`.
    pub fn scale(&self, s: &Expr) -> Vector {
        let mut v = Vector::zero();
        for (f, c) in &self.terms {
            v.push(f, c, Some(s));
        }
        v.cleaned()
    }

    /// The measure numbers of this vector along `frame`'s unit vectors.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when a term's frame shares no path with `frame`.
    pub fn components_in(&self, frame: &Frame) -> Result<[Expr; 3], Error> {
        let mut parts: [Vec<Expr>; 3] = Default::default();
        for (f, c) in &self.terms {
            let cf = if f == frame { c.clone() } else { mat_vec(&*frame.dcm_shared(f)?, c) };
            for i in 0..3 {
                parts[i].push(cf[i].clone());
            }
        }
        Ok(parts.map(|p| Expr::sum(&p)))
    }

    /// This vector written in `frame` only.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when a term's frame shares no path with `frame`.
    pub fn express(&self, frame: &Frame) -> Result<Vector, Error> {
        Ok(Vector::new(frame, self.components_in(frame)?))
    }

    /// The dot product.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when two frames met share no path.
    pub fn dot(&self, other: &Vector) -> Result<Expr, Error> {
        let mut parts = Vec::new();
        for (fa, a) in &self.terms {
            for (fb, b) in &other.terms {
                if fa == fb {
                    parts.push(dot3(a, b));
                } else {
                    let m = fa.dcm_shared(fb)?;
                    for i in (0..3).filter(|i| !a[*i].is_zero()) {
                        for j in (0..3).filter(|j| !b[*j].is_zero()) {
                            parts.push(&a[i] * &b[j] * &m[(i, j)]);
                        }
                    }
                }
            }
        }
        Ok(Expr::sum(&parts))
    }

    /// `self . others[r]` for every `r`, expressing `self` once in each frame the others are written in
    /// (instead of once per pair of terms): the cost of dotting one force or momentum rate with many
    /// partial velocities.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when two frames met share no path.
    pub fn dot_many(&self, others: &[Vector]) -> Result<Vec<Expr>, Error> {
        let mut expressed: Vec<(Frame, [Expr; 3])> = Vec::new();
        let mut out = Vec::with_capacity(others.len());
        for o in others {
            let mut parts = Vec::new();
            for (f, c) in &o.terms {
                let mine = match expressed.iter().find(|(g, _)| g == f) {
                    Some((_, m)) => m.clone(),
                    None => {
                        let m = self.components_in(f)?;
                        expressed.push((f.clone(), m.clone()));
                        m
                    }
                };
                for i in (0..3).filter(|i| !c[*i].is_zero() && !mine[*i].is_zero()) {
                    parts.push(&c[i] * &mine[i]);
                }
            }
            out.push(Expr::sum(&parts));
        }
        Ok(out)
    }

    /// The cross product; each pair of terms is crossed in the frame of the left operand's term.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when two frames met share no path.
    pub fn cross(&self, other: &Vector) -> Result<Vector, Error> {
        let mut v = Vector::zero();
        for (fa, a) in &self.terms {
            for (fb, b) in &other.terms {
                let bf = if fa == fb { b.clone() } else { mat_vec(&*fa.dcm_shared(fb)?, b) };
                v.push(fa, &cross3(a, &bf), None);
            }
        }
        Ok(v.cleaned())
    }

    /// The magnitude `sqrt(v . v)`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when two frames met share no path.
    pub fn magnitude(&self) -> Result<Expr, Error> {
        Ok(self.dot(self)?.trig_reduce()?.sqrt())
    }

    /// The unit vector along this one.
    ///
    /// # Errors
    /// [`Error::ZeroVector`] for the zero vector; [`Error::FramesNotConnected`] as for [`Vector::dot`].
    pub fn normalize(&self) -> Result<Vector, Error> {
        let m = self.magnitude()?;
        if m.is_zero() {
            return Err(Error::ZeroVector { what: "the vector to normalize".into() });
        }
        Ok(self.scale(&m.powi(-1)))
    }

    /// The time derivative in `frame`, term by term with the transport theorem:
    /// `^F d(v)/dt = ^G d(v)/dt + ^F w^G x v` for each term written in a frame `G`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when a term's frame shares no path with `frame`.
    pub fn dt(&self, frame: &Frame) -> Result<Vector, Error> {
        let mut v = Vector::zero();
        for (g, c) in &self.terms {
            let dc = dt_many(c);
            v.push(g, &[dc[0].clone(), dc[1].clone(), dc[2].clone()], None);
            if g != frame {
                let w = g.ang_vel_in(frame)?.components_in(g)?;
                if !is_zero3(&w) {
                    v.push(g, &cross3(&w, c), None);
                }
            }
        }
        Ok(v.cleaned())
    }

    /// The partial derivative in `frame` with respect to the leaf `var`. Terms whose frame's orientation
    /// in `frame` involves `var` are expressed in `frame` first.
    ///
    /// # Errors
    /// [`Error::NotASymbol`] when `var` is not a leaf; [`Error::FramesNotConnected`].
    pub fn diff(&self, var: &Expr, frame: &Frame) -> Result<Vector, Error> {
        let (s, k) = var.as_symbol().ok_or_else(|| Error::NotASymbol { expr: var.brief(80) })?;
        let mut v = Vector::zero();
        for (g, c) in &self.terms {
            let moves = g != frame && g.dcm_shared(frame)?.iter().any(|e| e.contains(var));
            let (f, c) = if moves { (frame, mat_vec(&*frame.dcm_shared(g)?, c)) } else { (g, c.clone()) };
            let d = diff_many(&c, s, k);
            v.push(f, &[d[0].clone(), d[1].clone(), d[2].clone()], None);
        }
        Ok(v.cleaned())
    }

    /// Applies `f` to every measure number.
    pub fn map(&self, mut f: impl FnMut(&Expr) -> Expr) -> Vector {
        let mut v = Vector::zero();
        for (g, c) in &self.terms {
            v.push(g, &[f(&c[0]), f(&c[1]), f(&c[2])], None);
        }
        v.cleaned()
    }

    /// Applies a fallible `f` to every measure number.
    ///
    /// # Errors
    /// The first error of `f`.
    pub fn try_map(&self, mut f: impl FnMut(&Expr) -> Result<Expr, Error>) -> Result<Vector, Error> {
        let mut v = Vector::zero();
        for (g, c) in &self.terms {
            v.push(g, &[f(&c[0])?, f(&c[1])?, f(&c[2])?], None);
        }
        Ok(v.cleaned())
    }

    /// Substitutes in every measure number.
    pub fn subs(&self, pairs: &[(Expr, Expr)]) -> Vector {
        let mut v = Vector::zero();
        for (g, c) in &self.terms {
            let r = subs_many(c, pairs);
            v.push(g, &[r[0].clone(), r[1].clone(), r[2].clone()], None);
        }
        v.cleaned()
    }

    /// Brings every measure number to the trigonometric normal form.
    ///
    /// # Errors
    /// [`Error::LimitExceeded`] when a simplification hits its limit.
    pub fn trig_reduce(&self) -> Result<Vector, Error> {
        let mut v = Vector::zero();
        for (g, c) in &self.terms {
            v.push(g, &[c[0].trig_reduce()?, c[1].trig_reduce()?, c[2].trig_reduce()?], None);
        }
        Ok(v.cleaned())
    }

    /// True when `self - other` is zero once expressed in `frame` and simplified.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`], or a simplification limit.
    pub fn is_equivalent(&self, other: &Vector, frame: &Frame) -> Result<bool, Error> {
        let d = (self - other).components_in(frame)?;
        for c in d {
            if !c.is_equivalent(&Expr::zero())? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The vector in LaTeX (`\dot{x} \hat{n}_x + L \dot{\theta} \hat{b}_x`).
    pub fn latex(&self) -> String {
        self.render(true)
    }

    fn render(&self, latex: bool) -> String {
        let mut out = String::new();
        for (f, c) in &self.terms {
            for (i, e) in c.iter().enumerate() {
                if e.is_zero() {
                    continue;
                }
                let unit = if latex { f.unit_latex(i) } else { f.unit_name(i) };
                let (neg, mag) = match e.negated_if_negative() {
                    Some(m) if !matches!(e.node(), Node::Add(..)) => (true, m),
                    _ => (false, e.clone()),
                };
                if !out.is_empty() {
                    out.push_str(if neg { " - " } else { " + " });
                } else if neg {
                    out.push('-');
                }
                let coef = if latex { mag.latex() } else { mag.to_string() };
                if mag.is_one() {
                    out.push_str(unit);
                } else if matches!(mag.node(), Node::Add(..)) {
                    if latex {
                        out.push_str(&format!("\\left({coef}\\right) {unit}"));
                    } else {
                        out.push_str(&format!("({coef}) {unit}"));
                    }
                } else {
                    out.push_str(&format!("{coef} {unit}"));
                }
            }
        }
        if out.is_empty() {
            out.push('0');
        }
        out
    }
}

impl fmt::Display for Vector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(false))
    }
}

impl fmt::Debug for Vector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Vector({})", self.render(false))
    }
}

impl Add<&Vector> for &Vector {
    type Output = Vector;
    fn add(self, o: &Vector) -> Vector {
        let mut v = self.clone();
        for (f, c) in &o.terms {
            v.push(f, c, None);
        }
        v.cleaned()
    }
}
impl Add for Vector {
    type Output = Vector;
    fn add(self, o: Vector) -> Vector {
        &self + &o
    }
}
impl Sub<&Vector> for &Vector {
    type Output = Vector;
    fn sub(self, o: &Vector) -> Vector {
        self + &(-o)
    }
}
impl Sub for Vector {
    type Output = Vector;
    fn sub(self, o: Vector) -> Vector {
        &self - &o
    }
}
impl Neg for &Vector {
    type Output = Vector;
    fn neg(self) -> Vector {
        self.scale(&Expr::int(-1))
    }
}
impl Neg for Vector {
    type Output = Vector;
    fn neg(self) -> Vector {
        -&self
    }
}
impl Mul<&Expr> for &Vector {
    type Output = Vector;
    fn mul(self, s: &Expr) -> Vector {
        self.scale(s)
    }
}
impl Mul<Expr> for Vector {
    type Output = Vector;
    fn mul(self, s: Expr) -> Vector {
        self.scale(&s)
    }
}
impl Mul<&Expr> for Vector {
    type Output = Vector;
    fn mul(self, s: &Expr) -> Vector {
        self.scale(s)
    }
}
impl Mul<Vector> for Expr {
    type Output = Vector;
    fn mul(self, v: Vector) -> Vector {
        v.scale(&self)
    }
}
impl Mul<&Vector> for &Expr {
    type Output = Vector;
    fn mul(self, v: &Vector) -> Vector {
        v.scale(self)
    }
}
impl Mul<&crate::symbolic::Symbol> for Vector {
    type Output = Vector;
    fn mul(self, s: &crate::symbolic::Symbol) -> Vector {
        self.scale(&s.expr())
    }
}
impl Mul<&crate::symbolic::Symbol> for &Vector {
    type Output = Vector;
    fn mul(self, s: &crate::symbolic::Symbol) -> Vector {
        self.scale(&s.expr())
    }
}
impl Mul<i64> for Vector {
    type Output = Vector;
    fn mul(self, s: i64) -> Vector {
        self.scale(&Expr::from(s))
    }
}
impl std::iter::Sum for Vector {
    fn sum<I: Iterator<Item = Vector>>(it: I) -> Vector {
        it.fold(Vector::zero(), |a, b| &a + &b)
    }
}
