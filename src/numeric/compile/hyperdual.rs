//! Hyper-dual numbers `a + b ε₁ + c ε₂ + d ε₁ε₂` (`ε₁² = ε₂² = 0`): through any program the `ε₁ε₂` part
//! carries the exact mixed second derivative along the two seeded directions, with no step size (the
//! Jacobians of `A` and `B` in the parameters).

use super::scalar::Scalar;
use crate::symbolic::sign;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A hyper-dual number: value `re`, first derivatives `e1`, `e2` along two directions, and the mixed
/// second derivative `e12`.
///
/// ```
/// use symdyn::numeric::{HyperDual, Scalar};
/// // f(x, y) = sin(x) y^2: d2f/dx dy = 2 y cos(x), exactly.
/// let (x, y) = (HyperDual::new(0.3, 1.0, 0.0), HyperDual::new(1.7, 0.0, 1.0));
/// let f = x.sin() * y * y;
/// assert!((f.e12 - 2.0 * 1.7 * 0.3f64.cos()).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct HyperDual {
    /// The value.
    pub re: f64,
    /// The derivative along the first direction.
    pub e1: f64,
    /// The derivative along the second direction.
    pub e2: f64,
    /// The mixed second derivative.
    pub e12: f64,
}

impl HyperDual {
    /// `re` with first derivatives `e1` and `e2` and no second-order part.
    pub fn new(re: f64, e1: f64, e2: f64) -> HyperDual {
        HyperDual { re, e1, e2, e12: 0.0 }
    }
    /// A constant.
    pub fn constant(re: f64) -> HyperDual {
        HyperDual { re, ..HyperDual::default() }
    }
    /// `f(self)` from `f(re)`, `f'(re)` and `f''(re)`.
    #[inline]
    fn chain(self, f: f64, d1: f64, d2: f64) -> HyperDual {
        HyperDual { re: f, e1: d1 * self.e1, e2: d1 * self.e2, e12: d1 * self.e12 + d2 * self.e1 * self.e2 }
    }
}

impl Add for HyperDual {
    type Output = HyperDual;
    #[inline]
    fn add(self, o: HyperDual) -> HyperDual {
        HyperDual { re: self.re + o.re, e1: self.e1 + o.e1, e2: self.e2 + o.e2, e12: self.e12 + o.e12 }
    }
}
impl Sub for HyperDual {
    type Output = HyperDual;
    #[inline]
    fn sub(self, o: HyperDual) -> HyperDual {
        HyperDual { re: self.re - o.re, e1: self.e1 - o.e1, e2: self.e2 - o.e2, e12: self.e12 - o.e12 }
    }
}
impl Mul for HyperDual {
    type Output = HyperDual;
    #[inline]
    fn mul(self, o: HyperDual) -> HyperDual {
        HyperDual {
            re: self.re * o.re,
            e1: self.e1 * o.re + self.re * o.e1,
            e2: self.e2 * o.re + self.re * o.e2,
            e12: self.e12 * o.re + self.e1 * o.e2 + self.e2 * o.e1 + self.re * o.e12,
        }
    }
}
impl Div for HyperDual {
    type Output = HyperDual;
    #[inline]
    fn div(self, o: HyperDual) -> HyperDual {
        let inv = 1.0 / o.re;
        self * o.chain(inv, -inv * inv, 2.0 * inv * inv * inv)
    }
}
impl Neg for HyperDual {
    type Output = HyperDual;
    #[inline]
    fn neg(self) -> HyperDual {
        HyperDual { re: -self.re, e1: -self.e1, e2: -self.e2, e12: -self.e12 }
    }
}

impl Scalar for HyperDual {
    fn from_f64(x: f64) -> HyperDual {
        HyperDual::constant(x)
    }
    fn value(self) -> f64 {
        self.re
    }
    fn sin(self) -> HyperDual {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c, -s)
    }
    fn cos(self) -> HyperDual {
        let (s, c) = self.re.sin_cos();
        self.chain(c, -s, -c)
    }
    fn tan(self) -> HyperDual {
        let t = self.re.tan();
        let d = 1.0 + t * t;
        self.chain(t, d, 2.0 * t * d)
    }
    fn exp(self) -> HyperDual {
        let e = self.re.exp();
        self.chain(e, e, e)
    }
    fn ln(self) -> HyperDual {
        let inv = 1.0 / self.re;
        self.chain(self.re.ln(), inv, -inv * inv)
    }
    fn abs(self) -> HyperDual {
        let s = sign(self.re);
        self.chain(self.re.abs(), s, 0.0)
    }
    fn sign(self) -> HyperDual {
        HyperDual::constant(sign(self.re))
    }
    fn sqrt(self) -> HyperDual {
        let r = self.re.sqrt();
        // At 0 the slopes are taken as 0, as for the dual numbers.
        if r == 0.0 {
            return self.chain(r, 0.0, 0.0);
        }
        self.chain(r, 0.5 / r, -0.25 / (r * self.re))
    }
    fn powi(self, n: i32) -> HyperDual {
        if n == 0 {
            return HyperDual::constant(1.0);
        }
        let nf = n as f64;
        let d2 = if n == 1 { 0.0 } else { nf * (nf - 1.0) * self.re.powi(n - 2) };
        self.chain(self.re.powi(n), nf * self.re.powi(n - 1), d2)
    }
    fn powf(self, e: HyperDual) -> HyperDual {
        if e.e1 == 0.0 && e.e2 == 0.0 && e.e12 == 0.0 {
            // A constant exponent: the power rule, defined for negative bases too.
            let p = e.re;
            let d1 = if p == 0.0 { 0.0 } else { p * self.re.powf(p - 1.0) };
            let d2 = if p == 0.0 || p == 1.0 { 0.0 } else { p * (p - 1.0) * self.re.powf(p - 2.0) };
            return self.chain(self.re.powf(p), d1, d2);
        }
        (e * self.ln()).exp()
    }
    fn atan2(self, x: HyperDual) -> HyperDual {
        // atan2(y, x) = θ0 + atan(z) with z = (y x0 - x y0) / (x x0 + y y0): z's value is 0, where
        // atan' = 1 and atan'' = 0, so θ's parts are z's.
        let (y0, x0) = (self.re, x.re);
        let z = (self * HyperDual::constant(x0) - x * HyperDual::constant(y0))
            / (x * HyperDual::constant(x0) + self * HyperDual::constant(y0));
        HyperDual { re: y0.atan2(x0), e1: z.e1, e2: z.e2, e12: z.e12 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mixed central difference of `f` at `(x, y)`.
    fn fd2(f: impl Fn(f64, f64) -> f64, x: f64, y: f64) -> f64 {
        let h = 1e-4;
        (f(x + h, y + h) - f(x + h, y - h) - f(x - h, y + h) + f(x - h, y - h)) / (4.0 * h * h)
    }

    fn check(f: impl Fn(HyperDual, HyperDual) -> HyperDual, g: impl Fn(f64, f64) -> f64, x: f64, y: f64) {
        let v = f(HyperDual::new(x, 1.0, 0.0), HyperDual::new(y, 0.0, 1.0));
        let want = fd2(&g, x, y);
        assert!((v.e12 - want).abs() < 1e-5 * (1.0 + want.abs()), "{} vs {want}", v.e12);
        assert!((v.re - g(x, y)).abs() < 1e-14 * (1.0 + v.re.abs()));
        // The first parts are those of a dual number.
        let h = 1e-6;
        let d1 = (g(x + h, y) - g(x - h, y)) / (2.0 * h);
        assert!((v.e1 - d1).abs() < 1e-6 * (1.0 + d1.abs()));
    }

    #[test]
    fn mixed_second_derivatives_match_finite_differences() {
        let (x, y) = (0.7, 1.3);
        check(|a, b| a * b * b, |a, b| a * b * b, x, y);
        check(|a, b| a / b, |a, b| a / b, x, y);
        check(|a, b| (a * b).sin(), |a, b| (a * b).sin(), x, y);
        check(|a, b| (a * b).cos(), |a, b| (a * b).cos(), x, y);
        check(|a, b| (a * b).tan(), |a, b| (a * b).tan(), x, y);
        check(|a, b| (a * b).exp(), |a, b| (a * b).exp(), x, y);
        check(|a, b| (a * b).ln(), |a, b| (a * b).ln(), x, y);
        check(|a, b| (a * b).sqrt(), |a, b| (a * b).sqrt(), x, y);
        check(|a, b| (a * b).powi(3), |a, b| (a * b).powi(3), x, y);
        check(|a, b| (a * b).powi(-2), |a, b| (a * b).powi(-2), x, y);
        check(|a, b| a.powf(b), |a, b| a.powf(b), x, y);
        check(|a, b| (a * b).powf(HyperDual::constant(2.5)), |a, b| (a * b).powf(2.5), x, y);
        check(|a, b| b.atan2(a), |a, b| b.atan2(a), x, y);
        check(|a, b| (-b).atan2(-a), |a, b| (-b).atan2(-a), x, y);
        check(|a, b| (a - b).abs() * a, |a, b| (a - b).abs() * a, x, y);
    }
}
