//! A `#![no_std]` program that links `dfacs-generated` with its default
//! features (libm math): the generated crate needs neither std nor an
//! allocator. It evaluates rhs and the fused function at a unit-quaternion
//! state and exits 0 only if every output is finite. The C runtime of the
//! host provides `_start` and calls `main`; nothing from std is linked.
#![no_std]
#![deny(unsafe_code)]
#![no_main]

use core::panic::PanicInfo;

use dfacs_generated::layout::{blocks::X_QUATERNIONS, index, params::TAIJI};
use dfacs_generated::{self as generated, NU, NW, NX};

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {}
}

// The C library: its start-up code calls `main`; memset comes from it.
#[link(name = "c")]
#[allow(unsafe_code, reason = "linking the C runtime is an extern block")]
unsafe extern "C" {}

/// The entry point the C runtime calls.
#[allow(
    unsafe_code,
    reason = "the C runtime finds `main` by its unmangled name"
)]
#[unsafe(no_mangle)]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    // A state away from the singular zero one: unit quaternions, the
    // spacecraft at its formation radius; the embedded default parameters.
    let mut x = [0.0; NX];
    x[index::x::R_S] = 1.732e9;
    for q0 in X_QUATERNIONS {
        x[q0] = 1.0;
    }
    let p = TAIJI;
    let (u, w) = ([0.0; NU], [0.0; NW]);
    let mut xdot = [0.0; NX];
    let mut jx = [0.0; generated::jac_x::JAC_X_NNZ];
    let mut ju = [0.0; generated::jac_u::JAC_U_NNZ];
    let mut jw = [0.0; generated::jac_w::JAC_W_NNZ];
    generated::rhs(0.0, &x, &u, &w, &p, &mut xdot);
    generated::rhs_and_jacobians(0.0, &x, &u, &w, &p, &mut xdot, &mut jx, &mut ju, &mut jw);
    let finite = xdot
        .iter()
        .chain(&jx)
        .chain(&ju)
        .chain(&jw)
        .all(|v| v.is_finite());
    if finite { 0 } else { 1 }
}
