//! Conservation in the absolute path (docs/model.md section 7) with no external
//! loads: gravity off (mu = 0), no thrust, no disturbances, only the
//! internal actuation (electrostatic F_E, M_E and the OA drive tau) and
//! the couplings. Then the total linear momentum is constant, and the
//! angular momentum about the Sun changes only by the integral of the OA
//! term that Assumption 3 drops (docs/model.md section 1), each up to the
//! integrator's tolerance and the rounding of the f64 loads; both bounds
//! are derived below, not fitted.
#![allow(
    clippy::expect_used,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_test_support as common;

use common::random::{Point, points};
use common::range;
use dfacs_core::absolute::{derivative, momenta, neglected_oa_torque, to_absolute, to_relative};
use dfacs_core::blocks;
use dfacs_core::double_double::DoubleDouble as Dd;
use dfacs_core::forces;
use dfacs_core::inputs::ConstantInputs;
use dfacs_core::integrate::{Adaptive, Method, OdeSystem, integrate_adaptive};
use dfacs_core::params::Params;
use dfacs_core::state::normalize_quaternions;
use dfacs_core::state::{Control, Disturbance, NW, NX, State};
use nalgebra::Vector3;
use proptest::prelude::*;

/// The absolute state and the integral of the neglected OA torque (IRF).
const N: usize = NX + 3;

struct Balance<'a> {
    params: &'a Params<f64>,
    inputs: ConstantInputs,
}

fn split(y: &[Dd; N]) -> [Dd; NX] {
    core::array::from_fn(|i| y[i])
}

impl OdeSystem<Dd, N> for Balance<'_> {
    fn derivative(&mut self, t: Dd, y: &[Dd; N]) -> [Dd; N] {
        let abs = split(y);
        let dx = derivative(t, &abs, self.params, &mut self.inputs);
        let torque = neglected_oa_torque(&abs, &dx, self.params);
        core::array::from_fn(|i| if i < NX { dx[i] } else { torque[i - NX] })
    }

    fn project(&self, y: &mut [Dd; N]) {
        let mut abs = split(y);
        normalize_quaternions(&mut abs);
        y[..NX].copy_from_slice(&abs);
    }
}

fn norm(v: &Vector3<Dd>) -> f64 {
    v.map(Dd::to_f64).norm()
}

/// The exaggerated point of `seed` (fast rates, full inertias, strong
/// couplings: every term of the balance matters), with gravity off and only
/// internal inputs. Near the operating point the dropped term is below
/// what the bound resolves, and the integration takes 1e5 steps.
fn free_point(seed: u64) -> Point {
    let mut pt = points(seed, 2).swap_remove(1);
    pt.params.mu = 0.0;
    // Galilean frame in which the spacecraft starts at rest: the orbital
    // terms of the angular momentum, and with them its integration error,
    // shrink from m_S |r_S| |v_S| ~ 1e15 to the test masses' ~ 1e10.
    let mut x = State::from_flat(&pt.x);
    x.v_s = [0.0; 3];
    pt.x = x.to_flat();
    // F_T, M_T (thrusters) are external; F_E, M_E, tau are internal.
    let mut u = Control::from_flat(&pt.u);
    u.f_t = [0.0; 3];
    u.m_t = [0.0; 3];
    pt.u = u.to_flat();
    pt.w = [0.0; NW];
    pt
}

/// Sum of |F_I| over the test masses at the absolute state `abs`.
fn internal_force(t: Dd, abs: &[Dd; NX], pt: &Point) -> f64 {
    let rel = to_relative(t, abs, &pt.params).map(Dd::to_f64);
    let (x, u, w) = (
        State::from_flat(&rel),
        Control::from_flat(&pt.u),
        Disturbance::from_flat(&[0.0; NW]),
    );
    let loads = forces::loads(&x, &u, &w, &pt.params);
    loads.assemblies.iter().map(|a| a.f_i.norm()).sum()
}

/// Sum of the magnitudes of the terms of the angular momentum (what its
/// relative integration error is measured against) and of the linear one.
fn scales(abs: &[Dd; NX], p: &Params<f64>) -> (f64, f64) {
    let x = State::from_flat(&abs.map(Dd::to_f64));
    let v3 = |v: [f64; 3]| Vector3::from(v).norm();
    let m3 = |m: &[[f64; 3]; 3]| m.iter().flatten().map(|e| e * e).sum::<f64>().sqrt();
    let mut angular = p.m_s * v3(x.r_s) * v3(x.v_s) + m3(&p.j_s) * v3(x.w_s);
    let mut linear = p.m_s * v3(x.v_s);
    for ((tm, oa), a) in x.tm.iter().zip(&x.oa).zip(&p.assemblies) {
        angular += p.m_m * v3(tm.r_m) * v3(tm.v_m) + m3(&p.j_m) * v3(tm.w_m);
        angular += m3(&a.j_oa) * (v3(x.w_s) + oa.dzeta.abs());
        linear += p.m_m * v3(tm.v_m);
    }
    (angular, linear)
}

const SPAN: f64 = 2.0;
/// Below about 1e-18 the error estimates would see the f64 rounding of the
/// loads, not the truncation.
const RTOL: f64 = 1e-20;

fn check(seed: u64) -> Result<(), TestCaseError> {
    let pt = free_point(seed);
    let t0 = Dd::from_f64(pt.t);
    let abs0 = to_absolute(t0, &pt.x.map(Dd::from_f64), &pt.params);
    let mut y0 = [Dd::from_f64(0.0); N];
    y0[..NX].copy_from_slice(&abs0);
    // atol: RTOL of the size each block has or reaches within the span
    // (|x| or |dx/dt| SPAN), so that every entry's error per step is at most
    // sqrt(N) RTOL (|x| + that size) (error norm <= 1). The integral of the
    // torque is measured against the angular momentum's scale.
    let dx0 = derivative(
        t0,
        &abs0,
        &pt.params,
        &mut ConstantInputs { u: pt.u, w: pt.w },
    );
    let mut atol = [RTOL * scales(&abs0, &pt.params).0; N];
    for b in &blocks::X {
        let size = range(b)
            .map(|i| abs0[i].to_f64().abs().max(dx0[i].to_f64().abs() * SPAN))
            .fold(0.0, f64::max);
        atol[range(b)].fill(RTOL * size);
    }
    let settings = Adaptive::new(RTOL, atol);
    let mut system = Balance {
        params: &pt.params,
        inputs: ConstantInputs { u: pt.u, w: pt.w },
    };
    let outputs: Vec<Dd> = (0..=4)
        .map(|k| t0 + Dd::from_f64(SPAN * f64::from(k) / 4.0))
        .collect();
    let start = momenta(&abs0, &pt.params);
    let (mut force, mut scale) = (0.0_f64, scales(&abs0, &pt.params));
    let mut rows = Vec::new();
    let (_, stats) = integrate_adaptive(
        &mut system,
        Method::Dop853,
        &settings,
        t0,
        y0,
        t0 + Dd::from_f64(SPAN),
        &outputs,
        |t, y| {
            let abs = split(y);
            force = force.max(internal_force(t, &abs, &pt));
            let s = scales(&abs, &pt.params);
            scale = (scale.0.max(s.0), scale.1.max(s.1));
            rows.push((
                t,
                momenta(&abs, &pt.params),
                Vector3::new(y[NX], y[NX + 1], y[NX + 2]),
            ));
        },
    )
    .map_err(|e| TestCaseError::fail(format!("integration: {e}")))?;

    // Integration: each accepted step errs by at most sqrt(N) RTOL (|x| +
    // block size) per entry, i.e. 2 sqrt(N) RTOL relative to the block;
    // accumulated over the steps without amplification (a few rotations at
    // most), a product's relative error adds its factors'. Rounding: the
    // loads are f64, formed from the f64 relative state, so each pair of
    // internal forces cancels to within 8 eps |F_I| (a rotation of F_I by
    // T_O^S in f64 and the sums over both test masses, gamma_n = n eps);
    // about the Sun that residual has the lever |r_S|. Double-double
    // rounding (1e-32) is far below both.
    #[allow(clippy::cast_precision_loss)]
    let steps = stats.accepted as f64;
    let integration = 2.0 * 2.0 * steps * (N as f64).sqrt() * RTOL;
    let r_s = norm(&Vector3::new(abs0[0], abs0[1], abs0[2]));
    let cancel = 8.0 * f64::EPSILON * force * SPAN;
    let bound_linear = integration * scale.1 + cancel + 1e-30 * scale.1 * steps;
    let bound_angular = integration * scale.0 + cancel * r_s;

    let (mut worst_p, mut worst_l) = (0.0_f64, 0.0_f64);
    for (t, m, dropped) in &rows {
        let dp = norm(&(m.linear - start.linear));
        let dl = norm(&(m.angular - start.angular - dropped));
        (worst_p, worst_l) = (worst_p.max(dp), worst_l.max(dl));
        let at = (*t - t0).to_f64();
        prop_assert!(
            dp <= bound_linear,
            "{:?}: linear momentum drift {dp:e} > {bound_linear:e} at +{at} s",
            pt.regime
        );
        prop_assert!(
            dl <= bound_angular,
            "{:?}: angular momentum off its balance by {dl:e} > {bound_angular:e} at +{at} s \
             (dropped term {:e})",
            pt.regime,
            norm(dropped)
        );
    }
    // The drift is real, far above the bound, and it is the dropped term.
    // A point whose OA barely moves drops too little for the balance to
    // tell the term from none: it tests nothing and is replaced.
    let (_, last, dropped) = rows.last().expect("outputs");
    {
        let drift = norm(&(last.angular - start.angular));
        prop_assume!(
            norm(dropped) > 1e3 * bound_angular,
            "the dropped term is within 1e3 of the bound"
        );
        prop_assert!(
            drift > 1e3 * bound_angular,
            "drift {drift:e} not above the bound {bound_angular:e}"
        );
        println!(
            "seed {seed}: L drift {drift:.3e} = dropped {:.3e} + {worst_l:.1e} (bound {bound_angular:.1e}); \
             P drift {worst_p:.1e} (bound {bound_linear:.1e}); {steps} steps",
            norm(dropped)
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn momenta_are_conserved_up_to_the_dropped_oa_term(seed in any::<u64>()) {
        check(seed)?;
    }
}
