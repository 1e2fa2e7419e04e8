//! The scalar types a tape runs on: `f64`, and forward-mode dual numbers whose derivative part carries an
//! exact directional derivative through every instruction (the Jacobians of linearization).

use crate::symbolic::sign;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// What a tape needs of a number: field arithmetic and the elementary functions of [`crate::symbolic::Func`].
///
/// ```
/// use symdyn::numeric::{Dual, Scalar};
/// // d/dx sin(x)^2 at x = 0.3, exactly: 2 sin(x) cos(x).
/// let x = Dual::variable(0.3);
/// let y = x.sin() * x.sin();
/// assert!((y.du - 2.0 * 0.3f64.sin() * 0.3f64.cos()).abs() < 1e-15);
/// ```
pub trait Scalar:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The constant `x`.
    fn from_f64(x: f64) -> Self;
    /// The real (value) part.
    fn value(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Tangent.
    fn tan(self) -> Self;
    /// Natural exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Sign: -1, 0 or 1 (NaN for NaN); its derivative is zero.
    fn sign(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// Real power.
    fn powf(self, e: Self) -> Self;
    /// Two-argument arctangent `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn from_f64(x: f64) -> f64 {
        x
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn sin(self) -> f64 {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> f64 {
        f64::cos(self)
    }
    #[inline]
    fn tan(self) -> f64 {
        f64::tan(self)
    }
    #[inline]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    #[inline]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline]
    fn sign(self) -> f64 {
        sign(self)
    }
    #[inline]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline]
    fn powi(self, n: i32) -> f64 {
        f64::powi(self, n)
    }
    #[inline]
    fn powf(self, e: f64) -> f64 {
        f64::powf(self, e)
    }
    #[inline]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
}

/// A forward-mode dual number `re + du ε` with `ε² = 0`: evaluating a tape on duals seeded with
/// `du = 1` on one input gives the exact partial derivative of every output with respect to it.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Dual {
    /// The value.
    pub re: f64,
    /// The derivative part.
    pub du: f64,
}

impl Dual {
    /// A constant (zero derivative).
    pub fn constant(re: f64) -> Dual {
        Dual { re, du: 0.0 }
    }
    /// The variable of differentiation at `re` (unit derivative).
    pub fn variable(re: f64) -> Dual {
        Dual { re, du: 1.0 }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline]
    fn add(self, o: Dual) -> Dual {
        Dual { re: self.re + o.re, du: self.du + o.du }
    }
}
impl Sub for Dual {
    type Output = Dual;
    #[inline]
    fn sub(self, o: Dual) -> Dual {
        Dual { re: self.re - o.re, du: self.du - o.du }
    }
}
impl Mul for Dual {
    type Output = Dual;
    #[inline]
    fn mul(self, o: Dual) -> Dual {
        Dual { re: self.re * o.re, du: self.du * o.re + self.re * o.du }
    }
}
impl Div for Dual {
    type Output = Dual;
    #[inline]
    fn div(self, o: Dual) -> Dual {
        let q = self.re / o.re;
        Dual { re: q, du: (self.du - q * o.du) / o.re }
    }
}
impl Neg for Dual {
    type Output = Dual;
    #[inline]
    fn neg(self) -> Dual {
        Dual { re: -self.re, du: -self.du }
    }
}

impl Scalar for Dual {
    fn from_f64(x: f64) -> Dual {
        Dual::constant(x)
    }
    fn value(self) -> f64 {
        self.re
    }
    fn sin(self) -> Dual {
        Dual { re: self.re.sin(), du: self.du * self.re.cos() }
    }
    fn cos(self) -> Dual {
        Dual { re: self.re.cos(), du: -self.du * self.re.sin() }
    }
    fn tan(self) -> Dual {
        let t = self.re.tan();
        Dual { re: t, du: self.du * (1.0 + t * t) }
    }
    fn exp(self) -> Dual {
        let e = self.re.exp();
        Dual { re: e, du: self.du * e }
    }
    fn ln(self) -> Dual {
        Dual { re: self.re.ln(), du: self.du / self.re }
    }
    fn abs(self) -> Dual {
        let s = sign(self.re);
        Dual { re: self.re.abs(), du: self.du * s }
    }
    fn sign(self) -> Dual {
        Dual { re: sign(self.re), du: 0.0 }
    }
    fn sqrt(self) -> Dual {
        let r = self.re.sqrt();
        // At 0, where it has no derivative, the slope is taken as 0 (as |x|'s is): a contact's
        // penetration `d^(3/2) = sqrt(d) d` is exactly 0 out of contact, and its derivative 0 there,
        // not inf * 0.
        Dual { re: r, du: if r == 0.0 { 0.0 } else { self.du / (2.0 * r) } }
    }
    fn powi(self, n: i32) -> Dual {
        if n == 0 {
            return Dual::constant(1.0);
        }
        Dual { re: self.re.powi(n), du: self.du * n as f64 * self.re.powi(n - 1) }
    }
    fn powf(self, e: Dual) -> Dual {
        let v = self.re.powf(e.re);
        let d_base = if self.du == 0.0 { 0.0 } else { self.du * e.re * self.re.powf(e.re - 1.0) };
        let d_exp = if e.du == 0.0 { 0.0 } else { e.du * v * self.re.ln() };
        Dual { re: v, du: d_base + d_exp }
    }
    fn atan2(self, x: Dual) -> Dual {
        let r2 = self.re * self.re + x.re * x.re;
        Dual { re: self.re.atan2(x.re), du: (x.re * self.du - self.re * x.du) / r2 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-6;
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn dual_derivatives_match_central_differences() {
        let x = 0.7;
        let d = Dual::variable(x);
        let cases: Vec<(Dual, f64)> = vec![
            (d.sin(), fd(f64::sin, x)),
            (d.cos(), fd(f64::cos, x)),
            (d.tan(), fd(f64::tan, x)),
            (d.exp(), fd(f64::exp, x)),
            (d.ln(), fd(f64::ln, x)),
            (d.sqrt(), fd(f64::sqrt, x)),
            (d.powi(3), fd(|y| y.powi(3), x)),
            (d.powf(Dual::constant(2.5)), fd(|y| y.powf(2.5), x)),
            (d.atan2(Dual::constant(0.4)), fd(|y| y.atan2(0.4), x)),
            (Dual::constant(0.4).atan2(d), fd(|y| 0.4f64.atan2(y), x)),
            (Dual::constant(1.3).powf(d), fd(|y| 1.3f64.powf(y), x)),
            ((d * d) / (d + Dual::constant(1.0)), fd(|y| y * y / (y + 1.0), x)),
            ((-d).abs(), fd(|y| (-y).abs(), x)),
        ];
        for (i, (dual, num)) in cases.iter().enumerate() {
            assert!((dual.du - num).abs() < 1e-7, "case {i}: {} vs {num}", dual.du);
        }
        assert_eq!(d.sign().du, 0.0);
        assert_eq!(d.powi(0), Dual::constant(1.0));
    }
}
