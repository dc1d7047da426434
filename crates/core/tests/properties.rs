//! Property tests (proptest) over random evaluation points (seeds into the
//! generator of `common::random`, realistic and exaggerated regimes): the
//! relative/absolute transforms invert each other, the integrators keep the
//! quaternions unit at every output, and every directional derivative of f
//! equals the generated Jacobians applied to the direction.

use dfacs_test_support as common;

use common::random::{Point, points};
use common::round_trip_error;
use common::{default_atols, range};
use dfacs_core::absolute::{to_absolute, to_relative};
use dfacs_core::blocks::{self, Kind};
use dfacs_core::double_double::DoubleDouble;
use dfacs_core::inputs::ConstantInputs;
use dfacs_core::integrate::{Adaptive, Method, integrate_adaptive, integrate_rk4};
use dfacs_core::model::Model;
use dfacs_core::plant::Plant;
use dfacs_core::reference;
use dfacs_core::state::{NU, NW, NX};

use nalgebra::SVector;
use num_dual::Dual64;
use proptest::prelude::*;

/// The point of `seed`: realistic for even seeds, exaggerated for odd ones.
fn point(seed: u64) -> Point {
    points(seed / 2, 2).swap_remove((seed % 2) as usize)
}

fn quaternion_norm_errors(x: &[f64; NX]) -> f64 {
    blocks::X
        .iter()
        .filter(|b| b.kind == Kind::Quaternion)
        .map(|b| (x[range(b)].iter().map(|v| v * v).sum::<f64>().sqrt() - 1.0).abs())
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Relative -> absolute -> relative and absolute -> relative -> absolute
    /// in double-double: every block back to within double-double's
    /// resolution of the quantities it passes through (`DD_ROUND_TRIP`).
    #[test]
    fn transforms_invert_each_other(seed in any::<u64>()) {
        let pt = point(seed);
        let t = DoubleDouble::from_f64(pt.t);
        let x = pt.x.map(DoubleDouble::from_f64);
        let abs = to_absolute(t, &x, &pt.params);
        let back = to_relative(t, &abs, &pt.params);
        let (e, block) = round_trip_error(&back, &x, &abs, &x);
        prop_assert!(e <= 1.0, "relative round trip: {block} off by {e:e} of its bound");
        let again = to_absolute(t, &back, &pt.params);
        let (e, block) = round_trip_error(&again, &abs, &abs, &x);
        prop_assert!(e <= 1.0, "absolute round trip: {block} off by {e:e} of its bound");
    }

    /// Each integrator, over 20 outputs of the generated model, returns unit
    /// quaternions to a few ulps at every output (dense output included).
    #[test]
    fn integrators_keep_quaternions_unit(seed in any::<u64>()) {
        let pt = point(seed);
        let mut system = Plant::new(&pt.params, ConstantInputs { u: pt.u, w: pt.w });
        let outputs: Vec<f64> = (0..=20).map(|k| pt.t + 0.5 * f64::from(k)).collect();
        let end = pt.t + 10.0;
        let mut worst = 0.0_f64;
        integrate_rk4(&mut system, pt.t, pt.x, end, 0.5, |_, x| {
            worst = worst.max(quaternion_norm_errors(x));
        })
        .map_err(|e| TestCaseError::fail(format!("rk4: {e}")))?;
        let settings = Adaptive::new(1e-10, default_atols());
        for method in [Method::DormandPrince5, Method::Dop853] {
            let mut seen = 0;
            integrate_adaptive(&mut system, method, &settings, pt.t, pt.x, end, &outputs, |_, x| {
                seen += 1;
                worst = worst.max(quaternion_norm_errors(x));
            })
            .map_err(|e| TestCaseError::fail(format!("{method:?}: {e}")))?;
            prop_assert_eq!(seen, outputs.len());
        }
        prop_assert!(worst <= 4.0 * f64::EPSILON, "|q| - 1 = {worst:e}");
    }

    /// J_x v_x + J_u v_u + J_w v_w of the generated Jacobians against the
    /// exact derivative of the reference f along (v_x, v_u, v_w), by dual
    /// numbers; once along a random dense direction and once along a single
    /// random column. Per row, the error is measured against the sum of the
    /// magnitudes of the row's terms (plus 1e-12 of the largest in the
    /// block), with the entry-wise bound of `generated_model.rs`.
    #[test]
    fn jacobians_are_directional_derivatives(
        seed in any::<u64>(),
        column in 0..NX + NU + NW,
        dense in proptest::collection::vec(-1.0..1.0, NX + NU + NW),
    ) {
        let pt = point(seed);
        let jac = Model::Generated.jacobians(pt.t, &pt.x, &pt.u, &pt.w, &pt.params);
        let single: Vec<f64> = (0..NX + NU + NW).map(|k| f64::from(u8::from(k == column))).collect();
        for direction in [dense, single] {
            let (vx, rest) = direction.split_at(NX);
            let (vu, vw) = rest.split_at(NU);
            let vx = SVector::<f64, NX>::from_column_slice(vx);
            let vu = SVector::<f64, NU>::from_column_slice(vu);
            let vw = SVector::<f64, NW>::from_column_slice(vw);
            let lift = |a: &[f64], v: &[f64]| -> Vec<Dual64> {
                a.iter().zip(v).map(|(a, v)| Dual64::new(*a, *v)).collect()
            };
            let derivative = SVector::<f64, NX>::from(reference::rhs(
                Dual64::from(pt.t),
                &lift(&pt.x, vx.as_slice()).try_into().map_err(|_| TestCaseError::fail("x"))?,
                &lift(&pt.u, vu.as_slice()).try_into().map_err(|_| TestCaseError::fail("u"))?,
                &lift(&pt.w, vw.as_slice()).try_into().map_err(|_| TestCaseError::fail("w"))?,
                &pt.params,
            )
            .map(|d| d.eps));
            let applied = jac.x * vx + jac.u * vu + jac.w * vw;
            let magnitude = jac.x.abs() * vx.abs() + jac.u.abs() * vu.abs() + jac.w.abs() * vw.abs();
            for block in &blocks::X {
                let rows = range(block);
                let block_max = rows.clone().map(|r| magnitude[r]).fold(0.0, f64::max);
                for r in rows {
                    let scale = magnitude[r] + 1e-12 * block_max;
                    let diff = (applied[r] - derivative[r]).abs();
                    prop_assert!(
                        diff <= 1e-10 * scale || diff == 0.0,
                        "{:?} point, row {r} ({}): J v = {:e}, f' v = {:e}",
                        pt.regime, block.name, applied[r], derivative[r]
                    );
                }
            }
        }
    }
}
