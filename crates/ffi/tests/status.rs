//! Every function of the C ABI refuses a null pointer with its status and
//! writes nothing, refuses an index beyond its list, and otherwise agrees
//! with the generated functions it wraps.
// Calling the C ABI is calling unsafe functions with raw pointers.
#![allow(unsafe_code)]

use std::ffi::CStr;
use std::ptr::{null, null_mut};

use dfacs_ffi::*;
use dfacs_generated::{NP, NU, NW, NX, jac_x, rhs_and_jacobians};

fn taiji() -> ([f64; NP], [f64; NX]) {
    let (mut p, mut x) = ([0.0; NP], [0.0; NX]);
    // SAFETY: both point to arrays of the sizes the functions write.
    unsafe {
        assert_eq!(dfacs_taiji_params(p.as_mut_ptr()), DfacsStatus::Ok);
        assert_eq!(
            dfacs_nominal_state(p.as_ptr(), x.as_mut_ptr()),
            DfacsStatus::Ok
        );
    }
    (p, x)
}

#[test]
fn null_pointers_and_bad_indices_are_refused() {
    let (p, x) = taiji();
    let (u, w) = ([0.0; NU], [0.0; NW]);
    let mut out = [7.0; NX * NX];
    let o = out.as_mut_ptr();
    // SAFETY: every non-null pointer points to an array large enough.
    unsafe {
        assert_eq!(dfacs_taiji_params(null_mut()), DfacsStatus::NullPointer);
        assert_eq!(dfacs_nominal_state(null(), o), DfacsStatus::NullPointer);
        for k in 0..5 {
            let ptr = |i: usize| if i == k { null() } else { x.as_ptr() };
            let (xp, up, wp, pp) = (
                ptr(0),
                if k == 1 { null() } else { u.as_ptr() },
                if k == 2 { null() } else { w.as_ptr() },
                if k == 3 { null() } else { p.as_ptr() },
            );
            let xdot = if k == 4 { null_mut() } else { o };
            assert_eq!(
                dfacs_rhs(0.0, xp, up, wp, pp, xdot),
                DfacsStatus::NullPointer
            );
            assert_eq!(
                dfacs_jacobians(0.0, xp, up, wp, pp, xdot, o, o),
                DfacsStatus::NullPointer
            );
            assert_eq!(
                dfacs_rhs_and_jacobians(0.0, xp, up, wp, pp, xdot, o, o, o),
                DfacsStatus::NullPointer
            );
        }
        assert!(out.iter().all(|v| *v == 7.0), "nothing written");
        let mut name = null();
        assert_eq!(
            dfacs_name(DFACS_VECTOR_X, NX, &mut name),
            DfacsStatus::OutOfRange
        );
        assert_eq!(
            dfacs_name(DFACS_VECTOR_X, 0, null_mut()),
            DfacsStatus::NullPointer
        );
        let mut nnz = 0;
        assert_eq!(
            dfacs_jacobian_nnz(DFACS_VECTOR_P, &mut nnz),
            DfacsStatus::OutOfRange
        );
        assert_eq!(
            dfacs_jacobian_pattern(DFACS_VECTOR_X, null_mut(), null_mut()),
            DfacsStatus::NullPointer
        );
    }
}

#[test]
fn the_functions_agree_with_the_generated_ones() {
    let (p, x) = taiji();
    let (u, w) = ([1e-5; NU], [1e-14; NW]);
    let mut dense = vec![0.0; NX * NX];
    let (mut ju, mut jw) = (vec![0.0; NX * NU], vec![0.0; NX * NW]);
    let mut xdot = [0.0; NX];
    let mut values = [0.0; jac_x::JAC_X_NNZ];
    let (mut vu, mut vw) = (
        [0.0; rhs_and_jacobians::JAC_U_NNZ],
        [0.0; rhs_and_jacobians::JAC_W_NNZ],
    );
    let mut colind = [0usize; NX + 1];
    let mut row = [0usize; jac_x::JAC_X_NNZ];
    let mut nnz = 0;
    let mut name = null();
    // SAFETY: every pointer points to an array of the size documented.
    unsafe {
        let (xp, up, wp, pp) = (x.as_ptr(), u.as_ptr(), w.as_ptr(), p.as_ptr());
        let status = dfacs_jacobians(
            0.0,
            xp,
            up,
            wp,
            pp,
            dense.as_mut_ptr(),
            ju.as_mut_ptr(),
            jw.as_mut_ptr(),
        );
        assert_eq!(status, DfacsStatus::Ok);
        let status = dfacs_rhs_and_jacobians(
            0.0,
            xp,
            up,
            wp,
            pp,
            xdot.as_mut_ptr(),
            values.as_mut_ptr(),
            vu.as_mut_ptr(),
            vw.as_mut_ptr(),
        );
        assert_eq!(status, DfacsStatus::Ok);
        assert_eq!(
            dfacs_jacobian_nnz(DFACS_VECTOR_X, &mut nnz),
            DfacsStatus::Ok
        );
        let status = dfacs_jacobian_pattern(DFACS_VECTOR_X, colind.as_mut_ptr(), row.as_mut_ptr());
        assert_eq!(status, DfacsStatus::Ok);
        assert_eq!(dfacs_name(DFACS_VECTOR_U, 0, &mut name), DfacsStatus::Ok);
        assert_eq!(CStr::from_ptr(name).to_str(), Ok("F_T_1"));
    }
    assert_eq!(nnz, jac_x::JAC_X_NNZ);
    assert_eq!((colind, row), (jac_x::JAC_X_COLIND, jac_x::JAC_X_ROW));
    let mut want = [0.0; jac_x::JAC_X_NNZ];
    jac_x::jac_x(0.0, &x, &u, &w, &p, &mut want);
    // The dense matrix holds the values at the pattern, zeros elsewhere.
    let mut at_pattern = 0;
    for j in 0..NX {
        for k in colind[j]..colind[j + 1] {
            assert_eq!(dense[row[k] * NX + j], want[k]);
            at_pattern += 1;
        }
    }
    assert_eq!(at_pattern, nnz);
    assert_eq!(
        dense.iter().filter(|v| **v != 0.0).count(),
        want.iter().filter(|v| **v != 0.0).count()
    );
    let mut f = [0.0; NX];
    dfacs_generated::rhs(0.0, &x, &u, &w, &p, &mut f);
    let close = xdot
        .iter()
        .zip(&f)
        .all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1e-30));
    assert!(close, "fused xdot against rhs");
}
