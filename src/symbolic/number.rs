//! Exact rational and floating numbers: the coefficients of every expression.
//!
//! Rationals are kept as reduced `i64` pairs while they fit and move to a [`BigRational`] the moment an
//! operation would overflow, so a coefficient is never silently wrong. Floats stay floats; mixing a float
//! with a rational gives a float.

use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// A numeric coefficient: an exact rational (small or big) or a floating constant.
#[derive(Clone, Debug)]
pub enum Number {
    /// A reduced rational `num/den` with `den > 0`.
    Small(i64, i64),
    /// A reduced rational that does not fit in `i64`.
    Big(Arc<BigRational>),
    /// A floating constant (never `-0.0`; NaN and infinities are kept so that evaluation can report them).
    Float(f64),
}

impl Number {
    /// The integer `n`.
    pub const fn int(n: i64) -> Number {
        Number::Small(n, 1)
    }

    /// Zero.
    pub const ZERO: Number = Number::Small(0, 1);
    /// One.
    pub const ONE: Number = Number::Small(1, 1);
    /// Minus one.
    pub const MINUS_ONE: Number = Number::Small(-1, 1);

    /// The rational `num/den`; `None` when `den` is zero.
    pub fn rational(num: i64, den: i64) -> Option<Number> {
        if den == 0 {
            return None;
        }
        Some(Number::from_i128(num as i128, den as i128))
    }

    /// A floating constant.
    pub fn float(x: f64) -> Number {
        Number::Float(if x == 0.0 { 0.0 } else { x })
    }

    /// The exact rational value of a finite float (every finite `f64` is a dyadic rational), or the
    /// number itself when it is already exact; `None` for NaN and the infinities. The compiler works
    /// on these, so a model written with `0.5` compiles exactly as one written with `1/2`.
    pub fn to_exact(&self) -> Option<Number> {
        match self {
            Number::Float(x) => BigRational::from_float(*x).map(Number::from_big),
            exact => Some(exact.clone()),
        }
    }

    fn from_i128(num: i128, den: i128) -> Number {
        debug_assert!(den != 0);
        let g = num.gcd(&den);
        let (mut n, mut d) = if g == 0 { (0, 1) } else { (num / g, den / g) };
        if d < 0 {
            n = -n;
            d = -d;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Number::Small(n, d),
            _ => Number::Big(Arc::new(BigRational::new(BigInt::from(n), BigInt::from(d)))),
        }
    }

    /// The exact integer written in decimal digits, or in hexadecimal after `0x` (an optional leading
    /// `-` either way), of any length, parsed once (building it digit group by digit group through
    /// expressions was cubic in its length: a 30,000-digit integer took 188 s).
    ///
    /// ```
    /// use symdyn::symbolic::Number;
    /// assert_eq!(Number::parse_integer("-42"), Some(Number::int(-42)));
    /// assert_eq!(Number::parse_integer("-0x2a"), Some(Number::int(-42)));
    /// let big = Number::parse_integer(&"9".repeat(40)).unwrap();
    /// assert!(big.is_integer() && big.bit_size() > 128);
    /// assert_eq!(Number::parse_integer("4.2"), None);
    /// ```
    pub fn parse_integer(digits: &str) -> Option<Number> {
        let (neg, body) = match digits.strip_prefix('-') {
            Some(b) => (true, b),
            None => (false, digits),
        };
        let (radix, body) = match body.strip_prefix("0x") {
            Some(h) => (16, h),
            None => (10, body),
        };
        if body.is_empty() || !body.bytes().all(|b| (b as char).is_digit(radix)) {
            return None;
        }
        let n = BigInt::parse_bytes(body.as_bytes(), radix)?;
        Some(Number::from_big(BigRational::from_integer(if neg { -n } else { n })))
    }

    /// An exact number's numerator and denominator in hexadecimal (`"-0x2a"`, `"0x1"`): what crosses
    /// to Python, whose `int` takes hexadecimal of any length (decimal beyond 4,300 digits it refuses).
    /// `None` for a float.
    pub fn hex_parts(&self) -> Option<(String, String)> {
        let r = self.to_big()?;
        let hex = |n: &BigInt| {
            let s = n.magnitude().to_str_radix(16);
            if n.is_negative() { format!("-0x{s}") } else { format!("0x{s}") }
        };
        Some((hex(r.numer()), hex(r.denom())))
    }

    fn from_big(r: BigRational) -> Number {
        // BigRational::new reduces; demote when both parts fit.
        match (r.numer().to_i64(), r.denom().to_i64()) {
            (Some(n), Some(d)) => Number::Small(n, d),
            _ => Number::Big(Arc::new(r)),
        }
    }

    fn to_big(&self) -> Option<BigRational> {
        match self {
            Number::Small(n, d) => Some(BigRational::new_raw(BigInt::from(*n), BigInt::from(*d))),
            Number::Big(b) => Some((**b).clone()),
            Number::Float(_) => None,
        }
    }

    /// True for the exact or floating zero.
    pub fn is_zero(&self) -> bool {
        match self {
            Number::Small(n, _) => *n == 0,
            Number::Big(_) => false,
            Number::Float(x) => *x == 0.0,
        }
    }

    /// True for the exact one.
    pub fn is_one(&self) -> bool {
        matches!(self, Number::Small(1, 1))
    }

    /// True for the exact minus one.
    pub fn is_minus_one(&self) -> bool {
        matches!(self, Number::Small(-1, 1))
    }

    /// True for an exact (rational) number.
    pub fn is_exact(&self) -> bool {
        !matches!(self, Number::Float(_))
    }

    /// True for an exact integer.
    pub fn is_integer(&self) -> bool {
        match self {
            Number::Small(_, d) => *d == 1,
            Number::Big(b) => b.is_integer(),
            Number::Float(_) => false,
        }
    }

    /// The value as an `i64` when it is an exact integer that fits.
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            Number::Small(n, 1) => Some(*n),
            _ => None,
        }
    }

    /// The exact parts `(num, den)` when the number is a small rational.
    pub fn as_small_rational(&self) -> Option<(i64, i64)> {
        match self {
            Number::Small(n, d) => Some((*n, *d)),
            _ => None,
        }
    }

    /// True when the number is strictly negative.
    pub fn is_negative(&self) -> bool {
        match self {
            Number::Small(n, _) => *n < 0,
            Number::Big(b) => b.is_negative(),
            Number::Float(x) => *x < 0.0,
        }
    }

    /// The nearest `f64`.
    pub fn to_f64(&self) -> f64 {
        match self {
            Number::Small(n, d) => *n as f64 / *d as f64,
            Number::Big(b) => b.to_f64().unwrap_or(f64::NAN),
            Number::Float(x) => *x,
        }
    }

    /// Sum.
    pub fn add(&self, other: &Number) -> Number {
        match (self, other) {
            (Number::Small(a, 1), Number::Small(c, 1)) => match a.checked_add(*c) {
                Some(s) => Number::Small(s, 1),
                None => Number::from_i128(*a as i128 + *c as i128, 1),
            },
            (Number::Small(a, b), Number::Small(c, d)) if b == d => {
                Number::from_i128(*a as i128 + *c as i128, *b as i128)
            }
            (Number::Small(a, b), Number::Small(c, d)) => {
                let (a, b, c, d) = (*a as i128, *b as i128, *c as i128, *d as i128);
                // a/b + c/d with i128: every product of two i64 fits.
                match (a.checked_mul(d), c.checked_mul(b), b.checked_mul(d)) {
                    (Some(x), Some(y), Some(den)) => match x.checked_add(y) {
                        Some(num) => Number::from_i128(num, den),
                        None => self.add_big(other),
                    },
                    _ => self.add_big(other),
                }
            }
            (Number::Float(_), _) | (_, Number::Float(_)) => Number::float(self.to_f64() + other.to_f64()),
            _ => self.add_big(other),
        }
    }

    fn add_big(&self, other: &Number) -> Number {
        match (self.to_big(), other.to_big()) {
            (Some(a), Some(b)) => Number::from_big(a + b),
            _ => Number::float(self.to_f64() + other.to_f64()),
        }
    }

    /// Product.
    pub fn mul(&self, other: &Number) -> Number {
        match (self, other) {
            (Number::Small(1, 1), o) | (o, Number::Small(1, 1)) => o.clone(),
            (Number::Small(a, 1), Number::Small(c, 1)) => match a.checked_mul(*c) {
                Some(p) => Number::Small(p, 1),
                None => Number::from_i128(*a as i128 * *c as i128, 1),
            },
            (Number::Small(a, b), Number::Small(c, d)) => {
                let num = (*a as i128) * (*c as i128);
                let den = (*b as i128) * (*d as i128);
                Number::from_i128(num, den)
            }
            (Number::Float(_), _) | (_, Number::Float(_)) => Number::float(self.to_f64() * other.to_f64()),
            _ => match (self.to_big(), other.to_big()) {
                (Some(a), Some(b)) => Number::from_big(a * b),
                _ => unreachable!("floats handled above"),
            },
        }
    }

    /// Negation.
    pub fn neg(&self) -> Number {
        match self {
            Number::Small(n, d) => match n.checked_neg() {
                Some(m) => Number::Small(m, *d),
                None => Number::from_i128(-(*n as i128), *d as i128),
            },
            Number::Big(b) => Number::from_big(-(**b).clone()),
            Number::Float(x) => Number::float(-x),
        }
    }

    /// Reciprocal; `None` for an exact zero.
    pub fn recip(&self) -> Option<Number> {
        match self {
            Number::Small(0, _) => None,
            Number::Small(n, d) => Some(Number::from_i128(*d as i128, *n as i128)),
            Number::Big(b) => Some(Number::from_big(b.recip())),
            Number::Float(x) => Some(Number::float(1.0 / x)),
        }
    }

    /// Integer power; `None` for an exact zero to a negative power.
    pub fn powi(&self, e: i64) -> Option<Number> {
        if let Number::Float(x) = self {
            return Some(Number::float(x.powf(e as f64)));
        }
        if e < 0 {
            return self.recip()?.powi(e.checked_neg()?);
        }
        // Square-and-multiply on exact numbers; `mul` promotes to big as needed.
        let mut base = self.clone();
        let mut acc = Number::ONE;
        let mut k = e as u64;
        while k > 0 {
            if k & 1 == 1 {
                acc = acc.mul(&base);
            }
            k >>= 1;
            if k > 0 {
                base = base.mul(&base);
            }
        }
        Some(acc)
    }

    /// Bits of the numerator plus bits of the denominator (at least 1); 64 for a float.
    pub fn bit_size(&self) -> u64 {
        match self {
            Number::Small(a, b) => {
                (128 - a.unsigned_abs().leading_zeros() - b.unsigned_abs().leading_zeros()).max(1) as u64
            }
            Number::Big(r) => (r.numer().bits() + r.denom().bits()).max(1),
            Number::Float(_) => 64,
        }
    }

    /// The exact `q`-th root of a non-negative small rational, when it exists.
    pub fn exact_root(&self, q: u32) -> Option<Number> {
        let (n, d) = self.as_small_rational()?;
        if n < 0 {
            return None;
        }
        Some(Number::Small(int_root(n, q)?, int_root(d, q)?))
    }

    /// Total order by value (exact before float on ties), used for canonical ordering.
    pub fn cmp_value(&self, other: &Number) -> Ordering {
        match (self, other) {
            (Number::Small(a, 1), Number::Small(c, 1)) => a.cmp(c),
            (Number::Small(a, b), Number::Small(c, d)) => {
                ((*a as i128) * (*d as i128)).cmp(&((*c as i128) * (*b as i128)))
            }
            (Number::Float(x), Number::Float(y)) => x.total_cmp(y),
            (Number::Float(x), o) => x.total_cmp(&o.to_f64()).then(Ordering::Greater),
            (s, Number::Float(y)) => s.to_f64().total_cmp(y).then(Ordering::Less),
            _ => match (self.to_big(), other.to_big()) {
                (Some(a), Some(b)) => a.cmp(&b),
                _ => unreachable!("floats handled above"),
            },
        }
    }
}

fn int_root(n: i64, q: u32) -> Option<i64> {
    if q == 1 {
        return Some(n);
    }
    let guess = (n as f64).powf(1.0 / q as f64).round() as i64;
    (guess.saturating_sub(1)..=guess.saturating_add(1)).find(|r| *r >= 0 && r.checked_pow(q) == Some(n))
}

impl PartialEq for Number {
    fn eq(&self, other: &Number) -> bool {
        match (self, other) {
            (Number::Small(a, b), Number::Small(c, d)) => a == c && b == d,
            (Number::Big(a), Number::Big(b)) => a == b,
            (Number::Float(x), Number::Float(y)) => x.to_bits() == y.to_bits(),
            _ => false,
        }
    }
}

impl Eq for Number {}

impl Hash for Number {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Number::Small(n, d) => (0u8, n, d).hash(state),
            Number::Big(b) => (1u8, &**b).hash(state),
            Number::Float(x) => (2u8, x.to_bits()).hash(state),
        }
    }
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Number::Small(n, 1) => write!(f, "{n}"),
            Number::Small(n, d) => write!(f, "{n}/{d}"),
            Number::Big(b) if b.is_integer() => write!(f, "{}", b.numer()),
            Number::Big(b) => write!(f, "{}/{}", b.numer(), b.denom()),
            Number::Float(x) => {
                if x.is_finite() && x.fract() == 0.0 && x.abs() < 1e15 {
                    write!(f, "{x:.1}")
                } else {
                    write!(f, "{x}")
                }
            }
        }
    }
}

impl From<i64> for Number {
    fn from(n: i64) -> Number {
        Number::int(n)
    }
}

impl From<f64> for Number {
    fn from(x: f64) -> Number {
        Number::float(x)
    }
}

impl Default for Number {
    fn default() -> Number {
        Number::ZERO
    }
}

impl Zero for Number {
    fn zero() -> Number {
        Number::ZERO
    }
    fn is_zero(&self) -> bool {
        Number::is_zero(self)
    }
}

impl One for Number {
    fn one() -> Number {
        Number::ONE
    }
}

impl std::ops::Add for Number {
    type Output = Number;
    fn add(self, o: Number) -> Number {
        Number::add(&self, &o)
    }
}

impl std::ops::Mul for Number {
    type Output = Number;
    fn mul(self, o: Number) -> Number {
        Number::mul(&self, &o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rationals_reduce_and_keep_sign_in_numerator() {
        assert_eq!(Number::rational(2, -4).unwrap(), Number::Small(-1, 2));
        assert_eq!(Number::rational(0, 5).unwrap(), Number::ZERO);
        assert!(Number::rational(1, 0).is_none());
    }

    #[test]
    fn overflow_moves_to_big_and_stays_exact() {
        let big = Number::int(i64::MAX).add(&Number::ONE);
        assert!(matches!(big, Number::Big(_)));
        assert_eq!(big.to_string(), "9223372036854775808");
        // and comes back down exactly
        assert_eq!(big.add(&Number::MINUS_ONE), Number::int(i64::MAX));
        let p = Number::int(3).powi(50).unwrap();
        assert_eq!(p.to_string(), "717897987691852588770249");
        assert_eq!(Number::int(i64::MIN).neg().to_string(), "9223372036854775808");
    }

    #[test]
    fn exact_roots() {
        assert_eq!(Number::rational(4, 9).unwrap().exact_root(2), Number::rational(2, 3));
        assert_eq!(Number::int(2).exact_root(2), None);
        assert_eq!(Number::int(27).exact_root(3), Some(Number::int(3)));
    }

    #[test]
    fn ordering_is_by_value() {
        assert_eq!(Number::rational(1, 3).unwrap().cmp_value(&Number::rational(1, 2).unwrap()), Ordering::Less);
        assert_eq!(Number::float(0.5).cmp_value(&Number::rational(1, 2).unwrap()), Ordering::Greater);
    }
}
