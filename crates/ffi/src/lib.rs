//! The DFACS model through a C ABI, for flight-like C code: the generated
//! right-hand side `f(t, x, u, w, p)`, its exact Jacobians (dense, or as
//! the values of their compressed-column sparsity), the patterns, the
//! layout's sizes and element names, the Taiji parameter vector and the
//! nominal state. The header is `include/dfacs.h` (cbindgen).
//!
//! Every function returns a [`DfacsStatus`]: a null pointer is refused
//! with [`DfacsStatus::NullPointer`], never dereferenced, and nothing
//! unwinds into C (a panic, which the generated code cannot raise, would
//! be [`DfacsStatus::Panic`]). Arrays are `double` in the layouts of
//! `docs/model.md` section 4, their sizes given by [`dfacs_nx`] and its
//! siblings; an output must not overlap an input. Names are signal names
//! (`dfacs_core::blocks::signal_name`: `r_M1_3`, `F_T_1`), as in every file.

#![warn(missing_docs)]

use std::ffi::{CString, c_char, c_int};
use std::panic::{UnwindSafe, catch_unwind};
use std::sync::OnceLock;

use dfacs_core::blocks;
use dfacs_core::layout::names;
use dfacs_core::model::ccs_entries;
use dfacs_core::params::Params;
use dfacs_core::state::nominal;
use dfacs_generated::{NP, NU, NW, NX, rhs_and_jacobians as fused};

/// What a call did.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DfacsStatus {
    /// Done: the outputs are written.
    Ok = 0,
    /// A pointer argument was null; nothing was written.
    NullPointer = 1,
    /// An index beyond its list, or a vector selector that is no
    /// `DFACS_VECTOR_*` (or names no Jacobian); nothing was written.
    OutOfRange = 2,
    /// The call panicked (it cannot; reported rather than unwound).
    Panic = 3,
}

/// `body`'s status, a panic caught.
fn guarded(body: impl FnOnce() -> DfacsStatus + UnwindSafe) -> DfacsStatus {
    catch_unwind(body).unwrap_or(DfacsStatus::Panic)
}

/// `N` doubles at `ptr`, or `None` for a null pointer.
///
/// # Safety
/// A non-null `ptr` points to `N` readable, aligned doubles that nothing
/// writes while the reference lives.
#[allow(unsafe_code)]
unsafe fn read<'a, const N: usize>(ptr: *const f64) -> Option<&'a [f64; N]> {
    // SAFETY: the caller's contract above; `[f64; N]` has f64's alignment.
    unsafe { ptr.cast::<[f64; N]>().as_ref() }
}

/// `N` writable doubles at `ptr`, or `None` for a null pointer.
///
/// # Safety
/// A non-null `ptr` points to `N` writable, aligned doubles that nothing
/// else reads or writes while the reference lives.
#[allow(unsafe_code)]
unsafe fn write<'a, T, const N: usize>(ptr: *mut T) -> Option<&'a mut [T; N]> {
    // SAFETY: the caller's contract above; `[T; N]` has T's alignment.
    unsafe { ptr.cast::<[T; N]>().as_mut() }
}

/// The five inputs of f, all present, or `None`.
type Inputs<'a> = (&'a [f64; NX], &'a [f64; NU], &'a [f64; NW], &'a [f64; NP]);

/// # Safety
/// As [`read`] for each pointer and its size.
#[allow(unsafe_code)]
unsafe fn inputs<'a>(
    x: *const f64,
    u: *const f64,
    w: *const f64,
    p: *const f64,
) -> Option<Inputs<'a>> {
    // SAFETY: the caller's contract, per pointer.
    unsafe { Some((read(x)?, read(u)?, read(w)?, read(p)?)) }
}

/// Entries of x: 43 for the default layout.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub extern "C" fn dfacs_nx() -> usize {
    NX
}

/// Entries of u.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub extern "C" fn dfacs_nu() -> usize {
    NU
}

/// Entries of w.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub extern "C" fn dfacs_nw() -> usize {
    NW
}

/// Entries of p.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub extern "C" fn dfacs_np() -> usize {
    NP
}

/// Which vector a name or a Jacobian belongs to: one of the
/// `DFACS_VECTOR_*` constants. An `int`, not an enum: C may pass any
/// integer, which a Rust enum cannot hold (undefined behaviour), so each
/// entry point takes the integer and refuses one outside them with
/// [`DfacsStatus::OutOfRange`].
pub type DfacsVector = c_int;

/// The state x ([`dfacs_nx`] entries).
pub const DFACS_VECTOR_X: DfacsVector = 0;
/// The control input u ([`dfacs_nu`] entries).
pub const DFACS_VECTOR_U: DfacsVector = 1;
/// The disturbance input w ([`dfacs_nw`] entries).
pub const DFACS_VECTOR_W: DfacsVector = 2;
/// The parameters p ([`dfacs_np`] entries).
pub const DFACS_VECTOR_P: DfacsVector = 3;

/// A checked [`DfacsVector`].
#[derive(Clone, Copy)]
enum Vector {
    X,
    U,
    W,
    P,
}

impl Vector {
    /// The vector `selector` names; `None` for any other integer.
    fn of(selector: DfacsVector) -> Option<Self> {
        match selector {
            DFACS_VECTOR_X => Some(Self::X),
            DFACS_VECTOR_U => Some(Self::U),
            DFACS_VECTOR_W => Some(Self::W),
            DFACS_VECTOR_P => Some(Self::P),
            _ => None,
        }
    }
}

/// The element names as C strings, made once.
fn c_names(vector: Vector) -> &'static [CString] {
    static NAMES: OnceLock<[Vec<CString>; 4]> = OnceLock::new();
    let all = NAMES.get_or_init(|| {
        let c = |list: &[&str]| -> Vec<CString> {
            // Signal names are identifiers: never a NUL.
            blocks::signal_names(list)
                .into_iter()
                .map(|n| CString::new(n).unwrap_or_default())
                .collect()
        };
        [c(&names::X), c(&names::U), c(&names::W), c(&names::P)]
    });
    &all[vector as usize]
}

/// Writes the NUL-terminated name of entry `index` of `vector` to `*name`
/// (a string that lives as long as the program; `r_M1_3`, `F_T_1`);
/// [`DfacsStatus::OutOfRange`] for a `vector` that is no `DFACS_VECTOR_*`
/// or an `index` beyond it.
///
/// # Safety
/// `name` is null or points to a writable `const char *`.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_name(
    vector: DfacsVector,
    index: usize,
    name: *mut *const c_char,
) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let Some(slot) = (unsafe { name.as_mut() }) else {
            return DfacsStatus::NullPointer;
        };
        let Some(vector) = Vector::of(vector) else {
            return DfacsStatus::OutOfRange;
        };
        match c_names(vector).get(index) {
            Some(n) => {
                *slot = n.as_ptr();
                DfacsStatus::Ok
            }
            None => DfacsStatus::OutOfRange,
        }
    })
}

/// Writes the Taiji default parameters (docs/parameters.md) to `p` (NP).
///
/// # Safety
/// `p` is null or points to NP writable doubles.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_taiji_params(p: *mut f64) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let Some(p) = (unsafe { write::<f64, NP>(p) }) else {
            return DfacsStatus::NullPointer;
        };
        *p = Params::taiji().to_flat();
        DfacsStatus::Ok
    })
}

/// Writes the nominal operating point of parameters `p` (docs/model.md
/// section 8) to `x` (NX).
///
/// # Safety
/// `p` is null or points to NP readable doubles, `x` null or to NX
/// writable ones, not overlapping `p`.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_nominal_state(p: *const f64, x: *mut f64) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let (Some(p), Some(x)) = (unsafe { read::<NP>(p) }, unsafe { write::<f64, NX>(x) }) else {
            return DfacsStatus::NullPointer;
        };
        *x = nominal(&Params::from_flat(p)).to_flat();
        DfacsStatus::Ok
    })
}

/// f(t, x, u, w, p) into `xdot` (NX).
///
/// # Safety
/// `x`, `u`, `w`, `p` are null or point to NX, NU, NW, NP readable
/// doubles; `xdot` is null or points to NX writable doubles overlapping
/// none of them.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_rhs(
    t: f64,
    x: *const f64,
    u: *const f64,
    w: *const f64,
    p: *const f64,
    xdot: *mut f64,
) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let (Some((x, u, w, p)), Some(xdot)) = (unsafe { inputs(x, u, w, p) }, unsafe {
            write::<f64, NX>(xdot)
        }) else {
            return DfacsStatus::NullPointer;
        };
        dfacs_generated::rhs(t, x, u, w, p, xdot);
        DfacsStatus::Ok
    })
}

/// The exact Jacobians df/dx (NX x NX), df/du (NX x NU), df/dw (NX x NW),
/// dense and row-major: `jac_x[i * NX + j]` is df_i/dx_j.
///
/// # Safety
/// As [`dfacs_rhs`], with `jac_x`, `jac_u`, `jac_w` null or pointing to
/// NX NX, NX NU and NX NW writable doubles, overlapping nothing else.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_jacobians(
    t: f64,
    x: *const f64,
    u: *const f64,
    w: *const f64,
    p: *const f64,
    jac_x_out: *mut f64,
    jac_u_out: *mut f64,
    jac_w_out: *mut f64,
) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let (Some((x, u, w, p)), Some(jx), Some(ju), Some(jw)) = (
            unsafe { inputs(x, u, w, p) },
            unsafe { write::<[f64; NX], NX>(jac_x_out.cast()) },
            unsafe { write::<[f64; NU], NX>(jac_u_out.cast()) },
            unsafe { write::<[f64; NW], NX>(jac_w_out.cast()) },
        ) else {
            return DfacsStatus::NullPointer;
        };
        // The fused function's nonzeros scattered into the caller's rows:
        // no dense matrix (nor its transpose) on the stack.
        let mut xdot = [0.0; NX];
        let mut jx_values = [0.0; fused::JAC_X_NNZ];
        let mut ju_values = [0.0; fused::JAC_U_NNZ];
        let mut jw_values = [0.0; fused::JAC_W_NNZ];
        fused::rhs_and_jacobians(
            t,
            x,
            u,
            w,
            p,
            &mut xdot,
            &mut jx_values,
            &mut ju_values,
            &mut jw_values,
        );
        scatter_row_major(&fused::JAC_X_COLIND, &fused::JAC_X_ROW, &jx_values, jx);
        scatter_row_major(&fused::JAC_U_COLIND, &fused::JAC_U_ROW, &ju_values, ju);
        scatter_row_major(&fused::JAC_W_COLIND, &fused::JAC_W_ROW, &jw_values, jw);
        DfacsStatus::Ok
    })
}

/// The dense row-major matrix `out` (`out[i][j]` is entry i, j) of a
/// compressed-column sparsity and its nonzeros.
fn scatter_row_major<const C: usize>(
    colind: &[usize],
    row: &[usize],
    values: &[f64],
    out: &mut [[f64; C]; NX],
) {
    out.as_flattened_mut().fill(0.0);
    for (i, j, value) in ccs_entries(colind, row, values) {
        if let Some(entry) = out.get_mut(i).and_then(|r| r.get_mut(j)) {
            *entry = value;
        }
    }
}

/// f and its three Jacobians in one pass (the fused generated function):
/// `xdot` (NX), and the Jacobians' structural nonzeros in compressed-column
/// order (`jac_*_values`, [`dfacs_jacobian_nnz`] each; their pattern from
/// [`dfacs_jacobian_pattern`]).
///
/// # Safety
/// As [`dfacs_rhs`], with each `jac_*_values` null or pointing to its
/// number of nonzeros of writable doubles, overlapping nothing else.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_rhs_and_jacobians(
    t: f64,
    x: *const f64,
    u: *const f64,
    w: *const f64,
    p: *const f64,
    xdot: *mut f64,
    jac_x_values: *mut f64,
    jac_u_values: *mut f64,
    jac_w_values: *mut f64,
) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let (Some((x, u, w, p)), Some(xdot), Some(jx), Some(ju), Some(jw)) = (
            unsafe { inputs(x, u, w, p) },
            unsafe { write(xdot) },
            unsafe { write(jac_x_values) },
            unsafe { write(jac_u_values) },
            unsafe { write(jac_w_values) },
        ) else {
            return DfacsStatus::NullPointer;
        };
        fused::rhs_and_jacobians(t, x, u, w, p, xdot, jx, ju, jw);
        DfacsStatus::Ok
    })
}

/// The compressed-column pattern of one Jacobian (by the vector it
/// differentiates by: X, U or W): column starts and row indices.
/// `None` for P and for an integer that is no `DFACS_VECTOR_*`.
fn pattern(by: DfacsVector) -> Option<(&'static [usize], &'static [usize])> {
    match Vector::of(by)? {
        Vector::X => Some((&fused::JAC_X_COLIND, &fused::JAC_X_ROW)),
        Vector::U => Some((&fused::JAC_U_COLIND, &fused::JAC_U_ROW)),
        Vector::W => Some((&fused::JAC_W_COLIND, &fused::JAC_W_ROW)),
        Vector::P => None,
    }
}

/// Writes the number of structural nonzeros of df/d`by` (X, U or W) to
/// `*nnz`; [`DfacsStatus::OutOfRange`] for any other `by`.
///
/// # Safety
/// `nnz` is null or points to a writable `size_t`.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_jacobian_nnz(by: DfacsVector, nnz: *mut usize) -> DfacsStatus {
    guarded(|| {
        // SAFETY: the contract above.
        let Some(nnz) = (unsafe { nnz.as_mut() }) else {
            return DfacsStatus::NullPointer;
        };
        match pattern(by) {
            Some((_, row)) => {
                *nnz = row.len();
                DfacsStatus::Ok
            }
            None => DfacsStatus::OutOfRange,
        }
    })
}

/// The compressed-column pattern of df/d`by` (X, U or W), as
/// `scipy.sparse.csc_matrix` and CasADi take it: `colind` (columns + 1
/// entries) and `row` ([`dfacs_jacobian_nnz`] entries, 0-based);
/// [`DfacsStatus::OutOfRange`] for any other `by`.
///
/// # Safety
/// `colind` and `row` are null or point to that many writable `size_t`.
#[allow(unsafe_code)]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dfacs_jacobian_pattern(
    by: DfacsVector,
    colind: *mut usize,
    row: *mut usize,
) -> DfacsStatus {
    guarded(|| {
        let Some((c, r)) = pattern(by) else {
            return DfacsStatus::OutOfRange;
        };
        if colind.is_null() || row.is_null() {
            return DfacsStatus::NullPointer;
        }
        // SAFETY: the contract above: non-null, with room for c and r.
        unsafe {
            std::slice::from_raw_parts_mut(colind, c.len()).copy_from_slice(c);
            std::slice::from_raw_parts_mut(row, r.len()).copy_from_slice(r);
        }
        DfacsStatus::Ok
    })
}
