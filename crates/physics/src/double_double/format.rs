//! Decimal output: exact binary-to-decimal conversion of `hi + lo`, then
//! rounding to nearest (ties to even) at the requested digit.
//!
//! `{}` prints the fewest of 32, 33 or 34 significant digits that read back
//! (`from_decimal`) to the same pair, else 34 (which read back to within
//! about `u^2`), trailing zeros dropped: a literal of up to 32 digits prints
//! as itself. `{:.p}` prints `p + 1` significant digits (at most 60).
//! The form is always scientific: `-1.2345e-7`, `1e0`, `0e0`, `inf`, `NaN`.

use core::fmt;

use super::DoubleDouble as DD;
use super::bignum::{Big, fixed};

const MAX_DIGITS: usize = 60;

/// `|x|` correctly rounded to `n` significant digits (`1 <= n <= 60`):
/// the digits `d[0..n]` and the exponent `e` of `d0.d1d2... * 10^e`.
/// `x` finite and non-zero.
fn digits(x: DD, n: usize) -> ([u8; MAX_DIGITS], i32) {
    let n = n.clamp(1, MAX_DIGITS);
    // value = N 2^e2, exactly unless lo has bits below 2^-127 |hi| (which
    // could only matter for a value that close to a rounding boundary).
    let (big_n, e2) = fixed(x.abs());
    let mut b = Big::from_u128(big_n);
    // value = B 10^dexp
    let dexp = if e2 >= 0 {
        b.shl(e2.unsigned_abs());
        0
    } else {
        b.mul_pow5(e2.unsigned_abs());
        e2
    };
    let mut chunks = [0_u64; 52];
    let count = b.drain_decimal_chunks(&mut chunks);
    // Walk the digits from the most significant: the first n, the next one
    // and whether anything non-zero follows.
    let mut d = [0_u8; MAX_DIGITS];
    let (mut taken, mut total) = (0_usize, 0_i32);
    let (mut next, mut sticky) = (0_u8, false);
    for k in (0..count).rev() {
        let mut chunk = [0_u8; 19];
        let mut v = chunks[k];
        for slot in chunk.iter_mut().rev() {
            #[allow(clippy::cast_possible_truncation)]
            {
                *slot = (v % 10) as u8;
            }
            v /= 10;
        }
        let start = if k + 1 == count {
            chunk.iter().position(|&c| c != 0).unwrap_or(18)
        } else {
            0
        };
        for &c in &chunk[start..] {
            total += 1;
            if taken < n {
                d[taken] = c;
                taken += 1;
            } else if taken == n {
                next = c;
                taken += 1;
            } else {
                sticky |= c != 0;
            }
        }
    }
    let mut exp = total - 1 + dexp;
    // Round half to even.
    let last_odd = d[n - 1] % 2 == 1;
    if next > 5 || (next == 5 && (sticky || last_odd)) {
        let mut i = n;
        loop {
            if i == 0 {
                // 99...9 rounded up to 100...0
                d[0] = 1;
                exp += 1;
                break;
            }
            i -= 1;
            if d[i] == 9 {
                d[i] = 0;
            } else {
                d[i] += 1;
                break;
            }
        }
    }
    (d, exp)
}

/// A small stack buffer for one formatted number.
struct Buf {
    b: [u8; 96],
    n: usize,
}

impl Buf {
    fn new() -> Self {
        Self { b: [0; 96], n: 0 }
    }
    fn push(&mut self, c: u8) {
        if let Some(slot) = self.b.get_mut(self.n) {
            *slot = c;
            self.n += 1;
        }
    }
    fn push_str(&mut self, s: &str) {
        s.bytes().for_each(|c| self.push(c));
    }
    fn as_str(&self) -> Result<&str, fmt::Error> {
        core::str::from_utf8(&self.b[..self.n]).map_err(|_| fmt::Error)
    }
}

/// `[-]d.ddd...e<exp>` with `n` significant digits (trailing zeros dropped
/// when `trim`).
fn write_sci(buf: &mut Buf, x: DD, n: usize, trim: bool) {
    if x.hi.is_sign_negative() {
        buf.push(b'-');
    }
    let n = n.clamp(1, MAX_DIGITS);
    let (d, exp) = if x.hi == 0.0 {
        ([0; MAX_DIGITS], 0)
    } else {
        digits(x, n)
    };
    let mut len = n;
    if trim {
        while len > 1 && d[len - 1] == 0 {
            len -= 1;
        }
    }
    buf.push(b'0' + d[0]);
    if len > 1 {
        buf.push(b'.');
        d[1..len].iter().for_each(|&c| buf.push(b'0' + c));
    }
    buf.push(b'e');
    if exp < 0 {
        buf.push(b'-');
    }
    let mut e = [0_u8; 10];
    let mut k = 0;
    let mut v = exp.unsigned_abs();
    loop {
        #[allow(clippy::cast_possible_truncation)]
        {
            e[k] = (v % 10) as u8;
        }
        k += 1;
        v /= 10;
        if v == 0 || k == e.len() {
            break;
        }
    }
    e[..k].iter().rev().for_each(|&c| buf.push(b'0' + c));
}

impl fmt::Display for DD {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut buf = Buf::new();
        if self.hi.is_nan() {
            buf.push_str("NaN");
        } else if self.hi.is_infinite() {
            buf.push_str(if self.hi < 0.0 { "-inf" } else { "inf" });
        } else if let Some(p) = f.precision() {
            write_sci(&mut buf, *self, p.saturating_add(1), false);
        } else {
            for n in 32..=34 {
                buf = Buf::new();
                write_sci(&mut buf, *self, n, true);
                if buf.as_str().ok().and_then(DD::from_decimal) == Some(*self) {
                    break;
                }
            }
        }
        pad(f, buf.as_str()?)
    }
}

/// Writes `s` with the formatter's width, fill and alignment (numbers are
/// right-aligned by default); unlike `Formatter::pad`, the precision does
/// not truncate.
fn pad(f: &mut fmt::Formatter<'_>, s: &str) -> fmt::Result {
    let len = s.chars().count();
    let Some(width) = f.width().filter(|&w| w > len) else {
        return f.write_str(s);
    };
    let fill = width - len;
    let (before, after) = match f.align() {
        Some(fmt::Alignment::Left) => (0, fill),
        Some(fmt::Alignment::Center) => (fill / 2, fill - fill / 2),
        Some(fmt::Alignment::Right) | None => (fill, 0),
    };
    let c = f.fill();
    for _ in 0..before {
        fmt::Write::write_char(f, c)?;
    }
    f.write_str(s)?;
    for _ in 0..after {
        fmt::Write::write_char(f, c)?;
    }
    Ok(())
}

impl fmt::LowerExp for DD {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}
