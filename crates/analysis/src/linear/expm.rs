//! The matrix exponential with its work bounded by construction: scaling
//! and squaring over the degree-13 Padé approximant (Higham 2005, the
//! algorithm of scipy's and MATLAB's `expm`), for a matrix whose 1-norm is
//! at most [`NORM_BOUND`], so that it takes at most [`MAX_SQUARINGS`]
//! squarings. nalgebra's `exp` derives its count from powers of the matrix
//! and takes `u64::MAX` of them (never returns) once those overflow, near
//! a norm of 1e38.

use nalgebra::DMatrix;

/// The largest 1-norm taken: the exponential's relative error is about
/// `|M| 2^-53` (its condition number is at least `|M|`), 1e-7 here;
/// past it the result has no digit a user could rely on.
pub const NORM_BOUND: f64 = 1e9;

/// The 1-norm up to which the Padé approximant of degree 13 alone is
/// accurate to the unit roundoff (Higham 2005, table 2.3).
const THETA_13: f64 = 5.371_920_351_148_152;

/// The most squarings: `ceil(log2(NORM_BOUND / THETA_13))`.
pub const MAX_SQUARINGS: u32 = 28;

/// The coefficients of the degree-13 Padé approximant's numerator.
const B: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// Why no exponential was computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExpmError {
    /// The matrix has a NaN or infinity, or its 1-norm (held) is over
    /// [`NORM_BOUND`]; refused before any work.
    Norm(f64),
    /// The Padé denominator was singular (it is not for a norm the
    /// scaling brings under `THETA_13`; kept for a matrix of NaNs made by
    /// overflow in the squarings).
    Singular,
}

/// The squarings `expm` takes for a matrix of 1-norm `norm` (at most
/// [`MAX_SQUARINGS`] for a norm up to [`NORM_BOUND`]).
pub fn squarings(norm: f64) -> u32 {
    if norm <= THETA_13 {
        return 0;
    }
    // In [1, 28] for a norm in (THETA_13, NORM_BOUND]: the cast is exact.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let s = (norm / THETA_13)
        .log2()
        .ceil()
        .min(f64::from(MAX_SQUARINGS)) as u32;
    s
}

/// `e^m`, for a square `m` with finite entries and a 1-norm at most
/// [`NORM_BOUND`]: at most [`MAX_SQUARINGS`] squarings, six products and
/// one LU solve beyond them.
pub fn expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, ExpmError> {
    let norm = m.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max);
    if norm.is_nan() || norm > NORM_BOUND || m.iter().any(|v| !v.is_finite()) {
        return Err(ExpmError::Norm(norm));
    }
    let s = squarings(norm);
    let a = m * (-f64::from(s)).exp2();
    let n = a.nrows();
    let ident = DMatrix::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let u_inner = &a6 * (&a6 * B[13] + &a4 * B[11] + &a2 * B[9])
        + &a6 * B[7]
        + &a4 * B[5]
        + &a2 * B[3]
        + &ident * B[1];
    let u = &a * u_inner;
    let v = &a6 * (&a6 * B[12] + &a4 * B[10] + &a2 * B[8])
        + &a6 * B[6]
        + &a4 * B[4]
        + &a2 * B[2]
        + &ident * B[0];
    let mut x = (&v - &u)
        .lu()
        .solve(&(&v + &u))
        .ok_or(ExpmError::Singular)?;
    for _ in 0..s {
        x = &x * &x;
    }
    Ok(x)
}
