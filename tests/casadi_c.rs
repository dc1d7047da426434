//! CasADi's own C (peers/casadi-c, gcc -O3 for the Rust build's CPU) against the
//! generated Rust: the same CasADi functions through two compilers. gcc
//! contracts multiply-adds and rustc does not, so they agree to rounding,
//! amplified where the model cancels, not bit for bit.

mod common;

use common::fused::{Bounds, Fused, agreement};
use common::random::points;
use dfacs_casadi_c::CasadiC;
use dfacs_generated as generated;

/// The bounds of the generated-against-reference tests
/// (tests/generated_model.rs): f per state block, Jacobians per row block
/// and column with a floor of 1e-12 of the row block's largest entry.
const BOUNDS: Bounds = Bounds {
    rhs: 1e-12,
    jacobian: 1e-10,
    jacobian_floor: 1e-12,
};

#[test]
fn casadi_c_matches_generated_rust() {
    let c = CasadiC::new().unwrap_or_else(|e| panic!("{e}"));
    let (mut worst_rhs, mut worst_jac) = (0.0_f64, 0.0_f64);
    for (k, pt) in points(0x0c0c, 40).into_iter().enumerate() {
        let (t, x, u, w, p) = (pt.t, &pt.x, &pt.u, &pt.w, &pt.params.to_flat());
        let mut rust = Fused::zeros();
        generated::rhs_and_jacobians(
            t,
            x,
            u,
            w,
            p,
            &mut rust.xdot,
            &mut rust.jx,
            &mut rust.ju,
            &mut rust.jw,
        );
        let mut fused_c = Fused::zeros();
        c.rhs_and_jacobians(
            t,
            x,
            u,
            w,
            p,
            &mut fused_c.xdot,
            &mut fused_c.jx,
            &mut fused_c.ju,
            &mut fused_c.jw,
        );
        // gcc contracts each C function on its own, so the separate ones need
        // not give the fused one's bits: each is checked.
        let mut separate_c = Fused::zeros();
        c.rhs(t, x, u, w, p, &mut separate_c.xdot);
        c.jac_x(t, x, u, w, p, &mut separate_c.jx);
        c.jac_u(t, x, u, w, p, &mut separate_c.ju);
        c.jac_w(t, x, u, w, p, &mut separate_c.jw);
        for (got, which) in [(&fused_c, "fused"), (&separate_c, "separate")] {
            let (e_rhs, e_jac) = agreement(
                got,
                &rust,
                &BOUNDS,
                &format!("point {k} ({:?}), {which} C", pt.regime),
            );
            worst_rhs = worst_rhs.max(e_rhs);
            worst_jac = worst_jac.max(e_jac);
        }
    }
    println!(
        "CasADi C against generated Rust: f {worst_rhs:.2e}, Jacobians {worst_jac:.2e} (scaled)"
    );
}
