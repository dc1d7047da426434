//! Exact Jacobians of the reference model by forward-mode dual numbers
//! (num-dual): each column is the derivative carried by one seeded dual
//! component; and those of the test masses' residual acceleration.

use nalgebra::{SMatrix, SVector};
use num_dual::{DualSVec64, jacobian};

use crate::forces::{RESIDUALS, loads};
use crate::params::Params;
use crate::reference::rhs;
use crate::scalar::Real;
use crate::state::{Control, Disturbance, NU, NW, NX, State};

/// df/dx, df/du and df/dw as dense matrices.
#[derive(Clone, Debug, PartialEq)]
pub struct Jacobians {
    /// `df/dx` (NX x NX).
    pub x: SMatrix<f64, NX, NX>,
    /// `df/du` (NX x NU).
    pub u: SMatrix<f64, NX, NU>,
    /// `df/dw` (NX x NW).
    pub w: SMatrix<f64, NX, NW>,
}

fn lift<const N: usize, const D: usize>(v: &[f64; N]) -> [DualSVec64<D>; N] {
    v.map(DualSVec64::from_re)
}

/// `df/dx` (NX x NX) of the reference.
pub fn dfdx(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &Params<f64>,
) -> SMatrix<f64, NX, NX> {
    let f = |xd: SVector<DualSVec64<NX>, NX>| {
        SVector::from(rhs(
            DualSVec64::from_re(t),
            &xd.into(),
            &lift(u),
            &lift(w),
            p,
        ))
    };
    jacobian(f, &SVector::from(*x)).1
}

/// `df/du` (NX x NU) of the reference.
pub fn dfdu(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &Params<f64>,
) -> SMatrix<f64, NX, NU> {
    let f = |ud: SVector<DualSVec64<NU>, NU>| {
        SVector::from(rhs(
            DualSVec64::from_re(t),
            &lift(x),
            &ud.into(),
            &lift(w),
            p,
        ))
    };
    jacobian(f, &SVector::from(*u)).1
}

/// `df/dw` (NX x NW) of the reference.
pub fn dfdw(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &Params<f64>,
) -> SMatrix<f64, NX, NW> {
    let f = |wd: SVector<DualSVec64<NW>, NW>| {
        SVector::from(rhs(
            DualSVec64::from_re(t),
            &lift(x),
            &lift(u),
            &wd.into(),
            p,
        ))
    };
    jacobian(f, &SVector::from(*w)).1
}

/// All three Jacobians of the reference at (t, x, u, w).
pub fn reference_jacobians(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &Params<f64>,
) -> Jacobians {
    Jacobians {
        x: dfdx(t, x, u, w, p),
        u: dfdu(t, x, u, w, p),
        w: dfdw(t, x, u, w, p),
    }
}

/// [`crate::forces::Loads::residual_acceleration`] at (x, u, w)
/// (docs/model.md section 5).
fn residual_acceleration<T: Real>(
    x: &[T; NX],
    u: &[T; NU],
    w: &[T; NW],
    p: &Params<f64>,
) -> [T; RESIDUALS] {
    loads(
        &State::from_flat(x),
        &Control::from_flat(u),
        &Disturbance::from_flat(w),
        p,
    )
    .residual_acceleration(p.m_m)
}

/// d(residual)/dx, d/du and d/dw of the residual acceleration.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualJacobians {
    /// d(residual)/dx [m/s^2 per state unit].
    pub x: SMatrix<f64, RESIDUALS, NX>,
    /// d(residual)/du [m/s^2 per input unit].
    pub u: SMatrix<f64, RESIDUALS, NU>,
    /// d(residual)/dw [m/s^2 per disturbance unit].
    pub w: SMatrix<f64, RESIDUALS, NW>,
}

/// The residual acceleration's exact Jacobians at (x, u, w).
pub fn residual_jacobians(
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &Params<f64>,
) -> ResidualJacobians {
    let by_x = |xd: SVector<DualSVec64<NX>, NX>| {
        SVector::from(residual_acceleration(&xd.into(), &lift(u), &lift(w), p))
    };
    let by_u = |ud: SVector<DualSVec64<NU>, NU>| {
        SVector::from(residual_acceleration(&lift(x), &ud.into(), &lift(w), p))
    };
    let by_w = |wd: SVector<DualSVec64<NW>, NW>| {
        SVector::from(residual_acceleration(&lift(x), &lift(u), &wd.into(), p))
    };
    ResidualJacobians {
        x: jacobian(by_x, &SVector::from(*x)).1,
        u: jacobian(by_u, &SVector::from(*u)).1,
        w: jacobian(by_w, &SVector::from(*w)).1,
    }
}
