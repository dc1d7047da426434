//! Each function whose stack docs/guarantees.md states, kept in the
//! program as a function of its own: the five generated functions and one
//! RK4 step of the plant (`integrate::rk4_step` on
//! `dfacs_core::plant::Plant` with its stop flag, as checks/no-panic takes
//! it, the plant built from p, u, w), behind the wrappers below, and the C
//! ABI's entry points, as they are. Built by the nightly toolchain with
//! `-Z emit-stack-sizes`; `frames.py` reads each function's static frame
//! from the binary and adds the frames of what it calls. Running the
//! program evaluates each wrapper once at the nominal state.

#![forbid(unsafe_code)]

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use dfacs_core::inputs::ConstantInputs;
use dfacs_core::integrate::rk4_step;
use dfacs_core::params::Params;
use dfacs_core::plant::Plant;
use dfacs_core::state::nominal;
use dfacs_generated::{
    self as generated, NP, NU, NW, NX, jac_u::JAC_U_NNZ, jac_w::JAC_W_NNZ, jac_x::JAC_X_NNZ,
};

#[inline(never)]
fn rhs(t: f64, x: &[f64; NX], u: &[f64; NU], w: &[f64; NW], p: &[f64; NP], xdot: &mut [f64; NX]) {
    generated::rhs(t, x, u, w, p, xdot);
}

#[inline(never)]
fn jac_x(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &[f64; NP],
    j: &mut [f64; JAC_X_NNZ],
) {
    generated::jac_x(t, x, u, w, p, j);
}

#[inline(never)]
fn jac_u(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &[f64; NP],
    j: &mut [f64; JAC_U_NNZ],
) {
    generated::jac_u(t, x, u, w, p, j);
}

#[inline(never)]
fn jac_w(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &[f64; NP],
    j: &mut [f64; JAC_W_NNZ],
) {
    generated::jac_w(t, x, u, w, p, j);
}

#[allow(
    clippy::too_many_arguments,
    reason = "the generated function's own arguments"
)]
#[inline(never)]
fn rhs_and_jacobians(
    t: f64,
    x: &[f64; NX],
    u: &[f64; NU],
    w: &[f64; NW],
    p: &[f64; NP],
    xdot: &mut [f64; NX],
    jx: &mut [f64; JAC_X_NNZ],
    ju: &mut [f64; JAC_U_NNZ],
    jw: &mut [f64; JAC_W_NNZ],
) {
    generated::rhs_and_jacobians(t, x, u, w, p, xdot, jx, ju, jw);
}

/// One RK4 step of 0.1 s of the plant of `p`, `u`, `w`, the plant built
/// here (as the stack test's `rk4_step` case builds it).
#[inline(never)]
fn rk4_step_plant(
    p: &[f64; NP],
    u: &[f64; NU],
    w: &[f64; NW],
    t: f64,
    x: &mut [f64; NX],
    lost: &mut [f64; NX],
) {
    let stop = AtomicBool::new(false);
    let inputs = ConstantInputs { u: *u, w: *w };
    let mut system = Plant::new(&Params::from_flat(p), inputs).with_stop(&stop);
    rk4_step(&mut system, t, x, lost, 0.1);
}

fn main() {
    // The C ABI's entry points are linked in by taking their addresses.
    let entry_points: [*const (); 12] = [
        dfacs_ffi::dfacs_nx as *const (),
        dfacs_ffi::dfacs_nu as *const (),
        dfacs_ffi::dfacs_nw as *const (),
        dfacs_ffi::dfacs_np as *const (),
        dfacs_ffi::dfacs_name as *const (),
        dfacs_ffi::dfacs_taiji_params as *const (),
        dfacs_ffi::dfacs_nominal_state as *const (),
        dfacs_ffi::dfacs_rhs as *const (),
        dfacs_ffi::dfacs_jacobians as *const (),
        dfacs_ffi::dfacs_rhs_and_jacobians as *const (),
        dfacs_ffi::dfacs_jacobian_nnz as *const (),
        dfacs_ffi::dfacs_jacobian_pattern as *const (),
    ];
    black_box(entry_points);

    let params = Params::taiji();
    let p = black_box(params.to_flat());
    let x = black_box(nominal(&params).to_flat());
    let (u, w) = (black_box([1e-6; NU]), black_box([1e-7; NW]));
    let t = black_box(1e5);
    let mut xdot = [0.0; NX];
    let mut jx = [0.0; JAC_X_NNZ];
    let mut ju = [0.0; JAC_U_NNZ];
    let mut jw = [0.0; JAC_W_NNZ];
    rhs(t, &x, &u, &w, &p, &mut xdot);
    jac_x(t, &x, &u, &w, &p, &mut jx);
    jac_u(t, &x, &u, &w, &p, &mut ju);
    jac_w(t, &x, &u, &w, &p, &mut jw);
    rhs_and_jacobians(t, &x, &u, &w, &p, &mut xdot, &mut jx, &mut ju, &mut jw);
    let (mut x1, mut lost) = (x, [0.0; NX]);
    rk4_step_plant(&p, &u, &w, t, &mut x1, &mut lost);
    let sum: f64 = xdot
        .iter()
        .chain(&jx)
        .chain(&ju)
        .chain(&jw)
        .chain(&x1)
        .sum();
    println!("stack-frames probe: all functions evaluated, checksum {sum:e}");
}
