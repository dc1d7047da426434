//! Decimal input: `[+-]digits[.digits][(e|E)[+-]digits]` (at least one
//! mantissa digit; also `.5`, `5.`), or `inf`, `infinity`, `nan` in any case,
//! as `f64::from_str` reads them.
//!
//! The first 38 significant digits form an exact integer `M < 2^127`
//! (further digits round it: a relative change below `10^-37`). For
//! `k >= 0`, `M 10^k` is an integer and its nearest double-double is formed
//! exactly (fixed-size big integer). For `k < 0`, an accurate division
//! `M / 10^-k` is corrected by the residual computed exactly in integers,
//! so the result is within about `u^2` of the value (the worst case of a
//! nearest double-double) down to about `10^-290`, where the lower part
//! starts to lose bits to underflow.

use core::fmt;
use core::str::FromStr;

use super::DoubleDouble as DD;
use super::arith::ldexp;
use super::bignum::{Big, fixed, pow10};

/// The error of [`DD::from_str`]: not a decimal literal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParseDoubleDoubleError;

impl fmt::Display for ParseDoubleDoubleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("not a decimal number")
    }
}

impl std::error::Error for ParseDoubleDoubleError {}

impl FromStr for DD {
    type Err = ParseDoubleDoubleError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        DD::from_decimal(s).ok_or(ParseDoubleDoubleError)
    }
}

/// Significant digits kept exactly (10^38 < 2^127).
const KEPT: u32 = 38;

/// The nearest double-double to an integer below 2^127.
fn from_u128(m: u128) -> DD {
    #[allow(clippy::cast_precision_loss)]
    let hi = m as f64;
    // hi <= 2^127 is an integer, and |m - hi| < 2^74.
    #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
    let rest = m as i128 - hi as i128;
    #[allow(clippy::cast_precision_loss)]
    let lo = rest as f64;
    DD::new(hi, lo)
}

/// `m 10^k` for `m < 2^127`.
fn scale(m: u128, k: i64) -> DD {
    if m == 0 {
        return DD::ZERO;
    }
    match k {
        // m >= 1, so 10^k > f64::MAX already overflows.
        309.. => DD::INFINITY,
        // An integer: the nearest pair, exactly.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        0..=308 => {
            let mut b = Big::from_u128(m);
            b.mul_pow10(k as u32);
            b.to_dd()
        }
        #[allow(clippy::cast_possible_truncation)]
        -308..=-1 => {
            let n = k.unsigned_abs() as u32;
            correct(from_u128(m) / pow10(n), m, n)
        }
        // Below 10^-270: the lower part is subnormal, precision is lost anyway.
        #[allow(clippy::cast_possible_truncation)]
        -616..=-309 => from_u128(m) / pow10(308) / pow10((k.unsigned_abs() - 308) as u32),
        // m < 10^38: below the smallest subnormal.
        _ => DD::ZERO,
    }
}

/// `x0 + (m 10^-n - x0)` with the residual formed exactly in integers:
/// for `x0 = N 2^e` (`e < 0`, as `m < 2^127` and `n >= 1`),
/// `m 10^-n - x0 = (m 2^-e - N 10^n) 2^e 10^-n`. The correction is tiny
/// (`~u^2 x0`), so its f64 rounding is `O(u^3)`, and the result is the sum
/// rounded once by an accurate addition: within about `u^2` of the value,
/// as close as a nearest double-double can be in the worst case.
fn correct(x0: DD, m: u128, n: u32) -> DD {
    if !(x0.hi > 0.0 && x0.hi.is_finite()) {
        return x0;
    }
    let (big_n, e) = fixed(x0);
    if e >= 0 {
        return x0;
    }
    let mut a = Big::from_u128(m);
    a.shl(e.unsigned_abs());
    let mut b = Big::from_u128(big_n);
    b.mul_pow10(n);
    let (diff, negative) = a.abs_diff(&b);
    if diff.is_zero() {
        return x0;
    }
    let (f, t) = diff.to_f64_scaled();
    let c = ldexp(f / pow10(n).hi, t + e);
    x0 + if negative { -c } else { c }
}

impl DD {
    /// A decimal literal rounded to a double-double, to within about `u^2`
    /// of its value (module documentation); `None` if `s` is not one.
    #[must_use]
    pub fn from_decimal(s: &str) -> Option<DD> {
        let b = s.as_bytes();
        let (negative, rest) = match b.split_first() {
            Some((b'-', r)) => (true, r),
            Some((b'+', r)) => (false, r),
            _ => (false, b),
        };
        let apply_sign = |v: DD| if negative { -v } else { v };
        if rest.eq_ignore_ascii_case(b"inf") || rest.eq_ignore_ascii_case(b"infinity") {
            return Some(apply_sign(DD::INFINITY));
        }
        if rest.eq_ignore_ascii_case(b"nan") {
            return Some(apply_sign(DD::NAN));
        }

        let mut m: u128 = 0;
        let mut kept = 0_u32;
        let mut exp10: i64 = 0;
        let mut any_digit = false;
        let mut seen_point = false;
        let mut round_digit: Option<u8> = None;
        let mut i = 0;
        while let Some(&c) = rest.get(i) {
            match c {
                b'0'..=b'9' => {
                    let d = c - b'0';
                    any_digit = true;
                    if kept < KEPT {
                        if m != 0 || d != 0 {
                            m = m * 10 + u128::from(d);
                            kept += 1;
                        }
                        if seen_point {
                            exp10 -= 1;
                        }
                    } else {
                        if !seen_point {
                            exp10 += 1;
                        }
                        round_digit.get_or_insert(d);
                    }
                }
                b'.' if !seen_point => seen_point = true,
                _ => break,
            }
            i += 1;
        }
        if !any_digit {
            return None;
        }
        if let Some(&(b'e' | b'E')) = rest.get(i) {
            i += 1;
            let negative_exp = match rest.get(i) {
                Some(b'-') => {
                    i += 1;
                    true
                }
                Some(b'+') => {
                    i += 1;
                    false
                }
                _ => false,
            };
            let mut e: i64 = 0;
            let mut exp_digits = false;
            while let Some(&c @ b'0'..=b'9') = rest.get(i) {
                // Saturate: any exponent this large over- or underflows.
                e = (e * 10 + i64::from(c - b'0')).min(1_000_000_000);
                exp_digits = true;
                i += 1;
            }
            if !exp_digits {
                return None;
            }
            exp10 = exp10.saturating_add(if negative_exp { -e } else { e });
        }
        if i != rest.len() {
            return None;
        }
        if round_digit.is_some_and(|d| d >= 5) {
            m += 1; // m <= 10^38, no overflow
        }
        Some(apply_sign(scale(m, exp10)))
    }
}
