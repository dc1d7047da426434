//! The arithmetic operators, on the error-free transformations ([`super::eft`]).
//!
//! References:
//! - Knuth, TAOCP vol. 2, 4.2.2 (TwoSum); Dekker, "A floating-point technique
//!   for extending the available precision", Numer. Math. 18 (1971)
//!   (Fast2Sum, Mul12 with Veltkamp's split).
//! - Joldes, Muller, Popescu, "Tight and rigorous error bounds for basic
//!   building blocks of double-word arithmetic", ACM TOMS 44(2), 2017 (JMP);
//!   its proofs for DWPlusFP and the products were corrected (and the
//!   product bounds tightened) by Muller, Rideau, "Formalization of
//!   double-word arithmetic...", ACM TOMS 48(1), 2022 (Coq).
//! - Boldo, Daumas, "Representable correcting terms for possibly underflowing
//!   floating point operations", ARITH 16, 2003: the remainders
//!   `a - RN(a/b)*b` and `a - RN(sqrt(a))^2` are floating-point numbers, so
//!   the residuals below are exact (barring underflow).

use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use super::DoubleDouble as DD;
use super::eft::{fast_two_sum, two_prod, two_sum};

/// `a * b + c`: one rounding with FMA, two without (a library `fma` call
/// is slower than the extra rounding is worth).
#[inline(always)]
fn mul_acc(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

/// The result `(hi, lo)` of an addition, or the special value where `hi` is
/// zero, infinite or NaN: `naive` is the f64 sum of the leading parts, which
/// has the IEEE semantics for signed zeros, infinities and NaN.
#[inline(always)]
fn finish_add(hi: f64, lo: f64, naive: f64) -> DD {
    if hi.is_finite() && hi != 0.0 {
        DD { hi, lo }
    } else {
        add_special(hi, naive)
    }
}

#[cold]
#[inline(never)]
fn add_special(hi: f64, naive: f64) -> DD {
    DD::from_f64(if hi == 0.0 {
        naive // an exact zero: +0, or -0 for -0 + -0
    } else if hi.is_nan() && naive.is_finite() {
        // finite leading parts: the renormalisation overflowed
        f64::INFINITY.copysign(naive)
    } else if hi.is_nan() {
        naive // inf + x, inf - inf, NaN
    } else {
        hi // overflow to infinity
    })
}

/// The special value of a product where the fast path gave a zero, an
/// infinity or NaN in `hi` (`naive` is the f64 product of the leading parts).
#[cold]
#[inline(never)]
fn special(hi: f64, naive: f64) -> DD {
    let hi = if hi.is_nan() || hi == 0.0 { naive } else { hi };
    DD::from_f64(hi)
}

/// `x * 2^k`, exact unless the result overflows or underflows.
pub(super) fn ldexp(mut x: f64, mut k: i32) -> f64 {
    while k > 1000 {
        x *= f64::from_bits(2023_u64 << 52); // 2^1000
        k -= 1000;
    }
    while k < -1000 {
        x *= f64::from_bits(23_u64 << 52); // 2^-1000
        k += 1000;
    }
    #[allow(clippy::cast_sign_loss)]
    let scale = f64::from_bits(((k + 1023) as u64) << 52);
    x * scale
}

/// `x * 2^k` for a double-double (both parts scaled).
pub(super) fn ldexp_dd(x: DD, k: i32) -> DD {
    DD::new(ldexp(x.hi, k), ldexp(x.lo, k))
}

/// The binary exponent `e` with `2^e <= |v| < 2^(e+1)` of a finite non-zero
/// normal `v` (0 for anything else: only used to rescale).
pub(super) fn exponent(v: f64) -> i32 {
    #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
    let biased = ((v.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 || biased == 0x7ff {
        0
    } else {
        biased - 1023
    }
}

impl DD {
    /// AccurateDWPlusDW (JMP Alg. 6): relative error at most `3u^2 + 13u^3`.
    #[inline]
    fn add_dd(self, y: DD) -> DD {
        let (sh, sl) = two_sum(self.hi, y.hi);
        let (th, tl) = two_sum(self.lo, y.lo);
        let c = sl + th;
        let (vh, vl) = fast_two_sum(sh, c);
        let w = tl + vl;
        let (zh, zl) = fast_two_sum(vh, w);
        finish_add(zh, zl, sh)
    }

    /// DWPlusFP (JMP Alg. 4): relative error at most `2u^2`.
    #[inline]
    fn add_f64(self, y: f64) -> DD {
        let (sh, sl) = two_sum(self.hi, y);
        let v = self.lo + sl;
        let (zh, zl) = fast_two_sum(sh, v);
        finish_add(zh, zl, sh)
    }

    /// DWTimesDW3 (JMP Alg. 12): relative error at most `5u^2` with FMA
    /// (JMP's bound; Muller-Rideau tighten it); without FMA the two cross
    /// terms `xh*yl`, `xl*yh` are rounded once more, `u^2` each at most.
    #[inline]
    fn mul_dd(self, y: DD) -> DD {
        let (ch, cl1) = two_prod(self.hi, y.hi);
        let tl0 = self.lo * y.lo;
        let tl1 = mul_acc(self.hi, y.lo, tl0);
        let cl2 = mul_acc(self.lo, y.hi, tl1);
        let cl3 = cl1 + cl2;
        let (zh, zl) = fast_two_sum(ch, cl3);
        if zh.is_finite() && zh != 0.0 {
            DD { hi: zh, lo: zl }
        } else {
            mul_special(self, y, zh, ch)
        }
    }

    /// DWTimesFP3 (JMP Alg. 9): relative error at most `2u^2` with FMA
    /// (`3u^2` without).
    #[inline]
    fn mul_f64(self, y: f64) -> DD {
        let (ch, cl1) = two_prod(self.hi, y);
        let cl3 = mul_acc(self.lo, y, cl1);
        let (zh, zl) = fast_two_sum(ch, cl3);
        if zh.is_finite() && zh != 0.0 {
            DD { hi: zh, lo: zl }
        } else {
            mul_special(self, DD::from_f64(y), zh, ch)
        }
    }

    /// `x / y` by long division: three f64 quotient digits, each residual
    /// computed exactly (Sterbenz, TwoProd, Boldo-Daumas) before rounding.
    ///
    /// With `q1 = RN(xh/yh)`, `r1 = x - q1*y` is a sum of six f64 that is
    /// formed to `O(u^3 |x|)`; `q2 = RN(r1/yh)`, `|q2| <= 3u|q1|`;
    /// `r2 = r1 - q2*y` to `O(u^3 |x|)`; `q3 = RN(r2/yh)`, `|q3| <= 9u^2|q1|`.
    /// So `x/y = q1 + q2 + q3 + O(u^3)|x/y|`, and the only rounding of
    /// order `u^2` is the final `sl + q3`: relative error `u^2 + O(u^3)`.
    #[inline]
    fn div_dd(self, y: DD) -> DD {
        let q1 = self.hi / y.hi;
        if !(q1.is_finite() && q1 != 0.0) {
            return DD::from_f64(q1);
        }
        let (ph, pl) = two_prod(q1, y.hi);
        let (mh, ml) = two_prod(q1, y.lo);
        let e = self.hi - ph; // exact: ph is within a factor 2 of xh
        let (ah, al) = two_sum(self.lo, -mh);
        let (bh, bl) = two_sum(e, -pl);
        let (ch, cl) = two_sum(bh, ah);
        let (r1h, r1l) = two_sum(ch, (bl + cl) + (al - ml));
        let q2 = r1h / y.hi;
        let (ph2, pl2) = two_prod(q2, y.hi);
        let r2 = mul_acc(-q2, y.lo, ((r1h - ph2) - pl2) + r1l);
        let q3 = r2 / y.hi;
        let (sh, sl) = fast_two_sum(q1, q2);
        let (zh, zl) = fast_two_sum(sh, sl + q3);
        if zh.is_finite() {
            DD { hi: zh, lo: zl }
        } else {
            div_special(self, y, q1)
        }
    }

    /// The square root: `s = RN(sqrt(xh))`, the exact residual
    /// `r = x - s^2 = (xh - s^2) + xl` (a TwoSum of two f64), then
    /// `sqrt(s^2 + r) = s + r/(2s) - r^2/(8 s^3) + O(u^3 s)` with the
    /// quotient `r/(2s)` split into `c1 = RN(rh/(2s))` and its exact remainder.
    /// Only the final `zl + (c2 - c1^2/(2s))` is rounded at order `u^2`:
    /// relative error `u^2 + O(u^3)`.
    #[must_use]
    pub fn sqrt(self) -> DD {
        let xh = self.hi;
        if !(xh > 0.0 && xh.is_finite()) {
            // +-0 -> +-0, +inf -> +inf, negative or NaN -> NaN.
            return DD::from_f64(xh.sqrt());
        }
        let s = xh.sqrt();
        let (ph, pl) = two_prod(s, s);
        let e = (xh - ph) - pl; // exact (Sterbenz, then a representable result)
        let (rh, rl) = two_sum(e, self.lo);
        let two_s = 2.0 * s;
        let c1 = rh / two_s;
        let (dh, dl) = two_prod(c1, two_s);
        let rem = (rh - dh) - dl; // exact division remainder
        let c2 = (rem + rl) / two_s;
        let quad = c1 * c1 / two_s;
        let (zh, zl0) = fast_two_sum(s, c1);
        let (zh, zl) = fast_two_sum(zh, zl0 + (c2 - quad));
        DD { hi: zh, lo: zl }
    }

    /// `x * x`.
    #[inline]
    #[must_use]
    pub fn square(self) -> DD {
        self.mul_dd(self)
    }

    /// `1 / x`.
    #[inline]
    #[must_use]
    pub fn recip(self) -> DD {
        DD::ONE.div_dd(self)
    }
}

/// `x` scaled to `[1, 2)` and the exponent taken out, for the slow paths
/// where the plain algorithm failed inside (Veltkamp's split overflows
/// beyond 2^996).
fn unit_scaled(x: DD) -> (DD, i32) {
    let e = exponent(x.hi);
    (ldexp_dd(x, -e), e)
}

#[cold]
#[inline(never)]
fn mul_special(x: DD, y: DD, zh: f64, naive: f64) -> DD {
    if zh.is_nan() && naive.is_finite() && x.hi.is_finite() && y.hi.is_finite() {
        let ((xs, ex), (ys, ey)) = (unit_scaled(x), unit_scaled(y));
        let p = xs.mul_dd(ys);
        return ldexp_dd(p, ex + ey);
    }
    special(zh, naive)
}

#[cold]
#[inline(never)]
fn div_special(x: DD, y: DD, q1: f64) -> DD {
    if x.hi.is_finite() && y.hi.is_finite() {
        let ((xs, ex), (ys, ey)) = (unit_scaled(x), unit_scaled(y));
        let q = xs.div_dd(ys);
        if q.hi.is_finite() && q.hi != 0.0 {
            return ldexp_dd(q, ex - ey);
        }
    }
    DD::from_f64(q1)
}

impl Neg for DD {
    type Output = DD;
    #[inline]
    fn neg(self) -> DD {
        DD {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

/// `f64 - DD`, `f64 / DD` and the DD-f64 forms not covered by one method.
impl DD {
    #[inline]
    fn sub_dd(self, y: DD) -> DD {
        self.add_dd(-y)
    }
    #[inline]
    fn sub_f64(self, y: f64) -> DD {
        self.add_f64(-y)
    }
    #[inline]
    fn div_f64(self, y: f64) -> DD {
        self.div_dd(DD::from_f64(y))
    }
    #[inline]
    fn f64_add(x: f64, y: DD) -> DD {
        y.add_f64(x)
    }
    #[inline]
    fn f64_sub(x: f64, y: DD) -> DD {
        (-y).add_f64(x)
    }
    #[inline]
    fn f64_mul(x: f64, y: DD) -> DD {
        y.mul_f64(x)
    }
    #[inline]
    fn f64_div(x: f64, y: DD) -> DD {
        DD::from_f64(x).div_dd(y)
    }
}

macro_rules! binary_ops {
    ($trait:ident, $method:ident, $assign:ident, $assign_method:ident, $dd:ident, $f:ident, $f_dd:ident) => {
        impl $trait for DD {
            type Output = DD;
            #[inline]
            fn $method(self, y: DD) -> DD {
                self.$dd(y)
            }
        }
        impl $trait<f64> for DD {
            type Output = DD;
            #[inline]
            fn $method(self, y: f64) -> DD {
                self.$f(y)
            }
        }
        impl $trait<DD> for f64 {
            type Output = DD;
            #[inline]
            fn $method(self, y: DD) -> DD {
                DD::$f_dd(self, y)
            }
        }
        impl $assign for DD {
            #[inline]
            fn $assign_method(&mut self, y: DD) {
                *self = self.$dd(y);
            }
        }
        impl $assign<f64> for DD {
            #[inline]
            fn $assign_method(&mut self, y: f64) {
                *self = self.$f(y);
            }
        }
    };
}

binary_ops!(Add, add, AddAssign, add_assign, add_dd, add_f64, f64_add);
binary_ops!(Sub, sub, SubAssign, sub_assign, sub_dd, sub_f64, f64_sub);
binary_ops!(Mul, mul, MulAssign, mul_assign, mul_dd, mul_f64, f64_mul);
binary_ops!(Div, div, DivAssign, div_assign, div_dd, div_f64, f64_div);

impl core::iter::Sum for DD {
    fn sum<I: Iterator<Item = DD>>(iter: I) -> DD {
        iter.fold(DD::ZERO, |a, b| a + b)
    }
}
