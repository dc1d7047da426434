//! sin, cos and atan2 in the style of the QD library (Hida, Li, Bailey,
//! "Library for double-double and quad-double arithmetic", 2007): reduction
//! by pi/16, a table of sin and cos of j*pi/16, and Taylor series on
//! `|t| <= pi/32`.
//!
//! The constants are the nearest double-doubles (or f64, or for pi/16 four
//! non-overlapping f64 parts, 212 bits), printed by
//! `python3 tests/data/make_double_double_reference.py --rust-constants`.

use super::DoubleDouble as DD;
use super::arith::ldexp_dd;
use super::eft::{two_prod, two_sum};

/// pi/16 = P1 + P2 + P3 + P4 + O(2^-220).
const PI_16: [f64; 4] = [
    f64::from_bits(0x3fc9_21fb_5444_2d18),
    f64::from_bits(0x3c61_a626_3314_5c07),
    f64::from_bits(0xb8ef_1976_b7ed_8fbc),
    f64::from_bits(0x3584_cf98_e804_177d),
];
/// RN(16/pi).
const INV_PI_16: f64 = f64::from_bits(0x4014_5f30_6dc9_c883);
/// Below this the argument is its own reduction (t = x, k = 0).
const PI_32: f64 = 0.098_174_770_424_681_04;
/// Above this sin and cos return NaN: k = x 16/pi must stay an i64, and the
/// 212-bit pi/16 leaves a reduction error of order |x| 2^-216.
const MAX_ARG: f64 = 1_152_921_504_606_846_976.0; // 2^60

/// sin(j pi/16), cos(j pi/16) for j = 1..=4.
const SIN_TABLE: [DD; 4] = [
    DD::from_bits(0x3fc8_f8b8_3c69_a60b, 0xbc62_6d19_b9ff_8d82),
    DD::from_bits(0x3fd8_7de2_a6ae_a963, 0xbc67_2ced_d3d5_a610),
    DD::from_bits(0x3fe1_c73b_39ae_68c8, 0x3c8b_25dd_267f_6600),
    DD::from_bits(0x3fe6_a09e_667f_3bcd, 0xbc8b_dd34_13b2_6456),
];
const COS_TABLE: [DD; 4] = [
    DD::from_bits(0x3fef_6297_cff7_5cb0, 0x3c75_6217_2a36_1fd3),
    DD::from_bits(0x3fed_906b_cf32_8d46, 0x3c74_57e6_1023_1ac2),
    DD::from_bits(0x3fea_9b66_290e_a1a3, 0x3c39_f630_e8b6_dac8),
    DD::from_bits(0x3fe6_a09e_667f_3bcd, 0xbc8b_dd34_13b2_6456),
];

const fn neg(x: DD) -> DD {
    DD {
        hi: -x.hi,
        lo: -x.lo,
    }
}

/// sin t = t + t s P(s), s = t^2 <= (pi/32)^2 < 0.0097. In P (about 1/6)
/// the terms of -1/3!, 1/5!, -1/7!, 1/9! are summed in double-double; the
/// rest, `s^4 (-1/11! + s/13! - ...)` below 2.4e-10 in size, is summed in
/// f64 and added once (its error, about 1e-25, moves sin t by 1e-27 |t|
/// times s: below 0.1 u^2). The first term left out, s^9/21!, is below
/// 2^-130.
const SIN_DD: [DD; 4] = [
    neg(DD::from_bits(0x3fc5_5555_5555_5555, 0x3c65_5555_5555_5555)),
    DD::from_bits(0x3f81_1111_1111_1111, 0x3c01_1111_1111_1111),
    neg(DD::from_bits(0x3f2a_01a0_1a01_a01a, 0x3b6a_01a0_1a01_a01a)),
    DD::from_bits(0x3ec7_1de3_a556_c734, 0xbb6c_154f_8ddc_6c00),
];
/// -1/11!, 1/13!, -1/15!, 1/17!, -1/19!.
const SIN_F64: [f64; 5] = [
    -f64::from_bits(0x3e5a_e645_67f5_44e4),
    f64::from_bits(0x3de6_1246_13a8_6d09),
    -f64::from_bits(0x3d6a_e7f3_e733_b81f),
    f64::from_bits(0x3ce9_52c7_7030_ad4a),
    -f64::from_bits(0x3c62_f49b_4681_4157),
];
/// cos t = 1 + s Q(s): -1/2!, 1/4!, -1/6!, 1/8!, -1/10! in double-double,
/// then `s^5 (1/12! - s/14! + ...)`, below 2e-11, in f64 (error below
/// 1e-27, times s); the first term left out, s^9/20!, is below 2^-125.
const COS_DD: [DD; 5] = [
    DD::from_f64(-0.5),
    DD::from_bits(0x3fa5_5555_5555_5555, 0x3c45_5555_5555_5555),
    neg(DD::from_bits(0x3f56_c16c_16c1_6c17, 0xbbef_49f4_9f49_f49f)),
    DD::from_bits(0x3efa_01a0_1a01_a01a, 0x3b3a_01a0_1a01_a01a),
    neg(DD::from_bits(0x3e92_7e4f_b778_9f5c, 0x3b3c_bbc0_5b4f_a99a)),
];
/// 1/12!, -1/14!, 1/16!, -1/18!.
const COS_F64: [f64; 4] = [
    f64::from_bits(0x3e21_eed8_eff8_d898),
    -f64::from_bits(0x3da9_3974_a8c0_7c9d),
    f64::from_bits(0x3d2a_e7f3_e733_b81f),
    -f64::from_bits(0x3ca6_8278_63b9_7d97),
];

/// `x - k pi/16` for an integer-valued `k` with `|x - k pi/16| <~ |x|`.
///
/// Every product `k P_i` is split exactly (TwoProd), `xh - k P1` is exact
/// (Sterbenz: `k P1` is within a factor 2 of `xh` when `k != 0`), and the
/// terms are added from the largest group down, so the result is accurate
/// to `u^2 |t| + O(u^3 |x|)` (plus `|k| 2^-216` from the 212-bit pi/16).
#[inline]
fn sub_multiple(x: DD, k: f64) -> DD {
    let (a1, b1) = two_prod(k, PI_16[0]);
    let (a2, b2) = two_prod(k, PI_16[1]);
    let (a3, b3) = two_prod(k, PI_16[2]);
    let a4 = k * PI_16[3];
    let e = x.hi - a1;
    // Terms of order u|x|, then u^2|x|, then u^3|x|.
    let (mh, m1) = two_sum(x.lo, -b1);
    let (mh, m2) = two_sum(mh, -a2);
    let low = (m1 + m2) + ((-b2 - a3) + (-b3 - a4));
    let (th, tl) = two_sum(e, mh);
    let (hi, lo) = two_sum(th, tl + low);
    DD { hi, lo }
}

/// The nearest integer (ties to even below 2^51) without a library call
/// (`f64::round` is one on x86-64 without SSE4.1).
#[inline]
fn nearest_integer(v: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    if v.abs() < 4_503_599_627_370_496.0 {
        (v + MAGIC) - MAGIC
    } else {
        v // already an integer (or not finite)
    }
}

/// `x = k pi/16 + t` with `|t| <= pi/32 (1 + 2^-50)` and `k` integer-valued.
#[inline]
fn reduce(x: DD) -> (f64, DD) {
    if x.hi.abs() <= PI_32 {
        return (0.0, x);
    }
    let k = nearest_integer(x.hi * INV_PI_16);
    let t = sub_multiple(x, k);
    // RN(xh 16/pi) is off by more than 1/2 only for |x| beyond ~2^48.
    let k2 = nearest_integer(t.hi * INV_PI_16);
    if k2 == 0.0 {
        (k, t)
    } else {
        (k + k2, sub_multiple(t, k2))
    }
}

/// `c[0] + s (c[1] + ... + s (c[N-1] + s.hi tail(s.hi)))`: the tail by
/// Horner in f64, added to the last double-double coefficient once.
#[inline]
fn series<const N: usize, const M: usize>(s: DD, c: &[DD; N], tail: &[f64; M]) -> DD {
    let sh = s.hi;
    let t = tail.iter().rev().fold(0.0, |acc, &k| k + sh * acc);
    let Some((last, rest)) = c.split_last() else {
        return DD::from_f64(t);
    };
    rest.iter().rev().fold(*last + sh * t, |p, &k| k + s * p)
}

/// sin t and cos t for `|t| <= pi/32`: the last operation of each is the
/// addition of a small correction to `t` or to 1, so its relative error is
/// that of one accurate addition plus `0.002` times that of the series.
#[inline]
fn sin_cos_small(t: DD) -> (DD, DD) {
    let s = t.square();
    let sin = t + t * (s * series(s, &SIN_DD, &SIN_F64));
    let cos = DD::ONE + s * series(s, &COS_DD, &COS_F64);
    (sin, cos)
}

impl DD {
    /// `(sin x, cos x)`. Relative error a few `u^2` (see
    /// `tests/double_double.rs`); within `2^-53 |x|` of a zero the error is
    /// at most about `2^-106 * 2^-53 |x|` absolute, from the reduction.
    /// Non-finite arguments, and `|x| > 2^60`, give NaN.
    #[must_use]
    pub fn sin_cos(self) -> (DD, DD) {
        if self.hi.is_nan() || self.hi.abs() > MAX_ARG {
            return (DD::NAN, DD::NAN);
        }
        if self.hi == 0.0 {
            return (self, DD::ONE); // keeps the sign of zero
        }
        let (k, t) = reduce(self);
        let (st, ct) = sin_cos_small(t);
        // x = (8q + j) pi/16 + t (mod 2 pi) with j in -4..=3; k is an
        // integer below 2^63 in magnitude, so the cast is exact.
        #[allow(clippy::cast_possible_truncation)]
        let m = (k as i64).rem_euclid(32);
        let q = (m + 4) / 8;
        let j = m - 8 * q;
        let (sa, ca) = if j == 0 {
            (st, ct)
        } else {
            #[allow(clippy::cast_possible_truncation)]
            let i = (j.unsigned_abs() as usize).wrapping_sub(1) & 3;
            let (sj, cj) = (SIN_TABLE[i], COS_TABLE[i]);
            let sj = if j < 0 { -sj } else { sj };
            (sj * ct + cj * st, cj * ct - sj * st)
        };
        match q & 3 {
            0 => (sa, ca),
            1 => (ca, -sa),
            2 => (-sa, -ca),
            _ => (-ca, sa),
        }
    }

    /// sin x (see [`DD::sin_cos`]).
    #[must_use]
    pub fn sin(self) -> DD {
        self.sin_cos().0
    }

    /// cos x (see [`DD::sin_cos`]).
    #[must_use]
    pub fn cos(self) -> DD {
        self.sin_cos().1
    }

    /// The angle of the point `(x, y)` in `(-pi, pi]`, IEEE conventions for
    /// zeros and infinities (`self` is y, as in `f64::atan2`).
    ///
    /// One Newton step from `z0 = atan2(yh, xh)` in f64 (error `d <~ 4u`):
    /// with `x = r cos z`, `y = r sin z`,
    /// `(y cos z0 - x sin z0) / (y sin z0 + x cos z0) = tan(z - z0)`
    /// exactly, so `z0 + tan(z - z0) = z + O(d^3)`. The rounding errors are
    /// those of sin/cos of z0 and of the double-double products, a few `u^2`
    /// relative to the angle (the numerator terms are of order `|y| |x| / r`).
    #[must_use]
    pub fn atan2(self, x: DD) -> DD {
        let y = self;
        if y.hi.is_nan() || x.hi.is_nan() {
            return DD::NAN;
        }
        if y.hi.is_infinite() || x.hi.is_infinite() {
            // Replace infinities by +-1 and finite values by signed zeros.
            let unit = |v: DD| {
                if v.hi.is_infinite() {
                    DD::from_f64(v.hi.signum())
                } else {
                    DD::from_f64(0.0_f64.copysign(v.hi))
                }
            };
            return unit(y).atan2(unit(x));
        }
        if y.hi == 0.0 {
            // atan2(+-0, x) = +-0 for x > +0 or x = +0, +-pi for x < 0 or x = -0.
            return if x.hi.is_sign_negative() {
                if y.hi.is_sign_negative() {
                    -DD::PI
                } else {
                    DD::PI
                }
            } else {
                y
            };
        }
        if x.hi == 0.0 {
            return if y.hi < 0.0 {
                -DD::FRAC_PI_2
            } else {
                DD::FRAC_PI_2
            };
        }
        // The angle does not depend on the scale: bring max(|x|, |y|) near
        // 1 so that no product below under- or overflows.
        let e = super::arith::exponent(y.hi.abs().max(x.hi.abs()));
        let (y, x) = (ldexp_dd(y, -e), ldexp_dd(x, -e));
        let z0 = y.hi.atan2(x.hi);
        let (s, c) = DD::from_f64(z0).sin_cos();
        let num = y * c - x * s;
        if num.hi == 0.0 {
            return DD::from_f64(z0); // keeps the sign of an underflowed angle
        }
        let den = y * s + x * c;
        DD::from_f64(z0) + num / den
    }
}
