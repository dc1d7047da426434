//! The one scalar trait of the hand-written model, so that each piece of
//! math is written once: f64 (the reference, driven inputs), forward-mode
//! dual numbers over f64 (num-dual: exact Jacobians of the reference) and
//! [`DoubleDouble`](crate::double_double::DoubleDouble) (the absolute path).
//! nalgebra's fixed-size vectors and matrices hold any of them (products,
//! cross products, dot products); norms are `dot(..).sqrt()`.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_dual::DualNum;

/// A real number type: f64, a dual number over f64, or a wider type for
/// reference runs.
pub trait Real:
    Copy
    + Debug
    + PartialOrd
    + nalgebra::Scalar
    + num_traits::Zero
    + num_traits::One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The nearest value to `v` (exact: every type here contains f64).
    fn from_f64(v: f64) -> Self;
    /// The nearest f64 (a dual number's value, its real part).
    fn to_f64(self) -> f64;
    /// `n / d` rounded once to this type, for method coefficients.
    fn ratio(n: i64, d: i64) -> Self;
    /// A decimal literal rounded to this type; `None` if it is not one.
    fn from_decimal(s: &str) -> Option<Self>;
    /// The square root, NaN below zero.
    fn sqrt(self) -> Self;
    /// The sine of an angle \[rad\].
    fn sin(self) -> Self;
    /// The cosine of an angle \[rad\].
    fn cos(self) -> Self;
    /// `(sin, cos)`; types with a shared argument reduction override it.
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// `|x|`.
    fn abs(self) -> Self {
        if self < Self::zero() { -self } else { self }
    }
}

/// f64 and every dual number over it: num-dual's `DualNum` already has the
/// functions, with f64's own for f64.
impl<D: DualNum<Primitive = f64> + Copy> Real for D {
    fn from_f64(v: f64) -> Self {
        D::from(v)
    }
    fn to_f64(self) -> f64 {
        self.re()
    }
    // Exact for the coefficients used (|n|, |d| < 2^53): one division, one rounding.
    #[allow(clippy::cast_precision_loss)]
    fn ratio(n: i64, d: i64) -> Self {
        D::from(n as f64 / d as f64)
    }
    fn from_decimal(s: &str) -> Option<Self> {
        s.parse::<f64>().ok().map(D::from)
    }
    fn sqrt(self) -> Self {
        DualNum::sqrt(&self)
    }
    fn sin(self) -> Self {
        DualNum::sin(&self)
    }
    fn cos(self) -> Self {
        DualNum::cos(&self)
    }
    fn sin_cos(self) -> (Self, Self) {
        DualNum::sin_cos(&self)
    }
    fn abs(self) -> Self {
        num_traits::Signed::abs(&self)
    }
}
