//! Double-double ("double-word") arithmetic for the absolute path: a real
//! number held as the unevaluated sum `hi + lo` of two f64, about 106 bits
//! (32 decimal digits) of precision.
//!
//! Invariant: `hi = RN(hi + lo)` (round to nearest), so `|lo| <= ulp(hi)/2`
//! and the pair is unique for its value; the fields are private and every
//! operation returns such a pair, which makes `==` and the (hi, lo)
//! lexicographic order agree with the value. Non-finite values have
//! `lo = 0`, and NaN and infinities propagate as in f64. Nothing here panics,
//! allocates or uses `unsafe`.
//!
//! Error bounds are relative, in units of `u = 2^-53`; the acceptance bound
//! of the tests is `2^-103 = 8u^2` (31 significant digits). "Observed" is the
//! worst case over the reference cases of `tests/double_double.rs`.
//!
//! | operation | algorithm | bound |
//! |---|---|---|
//! | `+`, `-` | Joldes-Muller-Popescu 2017 (JMP) AccurateDWPlusDW, Alg. 6 | `3u^2 + 13u^3` |
//! | `+ f64` | JMP DWPlusFP, Alg. 4 | `2u^2` |
//! | `*` | JMP DWTimesDW3, Alg. 12 | `5u^2` with FMA; `7u^2` without (two more roundings) |
//! | `* f64` | JMP DWTimesFP3, Alg. 9 | `2u^2` with FMA; `3u^2` without |
//! | `/` | long division, three f64 digits, exact residuals (`arith.rs`) | `u^2 + O(u^3)` |
//! | `sqrt` | one Newton step with exact residuals (`arith.rs`) | `u^2 + O(u^3)` |
//! | `sin`, `cos` | QD-style: pi/16 reduction (212-bit pi), table, Taylor (`trig.rs`) | observed `2.2u^2` |
//! | `atan2` | f64 seed, one cubically convergent Newton step (`trig.rs`) | observed `2.8u^2` |
//! | `from_decimal` | exact integers, exact residual correction (`parse.rs`) | about `u^2` |
//! | `Display` | exact binary-to-decimal conversion (`format.rs`) | correctly rounded |
//!
//! Below about `2^-969` (`1e-292`) the lower part loses bits to underflow,
//! as for any double-double; results are then only as good as those bits.
//!
//! The error-free product uses a fused multiply-add where the target has one
//! (`-C target-feature=+fma`, or `-C target-cpu=native` on a CPU with FMA):
//! that roughly halves the cost of `*`, `/` and `sqrt`. Otherwise it is
//! Dekker's product on Veltkamp's split, exact as well; a library `fma` call
//! would be slower than both.

mod arith;
mod bignum;
mod format;
mod parse;
mod trig;

pub use parse::ParseDoubleDoubleError;

use crate::scalar::Real;

/// A double-double number `hi + lo` with `hi = RN(hi + lo)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct DoubleDouble {
    hi: f64,
    lo: f64,
}

impl DoubleDouble {
    /// 0, exactly.
    pub const ZERO: Self = Self::from_f64(0.0);
    /// 1, exactly.
    pub const ONE: Self = Self::from_f64(1.0);
    /// Not a number (`hi` is f64's NaN).
    pub const NAN: Self = Self::from_f64(f64::NAN);
    /// Positive infinity.
    pub const INFINITY: Self = Self::from_f64(f64::INFINITY);
    /// Negative infinity.
    pub const NEG_INFINITY: Self = Self::from_f64(f64::NEG_INFINITY);
    /// pi, correctly rounded to a double-double (the pair nearest to pi).
    pub const PI: Self = trig::PI;
    /// 2 pi.
    pub const TAU: Self = trig::TAU;
    /// pi / 2.
    pub const FRAC_PI_2: Self = trig::FRAC_PI_2;

    /// `hi + lo`, renormalised (Knuth's TwoSum, exact): any two f64.
    #[inline]
    #[must_use]
    pub const fn new(hi: f64, lo: f64) -> Self {
        let (s, e) = arith::two_sum(hi, lo);
        if s.is_finite() {
            Self { hi: s, lo: e }
        } else {
            Self { hi: s, lo: 0.0 }
        }
    }

    /// A pair already known to satisfy the invariant (constants).
    pub(crate) const fn from_bits(hi: u64, lo: u64) -> Self {
        Self {
            hi: f64::from_bits(hi),
            lo: f64::from_bits(lo),
        }
    }

    /// Exactly `v`.
    #[inline]
    #[must_use]
    pub const fn from_f64(v: f64) -> Self {
        Self { hi: v, lo: 0.0 }
    }

    /// The nearest f64 (`hi`, since `hi = RN(hi + lo)`).
    #[inline]
    #[must_use]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// The leading component, `RN(value)`.
    #[inline]
    #[must_use]
    pub const fn hi(self) -> f64 {
        self.hi
    }

    /// The trailing component, `value - hi` (exact).
    #[inline]
    #[must_use]
    pub const fn lo(self) -> f64 {
        self.lo
    }

    /// True unless the value is infinite or NaN.
    #[inline]
    #[must_use]
    pub const fn is_finite(self) -> bool {
        self.hi.is_finite()
    }

    /// True for NaN.
    #[inline]
    #[must_use]
    pub const fn is_nan(self) -> bool {
        self.hi.is_nan()
    }

    /// True for negative values, -0 and NaNs with the sign bit set (as f64).
    #[inline]
    #[must_use]
    pub const fn is_sign_negative(self) -> bool {
        self.hi.is_sign_negative()
    }

    /// `|x|` (exact; `abs(-0) = +0`).
    #[inline]
    #[must_use]
    pub fn abs(self) -> Self {
        if self.hi.is_sign_negative() {
            -self
        } else {
            self
        }
    }

    /// `n / d` rounded once (relative error about `u^2`); every i64 is exact.
    #[must_use]
    pub fn from_ratio(n: i64, d: i64) -> Self {
        Self::from_i64(n) / Self::from_i64(d)
    }

    /// Exactly `n` (the nearest f64 and the exact remainder).
    #[must_use]
    pub fn from_i64(n: i64) -> Self {
        // RN(n) is at most 2^63 in magnitude, which i128 holds exactly.
        #[allow(clippy::cast_precision_loss)]
        let hi = n as f64;
        #[allow(clippy::cast_possible_truncation)]
        let rest = i128::from(n) - hi as i128;
        #[allow(clippy::cast_precision_loss)]
        let lo = rest as f64;
        Self { hi, lo }
    }
}

impl From<f64> for DoubleDouble {
    fn from(v: f64) -> Self {
        Self::from_f64(v)
    }
}

impl From<i64> for DoubleDouble {
    fn from(n: i64) -> Self {
        Self::from_i64(n)
    }
}

impl Real for DoubleDouble {
    fn from_f64(v: f64) -> Self {
        Self::from_f64(v)
    }
    fn to_f64(self) -> f64 {
        Self::to_f64(self)
    }
    fn ratio(n: i64, d: i64) -> Self {
        Self::from_ratio(n, d)
    }
    fn from_decimal(s: &str) -> Option<Self> {
        Self::from_decimal(s)
    }
    fn sqrt(self) -> Self {
        Self::sqrt(self)
    }
    fn sin(self) -> Self {
        Self::sin(self)
    }
    fn cos(self) -> Self {
        Self::cos(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        Self::sin_cos(self)
    }
    fn abs(self) -> Self {
        Self::abs(self)
    }
}

impl num_traits::Zero for DoubleDouble {
    fn zero() -> Self {
        Self::ZERO
    }
    fn is_zero(&self) -> bool {
        self.hi == 0.0
    }
}

impl num_traits::One for DoubleDouble {
    fn one() -> Self {
        Self::ONE
    }
}
