//! A fixed-capacity unsigned big integer (no allocation), just enough for
//! exact binary-to-decimal conversion and exact powers of ten.
//!
//! Capacity: 48 limbs of 64 bits. The largest number formed is
//! `N * 5^1148` with `N < 2^127` (a double-double with a subnormal leading
//! part, see `format.rs`): 2793 bits, 44 limbs.

use core::cmp::Ordering;

use super::DoubleDouble as DD;
use super::arith::ldexp;

const LIMBS: usize = 48;

/// Little-endian limbs; `limbs[len..]` are zero.
#[derive(Clone)]
pub(super) struct Big {
    limbs: [u64; LIMBS],
    len: usize,
}

impl Big {
    pub(super) fn from_u128(v: u128) -> Self {
        let mut b = Self {
            limbs: [0; LIMBS],
            len: 0,
        };
        #[allow(clippy::cast_possible_truncation)]
        {
            b.limbs[0] = v as u64;
            b.limbs[1] = (v >> 64) as u64;
        }
        b.len = 2;
        b.trim();
        b
    }

    /// Drops leading zero limbs.
    fn trim(&mut self) {
        while self.len > 0 && self.limbs[self.len - 1] == 0 {
            self.len -= 1;
        }
    }

    pub(super) fn is_zero(&self) -> bool {
        self.len == 0
    }

    /// `self *= m`; a carry beyond the capacity is dropped (never reached
    /// by the callers, see the module comment).
    pub(super) fn mul_small(&mut self, m: u64) {
        let mut carry = 0_u128;
        for limb in &mut self.limbs[..self.len] {
            let p = u128::from(*limb) * u128::from(m) + carry;
            #[allow(clippy::cast_possible_truncation)]
            {
                *limb = p as u64;
            }
            carry = p >> 64;
        }
        if carry != 0 && self.len < LIMBS {
            #[allow(clippy::cast_possible_truncation)]
            {
                self.limbs[self.len] = carry as u64;
            }
            self.len += 1;
        }
    }

    pub(super) fn mul_pow5(&mut self, mut n: u32) {
        const P27: u64 = 7_450_580_596_923_828_125; // 5^27
        while n >= 27 {
            self.mul_small(P27);
            n -= 27;
        }
        self.mul_small(5_u64.pow(n));
    }

    pub(super) fn mul_pow10(&mut self, n: u32) {
        self.mul_pow5(n);
        self.shl(n);
    }

    /// `|self - other|` and whether `self < other`.
    pub(super) fn abs_diff(&self, other: &Big) -> (Big, bool) {
        let (big, small, less) = match self.cmp(other) {
            Ordering::Less => (other, self, true),
            _ => (self, other, false),
        };
        let mut out = big.clone();
        let mut borrow = false;
        for (i, limb) in out.limbs[..big.len].iter_mut().enumerate() {
            let (d1, b1) = limb.overflowing_sub(small.limbs[i]);
            let (d2, b2) = d1.overflowing_sub(u64::from(borrow));
            *limb = d2;
            borrow = b1 || b2;
        }
        out.trim();
        (out, less)
    }

    /// The value as `f * 2^shift` with `f` its top 64 bits (rounded).
    pub(super) fn to_f64_scaled(&self) -> (f64, i32) {
        let shift = self.bit_len().saturating_sub(64);
        #[allow(clippy::cast_possible_truncation)]
        let top = self.bits_from(shift) as u64;
        #[allow(clippy::cast_precision_loss, clippy::cast_possible_wrap)]
        (top as f64, shift as i32)
    }

    /// `self <<= bits`, dropping bits beyond the capacity.
    pub(super) fn shl(&mut self, bits: u32) {
        let limbs = (bits / 64) as usize;
        let off = bits % 64;
        if self.len == 0 {
            return;
        }
        let mut out = [0_u64; LIMBS];
        for i in (0..self.len).rev() {
            let v = self.limbs[i];
            if let Some(slot) = out.get_mut(i + limbs) {
                *slot |= v << off;
            }
            if off != 0
                && let Some(slot) = out.get_mut(i + limbs + 1)
            {
                *slot |= v >> (64 - off);
            }
        }
        self.limbs = out;
        self.len = (self.len + limbs + 1).min(LIMBS);
        self.trim();
    }

    /// `self /= d`, returning the remainder (`d > 0`).
    pub(super) fn divrem_small(&mut self, d: u64) -> u64 {
        let d = u128::from(d.max(1));
        let mut rem = 0_u128;
        for limb in self.limbs[..self.len].iter_mut().rev() {
            let cur = (rem << 64) | u128::from(*limb);
            #[allow(clippy::cast_possible_truncation)]
            {
                *limb = (cur / d) as u64;
            }
            rem = cur % d;
        }
        self.trim();
        #[allow(clippy::cast_possible_truncation)]
        let r = rem as u64;
        r
    }

    fn bit_len(&self) -> u32 {
        match self.len.checked_sub(1) {
            None => 0,
            #[allow(clippy::cast_possible_truncation)]
            Some(top) => top as u32 * 64 + (64 - self.limbs[top].leading_zeros()),
        }
    }

    /// Bits `[shift, shift + 128)` as a u128.
    fn bits_from(&self, shift: u32) -> u128 {
        let at = |i: usize| u128::from(self.limbs.get(i).copied().unwrap_or(0));
        let i = (shift / 64) as usize;
        let off = shift % 64;
        let lo = at(i) | (at(i + 1) << 64);
        if off == 0 {
            lo
        } else {
            (lo >> off) | (at(i + 2) << (128 - off))
        }
    }

    /// Whether any bit below `shift` is set.
    fn any_below(&self, shift: u32) -> bool {
        let i = (shift / 64) as usize;
        let off = shift % 64;
        let full = self.limbs[..i.min(LIMBS)].iter().any(|&l| l != 0);
        let part = off != 0
            && self
                .limbs
                .get(i)
                .is_some_and(|&l| l & ((1 << off) - 1) != 0);
        full || part
    }

    /// The nearest double-double `(RN(B), RN(B - RN(B)))` (infinite past
    /// the f64 range).
    pub(super) fn to_dd(&self) -> DD {
        let len = self.bit_len();
        let shift = len.saturating_sub(126);
        // The top 126 bits with the rest jammed into the last one: rounding
        // at 53 bits, and of the remainder, then sees the right side of
        // every tie.
        let mut top = self.bits_from(shift) & ((1_u128 << 126) - 1);
        if self.any_below(shift) {
            top |= 1;
        }
        #[allow(clippy::cast_precision_loss)]
        let hi = top as f64;
        #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
        let rest = top as i128 - hi as i128;
        #[allow(clippy::cast_precision_loss)]
        let lo = rest as f64;
        #[allow(clippy::cast_possible_wrap)]
        let shift = shift as i32;
        DD::new(ldexp(hi, shift), ldexp(lo, shift))
    }

    /// The decimal digits in chunks of 19 (least significant first) into
    /// `out`; returns the number of chunks. Consumes the value.
    pub(super) fn drain_decimal_chunks(&mut self, out: &mut [u64; 52]) -> usize {
        const TEN19: u64 = 10_000_000_000_000_000_000;
        let mut n = 0;
        while !self.is_zero() && n < out.len() {
            out[n] = self.divrem_small(TEN19);
            n += 1;
        }
        n
    }
}

impl PartialEq for Big {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Big {}

impl PartialOrd for Big {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Big {
    fn cmp(&self, other: &Self) -> Ordering {
        self.len.cmp(&other.len).then_with(|| {
            self.limbs[..self.len]
                .iter()
                .rev()
                .cmp(other.limbs[..other.len].iter().rev())
        })
    }
}

/// A positive finite double-double as `N 2^e`, `N < 2^127`: `hi` exactly,
/// `lo` rounded to a multiple of `2^(exponent(hi) - 126)` (a change of at
/// most `2^-127` relative, none where `lo` has no bits that low).
pub(super) fn fixed(x: DD) -> (u128, i32) {
    let bits = x.hi.to_bits();
    let biased = (bits >> 52) & 0x7ff;
    let frac = bits & ((1 << 52) - 1);
    #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
    let (mh, eh) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased as i32 - 1075)
    };
    // |lo| <= ulp(hi)/2 = 2^(eh-1), so |l| <= 2^73.
    #[allow(clippy::cast_possible_truncation)]
    let l = ldexp(x.lo, 74 - eh).round() as i128;
    #[allow(clippy::cast_sign_loss)]
    let n = ((i128::from(mh) << 74) + l) as u128;
    (n, eh - 74)
}

/// `10^n` as the nearest double-double (exact for `n <= 44`).
pub(super) fn pow10(n: u32) -> DD {
    const EXACT: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    match n {
        0..=22 => DD::from_f64(EXACT[n as usize]),
        // 10^n = 2^n 5^n with 5^44 < 2^106: the exact product of two f64.
        23..=44 => {
            let (p, e) = super::eft::two_prod(1e22, EXACT[(n - 22) as usize]);
            DD::new(p, e)
        }
        _ => {
            let mut b = Big::from_u128(1);
            b.mul_pow10(n);
            b.to_dd()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powers_of_ten_are_the_nearest_pairs() {
        // 10^23 = 99999999999999991611392 + 8388608 exactly.
        let p = pow10(23);
        assert_eq!((p.hi, p.lo), (1e23, 8_388_608.0));
        let q = pow10(45);
        let mut b = Big::from_u128(1);
        b.mul_pow5(45);
        b.shl(45);
        assert_eq!(b.to_dd(), q);
        let (d, less) = Big::from_u128(5).abs_diff(&Big::from_u128(1 << 64));
        assert!(less);
        assert_eq!(d.to_f64_scaled(), (18_446_744_073_709_551_611.0, 0));
        assert!(pow10(400).hi.is_infinite());
    }

    #[test]
    fn decimal_chunks() {
        let mut b = Big::from_u128(123_456_789_012_345_678_901_234_567_890);
        let mut out = [0; 52];
        assert_eq!(b.drain_decimal_chunks(&mut out), 2);
        assert_eq!(out[0], 2_345_678_901_234_567_890);
        assert_eq!(out[1], 12_345_678_901);
    }
}
