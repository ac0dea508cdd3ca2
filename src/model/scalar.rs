//! The scalar the exact chain ([`super::exact`]) is written over: `f64` for the right-hand side,
//! and a forward-mode dual number [`Dual`] for its exact directional derivative (Model
//! Exchange's Jacobian): the same code, so the same equations, differentiated to rounding.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real number for the exact chain's recursion: `f64`, or [`Dual`] carrying a tangent.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant (zero tangent).
    fn c(v: f64) -> Self;
    /// The value (the tangent dropped).
    fn v(self) -> f64;
    /// `(sin self, cos self)` ([`super::sincos`], the same bits on every platform).
    fn sin_cos(self) -> (Self, Self);
    /// A smooth scalar function applied at `self`, given its value `f` and slope `df` at
    /// `self.v()` (the joint law, Eq. 1, whose value comes from its SIMD kernel).
    fn apply(self, f: f64, df: f64) -> Self;
}

impl Scalar for f64 {
    #[inline(always)]
    fn c(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn v(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        super::sincos::sincos(self)
    }
    #[inline(always)]
    fn apply(self, f: f64, _df: f64) -> f64 {
        f
    }
}

/// A forward-mode dual number `v + d ε`, `ε² = 0`: `d` is the directional derivative of `v`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    /// Value.
    pub v: f64,
    /// Tangent (derivative along the chosen direction).
    pub d: f64,
}

impl Dual {
    /// `v + d ε`.
    pub const fn new(v: f64, d: f64) -> Dual {
        Dual { v, d }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}
impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}
impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
}
impl Div for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        let q = self.v / o.v;
        Dual::new(q, (self.d - q * o.d) / o.v)
    }
}
impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}

impl Scalar for Dual {
    #[inline(always)]
    fn c(v: f64) -> Dual {
        Dual::new(v, 0.0)
    }
    #[inline(always)]
    fn v(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sin_cos(self) -> (Dual, Dual) {
        let (s, c) = super::sincos::sincos(self.v);
        (Dual::new(s, c * self.d), Dual::new(c, -s * self.d))
    }
    #[inline(always)]
    fn apply(self, f: f64, df: f64) -> Dual {
        Dual::new(f, df * self.d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_arithmetic_differentiates() {
        // f(x) = sin(x) x / (1 + x²) at x = 0.7: f' by the quotient and product rules
        let x = Dual::new(0.7, 1.0);
        let (s, _) = x.sin_cos();
        let f = s * x / (Dual::c(1.0) + x * x);
        let xv: f64 = 0.7;
        let g = xv.sin() * xv;
        let dg = xv.cos() * xv + xv.sin();
        let h = 1.0 + xv * xv;
        let df = (dg * h - g * 2.0 * xv) / (h * h);
        assert!((f.d - df).abs() < 1e-15, "{} vs {df}", f.d);
    }
}
