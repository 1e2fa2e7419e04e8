//! Operator overloads (`&a + &b`, `a * 2`, `-a`, `x / 2.0`), iterator sums and products, and the
//! `num_traits` identities that make `Expr` a nalgebra scalar (`Matrix3<Expr>`, `DMatrix<Expr>`).

use super::expr::Expr;
use super::number::Number;
use super::symbol::Symbol;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

impl From<i64> for Expr {
    fn from(n: i64) -> Expr {
        Expr::int(n)
    }
}
impl From<i32> for Expr {
    fn from(n: i32) -> Expr {
        Expr::int(n as i64)
    }
}
impl From<f64> for Expr {
    fn from(x: f64) -> Expr {
        Expr::float(x)
    }
}
impl From<Number> for Expr {
    fn from(n: Number) -> Expr {
        Expr::number(n)
    }
}
impl From<&Symbol> for Expr {
    fn from(s: &Symbol) -> Expr {
        Expr::symbol(s)
    }
}
impl From<Symbol> for Expr {
    fn from(s: Symbol) -> Expr {
        Expr::symbol(&s)
    }
}
impl From<&Expr> for Expr {
    fn from(e: &Expr) -> Expr {
        e.clone()
    }
}

macro_rules! binop {
    ($tr:ident, $m:ident, $f:ident) => {
        impl $tr<&Expr> for &Expr {
            type Output = Expr;
            fn $m(self, o: &Expr) -> Expr {
                self.$f(o)
            }
        }
        impl $tr<Expr> for Expr {
            type Output = Expr;
            fn $m(self, o: Expr) -> Expr {
                self.$f(&o)
            }
        }
        impl $tr<&Expr> for Expr {
            type Output = Expr;
            fn $m(self, o: &Expr) -> Expr {
                self.$f(o)
            }
        }
        impl $tr<Expr> for &Expr {
            type Output = Expr;
            fn $m(self, o: Expr) -> Expr {
                self.$f(&o)
            }
        }
        binop!(@num $tr, $m, $f, i64);
        binop!(@num $tr, $m, $f, f64);
    };
    (@num $tr:ident, $m:ident, $f:ident, $t:ty) => {
        impl $tr<$t> for Expr {
            type Output = Expr;
            fn $m(self, o: $t) -> Expr {
                self.$f(&Expr::from(o))
            }
        }
        impl $tr<$t> for &Expr {
            type Output = Expr;
            fn $m(self, o: $t) -> Expr {
                self.$f(&Expr::from(o))
            }
        }
        impl $tr<Expr> for $t {
            type Output = Expr;
            fn $m(self, o: Expr) -> Expr {
                Expr::from(self).$f(&o)
            }
        }
        impl $tr<&Expr> for $t {
            type Output = Expr;
            fn $m(self, o: &Expr) -> Expr {
                Expr::from(self).$f(o)
            }
        }
    };
}

binop!(Add, add, add_expr);
binop!(Sub, sub, sub_expr);
binop!(Mul, mul, mul_expr);
binop!(Div, div, div_expr);

macro_rules! assignop {
    ($tr:ident, $m:ident, $f:ident) => {
        impl $tr<Expr> for Expr {
            fn $m(&mut self, o: Expr) {
                *self = self.$f(&o);
            }
        }
        impl $tr<&Expr> for Expr {
            fn $m(&mut self, o: &Expr) {
                *self = self.$f(o);
            }
        }
    };
}

assignop!(AddAssign, add_assign, add_expr);
assignop!(SubAssign, sub_assign, sub_expr);
assignop!(MulAssign, mul_assign, mul_expr);
assignop!(DivAssign, div_assign, div_expr);

impl Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::neg(&self)
    }
}
impl Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        Expr::neg(self)
    }
}

impl std::iter::Sum for Expr {
    fn sum<I: Iterator<Item = Expr>>(it: I) -> Expr {
        let v: Vec<Expr> = it.collect();
        Expr::sum(&v)
    }
}
impl<'a> std::iter::Sum<&'a Expr> for Expr {
    fn sum<I: Iterator<Item = &'a Expr>>(it: I) -> Expr {
        Expr::sum(it)
    }
}
impl std::iter::Product for Expr {
    fn product<I: Iterator<Item = Expr>>(it: I) -> Expr {
        let v: Vec<Expr> = it.collect();
        Expr::product(&v)
    }
}

impl num_traits::Zero for Expr {
    fn zero() -> Expr {
        Expr::zero()
    }
    fn is_zero(&self) -> bool {
        Expr::is_zero(self)
    }
}
impl num_traits::One for Expr {
    fn one() -> Expr {
        Expr::one()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Matrix2, Matrix3, Vector3};

    #[test]
    fn operators_combine_owned_borrowed_and_numbers() {
        let a = Symbol::constant("a").expr();
        let b = Symbol::constant("b").expr();
        assert_eq!(&a + &b, a.clone() + b.clone());
        assert_eq!(&a * 2, 2 * &a);
        assert_eq!(-&a + &a, Expr::zero());
        assert_eq!((&a / 2).to_string(), "a/2");
        assert_eq!((&a * 0.5).to_string(), "0.5*a");
        let mut c = a.clone();
        c += &b;
        c -= &b;
        c *= &a;
        c /= &a;
        assert_eq!(c, a);
        let s: Expr = [a.clone(), b.clone(), a.clone()].into_iter().sum();
        assert_eq!(s, 2 * &a + &b);
    }

    #[test]
    fn nalgebra_matrices_of_expressions() {
        let a = Symbol::constant("a").expr();
        let m = Matrix2::new(a.clone(), Expr::zero(), Expr::zero(), a.clone());
        let m2 = &m * &m;
        assert_eq!(m2[(0, 0)], a.powi(2));
        assert_eq!(m2[(0, 1)], Expr::zero());
        let r = Matrix3::<Expr>::identity() * Vector3::new(a.clone(), Expr::one(), Expr::zero());
        assert_eq!(r[0], a);
        let d = DMatrix::<Expr>::from_element(2, 2, a.clone());
        assert_eq!((&d * &d)[(1, 1)], 2 * a.powi(2));
    }

    fn assert_send_sync<T: Send + Sync>() {}
    #[test]
    fn expr_is_send_and_sync() {
        assert_send_sync::<Expr>();
        assert_send_sync::<Symbol>();
    }
}

// Symbols take part in arithmetic as the expressions they stand for: `&m * &l` rather than
// `m.expr() * l.expr()`.
macro_rules! symbol_binop {
    ($tr:ident, $m:ident, $f:ident) => {
        impl<T: Into<Expr>> $tr<T> for &Symbol {
            type Output = Expr;
            fn $m(self, o: T) -> Expr {
                self.expr().$f(&o.into())
            }
        }
        impl<T: Into<Expr>> $tr<T> for Symbol {
            type Output = Expr;
            fn $m(self, o: T) -> Expr {
                self.expr().$f(&o.into())
            }
        }
        impl $tr<&Symbol> for Expr {
            type Output = Expr;
            fn $m(self, o: &Symbol) -> Expr {
                self.$f(&o.expr())
            }
        }
        impl $tr<&Symbol> for &Expr {
            type Output = Expr;
            fn $m(self, o: &Symbol) -> Expr {
                self.$f(&o.expr())
            }
        }
        impl $tr<&Symbol> for i64 {
            type Output = Expr;
            fn $m(self, o: &Symbol) -> Expr {
                Expr::from(self).$f(&o.expr())
            }
        }
        impl $tr<&Symbol> for f64 {
            type Output = Expr;
            fn $m(self, o: &Symbol) -> Expr {
                Expr::from(self).$f(&o.expr())
            }
        }
    };
}

symbol_binop!(Add, add, add_expr);
symbol_binop!(Sub, sub, sub_expr);
symbol_binop!(Mul, mul, mul_expr);
symbol_binop!(Div, div, div_expr);

impl Neg for &Symbol {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.expr().neg()
    }
}

impl Neg for Symbol {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.expr().neg()
    }
}
