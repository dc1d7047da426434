//! The generated code against the hand-written reference, the independent
//! 50-digit vectors, dual-number and finite-difference Jacobians, and the
//! physics of the nominal formation.

use dfacs_test_support as common;

use common::finite_difference::{central_differences, compare};
use common::random::{Regime, points};
use common::{jacobian_error, load_vectors, max_block_scaled_error};
use dfacs_core::model::{Jacobians, Model};
use dfacs_core::params::Params;
use dfacs_core::state::{NU, NW, NX, State, nominal};
use dfacs_generated as generated;
use nalgebra::{DMatrix, SVector, Vector3};

/// Generated and reference f agree per component to this fraction of the
/// reference's largest magnitude in the component's state block.
const RHS_TOLERANCE: f64 = 1e-12;

#[test]
fn generated_matches_reference_at_random_points() {
    let mut worst = [(0.0, "", 0); 2];
    for (k, pt) in points(0x00df_ac52, 1200).into_iter().enumerate() {
        let reference = Model::Reference.rhs(pt.t, &pt.x, &pt.u, &pt.w, &pt.params);
        let generated = Model::Generated.rhs(pt.t, &pt.x, &pt.u, &pt.w, &pt.params);
        let (e, block, i) = max_block_scaled_error(&generated, &reference);
        assert!(
            e <= RHS_TOLERANCE,
            "point {k} ({:?}): x[{i}] ({block}) off by {e:.2e} of its block",
            pt.regime
        );
        let slot = &mut worst[usize::from(pt.regime == Regime::Exaggerated)];
        if e > slot.0 {
            *slot = (e, block, i);
        }
    }
    println!("worst block-scaled error, realistic: {:?}", worst[0]);
    println!("worst block-scaled error, exaggerated: {:?}", worst[1]);
}

#[test]
fn generated_matches_the_50_digit_vectors() {
    let vectors = load_vectors();
    assert_eq!(vectors.len(), 22);
    for v in &vectors {
        let xdot = Model::Generated.rhs(v.t, &v.x, &v.u, &v.w, &v.params);
        let (e, block, i) = max_block_scaled_error(&xdot, &v.xdot);
        println!("{:<60} {e:.2e} ({block})", v.label);
        assert!(
            e <= RHS_TOLERANCE,
            "{}: x[{i}] ({block}) off by {e:.2e} of its block",
            v.label
        );
    }
}

#[test]
fn separate_and_fused_functions_agree_exactly() {
    for pt in points(7, 20) {
        let p = pt.params.to_flat();
        let (t, x, u, w) = (pt.t, &pt.x, &pt.u, &pt.w);
        let mut xdot = [0.0; NX];
        let mut jx = [0.0; generated::jac_x::JAC_X_NNZ];
        let mut ju = [0.0; generated::jac_u::JAC_U_NNZ];
        let mut jw = [0.0; generated::jac_w::JAC_W_NNZ];
        generated::rhs_and_jacobians(t, x, u, w, &p, &mut xdot, &mut jx, &mut ju, &mut jw);
        let mut alone = [0.0; NX];
        generated::rhs(t, x, u, w, &p, &mut alone);
        assert_eq!(alone, xdot);
        let mut alone = [0.0; generated::jac_x::JAC_X_NNZ];
        generated::jac_x(t, x, u, w, &p, &mut alone);
        assert_eq!(alone, jx);
        let mut alone = [0.0; generated::jac_u::JAC_U_NNZ];
        generated::jac_u(t, x, u, w, &p, &mut alone);
        assert_eq!(alone, ju);
        let mut alone = [0.0; generated::jac_w::JAC_W_NNZ];
        generated::jac_w(t, x, u, w, &p, &mut alone);
        assert_eq!(alone, jw);
    }
    use generated::rhs_and_jacobians as fused;
    assert_eq!(fused::JAC_X_COLIND, generated::jac_x::JAC_X_COLIND);
    assert_eq!(fused::JAC_X_ROW, generated::jac_x::JAC_X_ROW);
    assert_eq!(fused::JAC_U_ROW, generated::jac_u::JAC_U_ROW);
    assert_eq!(fused::JAC_W_ROW, generated::jac_w::JAC_W_ROW);
}

fn dense(j: &Jacobians) -> [DMatrix<f64>; 3] {
    [
        DMatrix::from_column_slice(NX, NX, j.x.as_slice()),
        DMatrix::from_column_slice(NX, NU, j.u.as_slice()),
        DMatrix::from_column_slice(NX, NW, j.w.as_slice()),
    ]
}

#[test]
fn generated_jacobians_match_dual_numbers() {
    let mut worst = 0.0_f64;
    for (k, pt) in points(0x0000_d0a1, 60).into_iter().enumerate() {
        let generated = Model::Generated.jacobians(pt.t, &pt.x, &pt.u, &pt.w, &pt.params);
        let reference = Model::Reference.jacobians(pt.t, &pt.x, &pt.u, &pt.w, &pt.params);
        for (name, (g, r)) in ["x", "u", "w"]
            .into_iter()
            .zip(dense(&generated).iter().zip(dense(&reference).iter()))
        {
            let (e, row, col) = jacobian_error(g, r, 1e-12);
            assert!(
                e <= 1e-10,
                "point {k} ({:?}): df/d{name}[{row}, {col}] off by {e:.2e}",
                pt.regime
            );
            worst = worst.max(e);
        }
    }
    println!("worst scaled Jacobian error against dual numbers: {worst:.2e}");
}

#[test]
fn generated_jacobians_match_central_differences() {
    let mut worst = 0.0_f64;
    for pt in points(0x00fd, 16) {
        let (t, p) = (pt.t, &pt.params);
        let (x, u, w) = (
            SVector::from(pt.x),
            SVector::from(pt.u),
            SVector::from(pt.w),
        );
        let f = |x: &SVector<f64, NX>, u: &SVector<f64, NU>, w: &SVector<f64, NW>| {
            SVector::from(Model::Generated.rhs(t, &(*x).into(), &(*u).into(), &(*w).into(), p))
        };
        let jac = Model::Generated.jacobians(t, &pt.x, &pt.u, &pt.w, p);
        let f0 = f(&x, &u, &w);
        let what = format!("{:?} point at t = {t:.0} s", pt.regime);
        let (fd, h) = central_differences(&x, |x| f(x, &u, &w));
        let ex = compare(&jac.x, &fd, &f0, &h, &format!("df/dx, {what}"));
        let (fd, h) = central_differences(&u, |u| f(&x, u, &w));
        let eu = compare(&jac.u, &fd, &f0, &h, &format!("df/du, {what}"));
        let (fd, h) = central_differences(&w, |w| f(&x, &u, w));
        let ew = compare(&jac.w, &fd, &f0, &h, &format!("df/dw, {what}"));
        assert!(ex <= 1.0 && eu <= 1.0 && ew <= 1.0, "{what}");
        worst = worst.max(ex).max(eu).max(ew);
    }
    println!("worst error/allowed against central differences: {worst:.3e}");
}

/// At the nominal operating point with zero inputs, the CW-designed
/// formation is a solution of the linearised dynamics only: what remains of
/// dv_s is the second-order term of the gravity difference,
/// -3 mu / (2 a^4) [(5 (e.d)^2 - |d|^2) e - 2 (e.d) d], e = r_O/a, d = r_s,
/// of relative size R/a ~ 1e-2 below the first-order tidal term, and its
/// third-order remainder is smaller again by R/a.
#[test]
fn nominal_residual_is_the_second_order_gravity_term() {
    let params = Params::taiji();
    let x = nominal(&params).to_flat();
    let xdot = Model::Generated.rhs(0.0, &x, &[0.0; NU], &[0.0; NW], &params);
    let dv_s = Vector3::from(State::from_flat(&xdot).v_s);

    let radius = params.arm_length / 3f64.sqrt();
    let d = Vector3::new(radius, 0.0, 0.0);
    // Virtual centre from the Sun in FRF at t = 0 with psi_0 = 0: T_L^C (a, 0, 0),
    // the first row of P = [e_a e_b e_a x e_b].
    let e = Vector3::new(0.5, 0.0, 3f64.sqrt() / 2.0);
    let ed = e.dot(&d);
    let second_order = -3.0 * params.mu / (2.0 * params.a.powi(4))
        * ((5.0 * ed * ed - d.norm_squared()) * e - 2.0 * ed * d);

    println!("dv_s = {dv_s:?}, |dv_s| = {:.4e} m/s^2", dv_s.norm());
    println!("second-order estimate = {second_order:?}");
    assert!(dv_s.norm() > 5e-7 && dv_s.norm() < 2e-6);
    let ratio = radius / params.a;
    let rel = (dv_s - second_order).norm() / second_order.norm();
    println!("relative difference {rel:.3e}, R/a = {ratio:.3e}");
    assert!(rel < 3.0 * ratio, "{rel:e} exceeds the third-order bound");
}
