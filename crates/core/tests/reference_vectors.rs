//! The reference model against the independent 50-digit test vectors, its
//! dual-number Jacobians against central differences, and the Taiji default.
#![allow(clippy::panic, reason = "a test fails by panicking, with what broke")]

use dfacs_test_support as common;

use common::finite_difference::{ROUNDING, central_differences, compare};
use common::{block_scaled_errors, load_vectors, max_block_scaled_error, range};
use dfacs_core::blocks;
use dfacs_core::jacobian::reference_jacobians;
use dfacs_core::params::Params;
use dfacs_core::reference::rhs;
use dfacs_core::state::{NU, NW, NX, nominal as nominal_state};
use nalgebra::SVector;
use num_dual::DualSVec64;

/// The f64 reference on flat arrays.
fn rhs_f64(t: f64, x: &[f64; NX], u: &[f64; NU], w: &[f64; NW], p: &Params<f64>) -> [f64; NX] {
    rhs(t, x, u, w, p)
}

/// Block-scaled tolerance of the f64 reference against the exact vectors.
const TOLERANCE: f64 = 1e-12;

#[test]
fn reference_matches_every_vector() {
    let vectors = load_vectors();
    assert_eq!(vectors.len(), 22);
    let mut worst = 0.0_f64;
    for (k, v) in vectors.iter().enumerate() {
        let got = rhs_f64(v.t, &v.x, &v.u, &v.w, &v.params);
        let (e, block, i) = max_block_scaled_error(&got, &v.xdot);
        // Also the worst block other than v_s: in v_s the tidal and frame
        // terms cancel by up to ~100:1, which amplifies f64 rounding.
        let (others, other) = blocks::X
            .iter()
            .zip(block_scaled_errors(&got, &v.xdot))
            .filter(|(b, _)| b.name != "v_s")
            .map(|(b, (e, _))| (e, b.name))
            .fold((0.0, ""), |m, c| if c.0 > m.0 { c } else { m });
        println!(
            "vector {k:2} {:<48} worst {e:.2e} in {block:<6} (x[{i}]: got {:.17e}, want {:.17e}); \
             others <= {others:.2e} ({other})",
            v.label, got[i], v.xdot[i]
        );
        worst = worst.max(e);
    }
    println!("worst over all vectors: {worst:.3e}");
    assert!(worst <= TOLERANCE, "worst block-scaled error {worst:e}");
}

#[test]
fn taiji_default_vectors_use_params_taiji_exactly() {
    let vectors = load_vectors();
    let taiji = Params::taiji().to_flat().map(f64::to_bits);
    let defaults: Vec<_> = vectors
        .iter()
        .filter(|v| v.label.starts_with("taiji default"))
        .collect();
    assert_eq!(defaults.len(), 2);
    for v in &defaults {
        assert_eq!(v.params.to_flat().map(f64::to_bits), taiji, "{}", v.label);
    }
    // The first is the nominal operating point of docs/model.md section 8.
    let nominal = defaults
        .iter()
        .find(|v| v.label.contains("nominal operating point"));
    let Some(nominal) = nominal else {
        panic!("no nominal taiji vector");
    };
    let x = nominal_state(&Params::taiji()).to_flat();
    assert_eq!(x.map(f64::to_bits), nominal.x.map(f64::to_bits));
    assert_eq!(nominal.t, 0.0);
    assert!(nominal.u.iter().chain(&nominal.w).all(|&v| v == 0.0));
}

#[test]
fn dual_jacobians_match_central_differences() {
    let vectors = load_vectors();
    let picks = [
        "taiji default, realistic",
        "exaggerated, couplings",
        "large zeta",
    ];
    for pick in picks {
        let Some(v) = vectors.iter().find(|v| v.label.contains(pick)) else {
            panic!("no vector labelled {pick}");
        };
        let (t, p) = (v.t, &v.params);
        let (x, u, w) = (SVector::from(v.x), SVector::from(v.u), SVector::from(v.w));
        let f = SVector::from(rhs_f64(t, &v.x, &v.u, &v.w, p));
        let ref_rhs = |x: &SVector<f64, NX>, u: &SVector<f64, NU>, w: &SVector<f64, NW>| {
            SVector::from(rhs_f64(t, &(*x).into(), &(*u).into(), &(*w).into(), p))
        };
        let jac = reference_jacobians(t, &v.x, &v.u, &v.w, p);
        println!("{}", v.label);
        let (fd, h) = central_differences(&x, |x| ref_rhs(x, &u, &w));
        let ex = compare(&jac.x, &fd, &f, &h, "df/dx");
        let (fd, h) = central_differences(&u, |u| ref_rhs(&x, u, &w));
        let eu = compare(&jac.u, &fd, &f, &h, "df/du");
        let (fd, h) = central_differences(&w, |w| ref_rhs(&x, &u, w));
        let ew = compare(&jac.w, &fd, &f, &h, "df/dw");
        assert!(ex <= 1.0 && eu <= 1.0 && ew <= 1.0, "{}", v.label);
    }
}

#[test]
fn dual_evaluation_has_the_f64_value() {
    // The real parts of a dual evaluation are f, up to num-dual's own
    // rounding (it divides by multiplying with the reciprocal).
    for v in &load_vectors() {
        let (t, p) = (v.t, &v.params);
        let lift = |s: &[f64; NU]| s.map(DualSVec64::<NX>::from_re);
        let (f, _) = num_dual::jacobian(
            |x: SVector<DualSVec64<NX>, NX>| {
                SVector::from(rhs(
                    DualSVec64::from_re(t),
                    &x.into(),
                    &lift(&v.u),
                    &lift(&v.w),
                    p,
                ))
            },
            &SVector::from(v.x),
        );
        let want = rhs_f64(t, &v.x, &v.u, &v.w, p);
        let (e, block, _) = max_block_scaled_error(&f.into(), &want);
        assert!(e <= 1e-13, "{}: {e:e} in {block}", v.label);
    }
}

#[test]
fn f_is_affine_in_the_inputs() {
    // f(x, u, w) - f(x, 0, 0) = df/du u + df/dw w holds exactly for an
    // affine f, so this checks the input Jacobians without a step size.
    for v in &load_vectors() {
        let (t, p) = (v.t, &v.params);
        let jac = reference_jacobians(t, &v.x, &v.u, &v.w, p);
        let f = SVector::from(rhs_f64(t, &v.x, &v.u, &v.w, p));
        let f0 = SVector::from(rhs_f64(t, &v.x, &[0.0; NU], &[0.0; NW], p));
        let linear = jac.u * SVector::from(v.u) + jac.w * SVector::from(v.w);
        for b in &blocks::X {
            let max = |s: &SVector<f64, NX>| range(b).map(|i| s[i].abs()).fold(0.0, f64::max);
            // The difference of two f's carries their rounding, ~1e-16 of
            // their largest terms.
            let allowed = 1e-12 * max(&linear) + ROUNDING * max(&f).max(max(&f0)) + 1e-300;
            let err = max(&(f - f0 - linear));
            assert!(
                err <= allowed,
                "{} {}: {err:e} > {allowed:e}",
                v.label,
                b.name
            );
        }
    }
}

#[test]
fn nominal_state_is_the_operating_point() {
    let p = Params::taiji();
    let x = nominal_state(&p);
    assert_eq!(x.r_s, [1732050807.5688772, 0.0, 0.0]);
    assert_eq!(x.q_s, [0.0, 0.0, 1.0, 0.0]);
    // Every other entry zero but the test masses' aligned quaternions.
    let flat = x.to_flat();
    let index = dfacs_core::layout::index::x::R_S;
    let ones = [
        dfacs_core::layout::index::x::Q_S + 2,
        dfacs_core::layout::index::x::Q_M1,
        dfacs_core::layout::index::x::Q_M2,
    ];
    for (i, v) in flat.iter().enumerate().filter(|(i, _)| *i != index) {
        let want = if ones.contains(&i) { 1.0 } else { 0.0 };
        assert_eq!(*v, want, "x[{i}]");
    }
}
