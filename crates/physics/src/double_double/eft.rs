//! The error-free transformations of f64 pairs (Knuth's TwoSum, Dekker's
//! Fast2Sum, TwoProd) that the type, its operators, its functions and its
//! parser build on (references in `arith.rs`).

/// TwoSum (Knuth; Moller 1965): `s + e = a + b` exactly, `s = RN(a + b)`.
#[inline(always)]
pub(super) const fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// Fast2Sum (Dekker): `s + e = a + b` exactly when `a = 0` or the exponent
/// of `a` is at least that of `b` (in particular when `|a| >= |b|`).
#[inline(always)]
pub(super) const fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let e = b - (s - a);
    (s, e)
}

/// TwoProd: `p + e = a * b` exactly, `p = RN(a * b)` (no under/overflow).
#[cfg(target_feature = "fma")]
#[inline(always)]
pub(super) fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// TwoProd without FMA: Dekker's Mul12 on Veltkamp's split (exact for
/// `|a|, |b| < 2^996`; beyond, the callers' slow paths rescale).
#[cfg(not(target_feature = "fma"))]
#[inline(always)]
pub(super) fn two_prod(a: f64, b: f64) -> (f64, f64) {
    #[inline(always)]
    fn split(a: f64) -> (f64, f64) {
        let c = 134_217_729.0 * a; // 2^27 + 1
        let h = c - (c - a);
        (h, a - h)
    }
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}
