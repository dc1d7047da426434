//! The C functions CasADi generated, and the only `unsafe` of the crate.
//!
//! Each CasADi function `F` comes with `F(arg, res, iw, w, mem)`, which reads
//! one pointer per input from `arg` and writes the nonzeros of each output
//! through one pointer per output in `res`, and with the queries `F_n_in`,
//! `F_n_out`, `F_sparsity_in/out` and `F_work` (CasADi's C API, 3.8).

use std::ffi::c_int;

use dfacs_generated::jac_u::JAC_U_NNZ;
use dfacs_generated::jac_w::JAC_W_NNZ;
use dfacs_generated::jac_x::JAC_X_NNZ;
use dfacs_generated::{NP, NU, NW, NX};

use crate::{LayoutMismatch, Pattern};

/// `casadi_int` of the generated C (`long long int`).
type CasadiInt = i64;

type Eval = unsafe extern "C" fn(
    arg: *const *const f64,
    res: *const *mut f64,
    iw: *mut CasadiInt,
    w: *mut f64,
    mem: c_int,
) -> c_int;
type Count = unsafe extern "C" fn() -> CasadiInt;
type SparsityOf = unsafe extern "C" fn(i: CasadiInt) -> *const CasadiInt;
type Work = unsafe extern "C" fn(
    sz_arg: *mut CasadiInt,
    sz_res: *mut CasadiInt,
    sz_iw: *mut CasadiInt,
    sz_w: *mut CasadiInt,
) -> c_int;

/// One generated C function and its queries.
pub struct CFunction {
    pub name: &'static str,
    eval: Eval,
    n_in: Count,
    n_out: Count,
    sparsity_in: SparsityOf,
    sparsity_out: SparsityOf,
    work: Work,
}

macro_rules! c_functions {
    ($($konst:ident $name:literal: $eval:ident, $n_in:ident, $n_out:ident, $sp_in:ident, $sp_out:ident, $work:ident;)*) => {
        unsafe extern "C" {
            $(
                fn $eval(
                    arg: *const *const f64,
                    res: *const *mut f64,
                    iw: *mut CasadiInt,
                    w: *mut f64,
                    mem: c_int,
                ) -> c_int;
                fn $n_in() -> CasadiInt;
                fn $n_out() -> CasadiInt;
                fn $sp_in(i: CasadiInt) -> *const CasadiInt;
                fn $sp_out(i: CasadiInt) -> *const CasadiInt;
                fn $work(
                    sz_arg: *mut CasadiInt,
                    sz_res: *mut CasadiInt,
                    sz_iw: *mut CasadiInt,
                    sz_w: *mut CasadiInt,
                ) -> c_int;
            )*
        }
        $(
            const $konst: CFunction = CFunction {
                name: $name,
                eval: $eval,
                n_in: $n_in,
                n_out: $n_out,
                sparsity_in: $sp_in,
                sparsity_out: $sp_out,
                work: $work,
            };
        )*
    };
}

c_functions! {
    RHS "rhs": casadi_c_rhs, casadi_c_rhs_n_in, casadi_c_rhs_n_out,
        casadi_c_rhs_sparsity_in, casadi_c_rhs_sparsity_out, casadi_c_rhs_work;
    JAC_X "jac_x": casadi_c_jac_x, casadi_c_jac_x_n_in, casadi_c_jac_x_n_out,
        casadi_c_jac_x_sparsity_in, casadi_c_jac_x_sparsity_out, casadi_c_jac_x_work;
    JAC_U "jac_u": casadi_c_jac_u, casadi_c_jac_u_n_in, casadi_c_jac_u_n_out,
        casadi_c_jac_u_sparsity_in, casadi_c_jac_u_sparsity_out, casadi_c_jac_u_work;
    JAC_W "jac_w": casadi_c_jac_w, casadi_c_jac_w_n_in, casadi_c_jac_w_n_out,
        casadi_c_jac_w_sparsity_in, casadi_c_jac_w_sparsity_out, casadi_c_jac_w_work;
    RHS_AND_JACOBIANS "rhs_and_jacobians": casadi_c_rhs_and_jacobians,
        casadi_c_rhs_and_jacobians_n_in, casadi_c_rhs_and_jacobians_n_out,
        casadi_c_rhs_and_jacobians_sparsity_in, casadi_c_rhs_and_jacobians_sparsity_out,
        casadi_c_rhs_and_jacobians_work;
}

/// The functions in the order `crate::check_all` expects them.
pub const FUNCTIONS: [CFunction; 5] = [RHS, JAC_X, JAC_U, JAC_W, RHS_AND_JACOBIANS];

/// A count as usize; a negative one (never returned by CasADi) as usize::MAX,
/// which no check accepts.
fn to_usize(n: CasadiInt) -> usize {
    usize::try_from(n).unwrap_or(usize::MAX)
}

/// Reads CasADi's sparsity format: nrow, ncol, then either the flag 1 (dense)
/// or colind[ncol + 1] followed by row[nnz].
///
/// # Safety
/// `sp` points to a pattern in that format, as every `F_sparsity_in/out` of
/// the generated C returns for an index below `F_n_in/out`.
unsafe fn read_pattern(sp: *const CasadiInt) -> Pattern {
    // SAFETY: the caller guarantees the format; nrow, ncol and the dense flag
    // or colind[0] are always present, colind has ncol + 1 entries and row
    // colind[ncol] entries.
    unsafe {
        let nrow = to_usize(*sp);
        let ncol = to_usize(*sp.add(1));
        if *sp.add(2) == 1 {
            return Pattern::of(
                nrow,
                ncol,
                &(0..=ncol).map(|c| c * nrow).collect::<Vec<_>>(),
                &(0..nrow * ncol).map(|k| k % nrow).collect::<Vec<_>>(),
            );
        }
        let colind: Vec<usize> = (0..=ncol).map(|c| to_usize(*sp.add(2 + c))).collect();
        let nnz = colind[ncol];
        let row: Vec<usize> = (0..nnz).map(|k| to_usize(*sp.add(3 + ncol + k))).collect();
        Pattern::of(nrow, ncol, &colind, &row)
    }
}

impl CFunction {
    pub fn n_in(&self) -> usize {
        // SAFETY: takes no arguments, returns a constant.
        to_usize(unsafe { (self.n_in)() })
    }

    pub fn n_out(&self) -> usize {
        // SAFETY: takes no arguments, returns a constant.
        to_usize(unsafe { (self.n_out)() })
    }

    /// The pattern of input `i`; `None` past the last.
    pub fn sparsity_in(&self, i: usize) -> Option<Pattern> {
        let index = CasadiInt::try_from(i).ok().filter(|_| i < self.n_in())?;
        // SAFETY: index < n_in, for which CasADi returns a static pattern.
        Some(unsafe { read_pattern((self.sparsity_in)(index)) })
    }

    /// The pattern of output `i`; `None` past the last.
    pub fn sparsity_out(&self, i: usize) -> Option<Pattern> {
        let index = CasadiInt::try_from(i).ok().filter(|_| i < self.n_out())?;
        // SAFETY: index < n_out, for which CasADi returns a static pattern.
        Some(unsafe { read_pattern((self.sparsity_out)(index)) })
    }

    /// (arg, res, iw, w): the lengths of the pointer arrays and work buffers
    /// an evaluation needs.
    pub fn work(&self) -> (usize, usize, usize, usize) {
        let mut sz = [0 as CasadiInt; 4];
        let [a, r, i, w] = &mut sz;
        // SAFETY: the four pointers are valid for one write each.
        unsafe { (self.work)(a, r, i, w) };
        let [a, r, i, w] = sz.map(to_usize);
        (a, r, i, w)
    }

    /// Evaluates at (t, x, u, w, p) into the buffers of `res`.
    ///
    /// # Safety
    /// `crate::check_all` accepted this function: it takes exactly the five
    /// dense inputs (1, NX, NU, NW, NP), has exactly `N` outputs, each
    /// `res[i]` is valid for writing output i's nonzeros, and it needs no
    /// `iw` or `w` work space.
    unsafe fn eval<const N: usize>(
        &self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        res: [*mut f64; N],
    ) {
        let arg = [&raw const t, x.as_ptr(), u.as_ptr(), w.as_ptr(), p.as_ptr()];
        // SAFETY: per the caller, arg and res have the lengths the function
        // reads (work sizes arg = 5, res = N), each input pointer is valid for
        // its input's length, each output for its nonzeros, and with iw and w
        // of size 0 the null work pointers are never read. mem 0 is the
        // default memory of a function without state. The returned status is
        // always 0 for SX code (no failure paths).
        unsafe {
            (self.eval)(
                arg.as_ptr(),
                res.as_ptr(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                0,
            )
        };
    }
}

/// The generated C functions, their layouts checked against `dfacs-generated`.
#[derive(Debug)]
pub struct CasadiC {
    _checked: (),
}

impl CasadiC {
    /// Checks every function's inputs, outputs, compressed-column layouts
    /// and work sizes against the fixed-size buffers of the methods.
    pub fn new() -> Result<Self, LayoutMismatch> {
        crate::check_all()?;
        Ok(CasadiC { _checked: () })
    }

    /// xdot = f(t, x, u, w, p).
    pub fn rhs(
        &self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        xdot: &mut [f64; NX],
    ) {
        // SAFETY: `self` exists, so check_all accepted RHS with one output of
        // NX nonzeros.
        unsafe { RHS.eval(t, x, u, w, p, [xdot.as_mut_ptr()]) }
    }

    /// The nonzeros of df/dx in `dfacs_generated::jac_x`'s order.
    pub fn jac_x(
        &self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        jac_x: &mut [f64; JAC_X_NNZ],
    ) {
        // SAFETY: check_all accepted JAC_X with one output of JAC_X_NNZ nonzeros.
        unsafe { JAC_X.eval(t, x, u, w, p, [jac_x.as_mut_ptr()]) }
    }

    /// The nonzeros of df/du in `dfacs_generated::jac_u`'s order.
    pub fn jac_u(
        &self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        jac_u: &mut [f64; JAC_U_NNZ],
    ) {
        // SAFETY: check_all accepted JAC_U with one output of JAC_U_NNZ nonzeros.
        unsafe { JAC_U.eval(t, x, u, w, p, [jac_u.as_mut_ptr()]) }
    }

    /// The nonzeros of df/dw in `dfacs_generated::jac_w`'s order.
    pub fn jac_w(
        &self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        jac_w: &mut [f64; JAC_W_NNZ],
    ) {
        // SAFETY: check_all accepted JAC_W with one output of JAC_W_NNZ nonzeros.
        unsafe { JAC_W.eval(t, x, u, w, p, [jac_w.as_mut_ptr()]) }
    }

    /// f and its three Jacobians in one call.
    #[allow(clippy::too_many_arguments)]
    pub fn rhs_and_jacobians(
        &self,
        t: f64,
        x: &[f64; NX],
        u: &[f64; NU],
        w: &[f64; NW],
        p: &[f64; NP],
        xdot: &mut [f64; NX],
        jac_x: &mut [f64; JAC_X_NNZ],
        jac_u: &mut [f64; JAC_U_NNZ],
        jac_w: &mut [f64; JAC_W_NNZ],
    ) {
        let res = [
            xdot.as_mut_ptr(),
            jac_x.as_mut_ptr(),
            jac_u.as_mut_ptr(),
            jac_w.as_mut_ptr(),
        ];
        // SAFETY: check_all accepted RHS_AND_JACOBIANS with the four outputs
        // (NX, JAC_X_NNZ, JAC_U_NNZ, JAC_W_NNZ nonzeros) in this order.
        unsafe { RHS_AND_JACOBIANS.eval(t, x, u, w, p, res) }
    }
}
