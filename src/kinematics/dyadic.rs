//! Dyadics: sums of outer products of unit vectors, per pair of frames; inertia dyadics and the
//! parallel-axis theorem.

use super::frame::{Frame, Mat3, mat_mul};
use super::vector::{Vector, mat_vec};
use crate::Error;
use crate::symbolic::Expr;
use std::fmt;
use std::ops::Add;

/// A dyadic `sum M_ij a_i b_j` kept per `(a-frame, b-frame)` pair.
///
/// ```
/// use symdyn::kinematics::{Dyadic, Frame};
/// use symdyn::symbolic::Symbol;
/// let n = Frame::newtonian("N");
/// let izz = Symbol::constant("I_zz").expr();
/// let i = Dyadic::inertia(&n, [0.into(), 0.into(), izz.clone(), 0.into(), 0.into(), 0.into()]);
/// assert_eq!(i.dot(&n.z()).unwrap().to_string(), "I_zz n_z");
/// ```
#[derive(Clone, Default)]
pub struct Dyadic {
    terms: Vec<(Frame, Frame, Mat3)>,
}

impl Dyadic {
    /// The symbol leaves of every entry.
    pub(crate) fn terms_leaves(&self) -> Vec<Expr> {
        let all: Vec<Expr> = self.terms.iter().flat_map(|(_, _, m)| m.iter().cloned()).collect();
        crate::symbolic::free_symbols_many(&all)
    }
}

fn skew(w: &[Expr; 3]) -> Mat3 {
    let z = Expr::zero();
    Mat3::new(z.clone(), -&w[2], w[1].clone(), w[2].clone(), z.clone(), -&w[0], -&w[1], w[0].clone(), z)
}

impl Dyadic {
    /// The zero dyadic.
    pub fn zero() -> Dyadic {
        Dyadic::default()
    }

    /// `sum M_ij a_i b_j` with `a_i` fixed in `fa` and `b_j` in `fb`.
    pub fn new(fa: &Frame, fb: &Frame, m: Mat3) -> Dyadic {
        if m.iter().all(Expr::is_zero) { Dyadic::zero() } else { Dyadic { terms: vec![(fa.clone(), fb.clone(), m)] } }
    }

    /// The unit dyadic `x x + y y + z z` of a frame.
    pub fn unit(frame: &Frame) -> Dyadic {
        Dyadic::new(frame, frame, Mat3::identity())
    }

    /// The outer product `a b`.
    pub fn outer(a: &Vector, b: &Vector) -> Dyadic {
        let mut d = Dyadic::zero();
        for (fa, ca) in a.terms() {
            for (fb, cb) in b.terms() {
                d.push(fa, fb, &Mat3::from_fn(|i, j| &ca[i] * &cb[j]));
            }
        }
        d
    }

    /// The inertia dyadic with measure numbers `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]` in `frame`
    /// (the products of inertia enter as `Ixy x y + Ixy y x + ...`).
    pub fn inertia(frame: &Frame, i: [Expr; 6]) -> Dyadic {
        let [ixx, iyy, izz, ixy, iyz, izx] = i;
        let m = Mat3::new(ixx, ixy.clone(), izx.clone(), ixy, iyy, iyz.clone(), izx, iyz, izz);
        Dyadic::new(frame, frame, m)
    }

    /// The inertia dyadic of a point mass `m` at position `r` from the point it is taken about:
    /// `m ((r . r) U - r r)`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when `r`'s frames are not connected.
    pub fn point_mass(m: &Expr, r: &Vector, frame: &Frame) -> Result<Dyadic, Error> {
        let rr = r.dot(r)?;
        let d = &Dyadic::unit(frame).scale(&rr) + &Dyadic::outer(r, r).scale(&Expr::int(-1));
        Ok(d.scale(m))
    }

    /// The parallel-axis theorem: the inertia about a point `O` of a body of mass `m` with central
    /// inertia `self`, whose mass center is at `r = r^{cm/O}`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when `r`'s frames are not connected.
    pub fn parallel_axis(&self, m: &Expr, r: &Vector, frame: &Frame) -> Result<Dyadic, Error> {
        Ok(self + &Dyadic::point_mass(m, r, frame)?)
    }

    /// The per-frame-pair measure numbers.
    pub fn terms(&self) -> &[(Frame, Frame, Mat3)] {
        &self.terms
    }

    fn push(&mut self, fa: &Frame, fb: &Frame, m: &Mat3) {
        match self.terms.iter_mut().find(|(a, b, _)| a == fa && b == fb) {
            Some((_, _, n)) => *n = Mat3::from_fn(|i, j| &n[(i, j)] + &m[(i, j)]),
            None => self.terms.push((fa.clone(), fb.clone(), m.clone())),
        }
        self.terms.retain(|(_, _, n)| !n.iter().all(Expr::is_zero));
    }

    /// Multiplies every measure number by `s`.
    pub fn scale(&self, s: &Expr) -> Dyadic {
        let mut d = Dyadic::zero();
        for (a, b, m) in &self.terms {
            d.push(a, b, &m.map(|e| &e * s));
        }
        d
    }

    /// `D . v`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when frames met are not connected.
    pub fn dot(&self, v: &Vector) -> Result<Vector, Error> {
        let mut out = Vector::zero();
        for (fa, fb, m) in &self.terms {
            let w = v.components_in(fb)?;
            out = &out + &Vector::new(fa, mat_vec(m, &w));
        }
        Ok(out)
    }

    /// `v . D`.
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when frames met are not connected.
    pub fn dot_left(&self, v: &Vector) -> Result<Vector, Error> {
        let mut out = Vector::zero();
        for (fa, fb, m) in &self.terms {
            let w = v.components_in(fa)?;
            out = &out + &Vector::new(fb, mat_vec(&m.transpose(), &w));
        }
        Ok(out)
    }

    /// `D x v` (crossing each right-hand unit vector with `v`).
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when frames met are not connected.
    pub fn cross(&self, v: &Vector) -> Result<Dyadic, Error> {
        let mut d = Dyadic::zero();
        for (fa, fb, m) in &self.terms {
            let w = v.components_in(fb)?;
            d.push(fa, fb, &mat_mul(m, &skew(&w)));
        }
        Ok(d)
    }

    /// `v x D` (crossing `v` with each left-hand unit vector).
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when frames met are not connected.
    pub fn cross_left(&self, v: &Vector) -> Result<Dyadic, Error> {
        let mut d = Dyadic::zero();
        for (fa, fb, m) in &self.terms {
            let w = v.components_in(fa)?;
            d.push(fa, fb, &mat_mul(&skew(&w), m));
        }
        Ok(d)
    }

    /// The 3x3 matrix of measure numbers in `frame` (`D = sum M_kl f_k f_l`).
    ///
    /// # Errors
    /// [`Error::FramesNotConnected`] when frames met are not connected.
    pub fn to_matrix(&self, frame: &Frame) -> Result<Mat3, Error> {
        let mut out = Mat3::zeros();
        for (fa, fb, m) in &self.terms {
            let ra = if fa == frame { Mat3::identity() } else { fa.dcm(frame)? };
            let rb = if fb == frame { Mat3::identity() } else { fb.dcm(frame)? };
            let t = mat_mul(&mat_mul(&ra.transpose(), m), &rb);
            out = Mat3::from_fn(|i, j| &out[(i, j)] + &t[(i, j)]);
        }
        Ok(out)
    }
}

impl Add<&Dyadic> for &Dyadic {
    type Output = Dyadic;
    fn add(self, o: &Dyadic) -> Dyadic {
        let mut d = self.clone();
        for (a, b, m) in &o.terms {
            d.push(a, b, m);
        }
        d
    }
}

impl fmt::Debug for Dyadic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Dyadic(")?;
        for (i, (a, b, m)) in self.terms.iter().enumerate() {
            if i > 0 {
                write!(f, " + ")?;
            }
            for r in 0..3 {
                for c in 0..3 {
                    if !m[(r, c)].is_zero() {
                        write!(f, "[{}] {}{} ", m[(r, c)], a.unit_name(r), b.unit_name(c))?;
                    }
                }
            }
        }
        write!(f, ")")
    }
}
