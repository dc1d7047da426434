//! The absolute path against the relative model without integrating: the
//! transforms round-trip, and the relative right-hand side equals the time
//! derivative of the transformed absolute flow (the instantaneous residual
//! that the paper only infers from propagation).

use dfacs_test_support as common;

use common::NB;
use common::dual::Dual;
use common::random::{Regime, points};
use common::{block_scaled_errors, round_trip_error};
use dfacs_core::Real;
use dfacs_core::absolute::{derivative, to_absolute, to_relative};
use dfacs_core::blocks;
use dfacs_core::double_double::DoubleDouble;
use dfacs_core::inputs::ConstantInputs;
use dfacs_core::model::Model;
use dfacs_core::state::NX;

/// d/dt to_relative(t, X(t)) along dX/dt = F(X): the exact directional
/// derivative of the transform along (1, F), by dual numbers over `T`.
fn relative_rate<T: Real>(
    t: T,
    abs: &[T; NX],
    rate: &[T; NX],
    p: &dfacs_core::params::Params<f64>,
) -> [f64; NX] {
    let abs_dual: [Dual<T>; NX] = core::array::from_fn(|i| Dual::new(abs[i], rate[i]));
    let rel = to_relative(Dual::new(t, T::one()), &abs_dual, p);
    rel.map(|d| d.eps.to_f64())
}

/// Per block, the worst block-scaled residual of the relative model over points.
fn residuals<T: Real>(regime: Regime, count: usize) -> [(f64, usize); NB] {
    let mut worst = [(0.0, 0); NB];
    for pt in points(0x0ab5, 2 * count)
        .into_iter()
        .filter(|pt| pt.regime == regime)
    {
        let t = T::from_f64(pt.t);
        let x = pt.x.map(T::from_f64);
        let abs = to_absolute(t, &x, &pt.params);
        let mut inputs = ConstantInputs { u: pt.u, w: pt.w };
        let rate = derivative(t, &abs, &pt.params, &mut inputs);
        let from_absolute = relative_rate(t, &abs, &rate, &pt.params);
        let relative = Model::Generated.rhs(pt.t, &pt.x, &pt.u, &pt.w, &pt.params);
        for (slot, e) in worst
            .iter_mut()
            .zip(block_scaled_errors(&relative, &from_absolute))
        {
            if e.0 > slot.0 {
                *slot = e;
            }
        }
    }
    worst
}

fn print_residuals(label: &str, worst: &[(f64, usize); NB]) {
    println!("{label}: worst block-scaled residual per block");
    for (b, (e, i)) in blocks::X.iter().zip(worst) {
        println!("  {:<7} {e:.2e} (x[{i}])", b.name);
    }
}

#[test]
fn round_trip_in_double_double_is_exact_to_its_precision() {
    // Relative to absolute to relative: every block back to within
    // double-double's resolution of what it passes through (the TM offsets
    // carry heliocentric positions of 1.5e11 m, resolved to ~1e-21 m).
    for pt in points(0x0002, 40) {
        let t = DoubleDouble::from_f64(pt.t);
        let x = pt.x.map(DoubleDouble::from_f64);
        let abs = to_absolute(t, &x, &pt.params);
        let back = to_relative(t, &abs, &pt.params);
        let (e, block) = round_trip_error(&back, &x, &abs, &x);
        assert!(
            e <= 1.0,
            "{block}: {e:e} of its bound ({:?} point)",
            pt.regime
        );
    }
}

/// How far the generated f64 right-hand side may sit from the exact rate
/// of the absolute flow, per block, relative to the block: the f64 rounding
/// of the relative model. In v_s the tidal and frame terms cancel by up to
/// about 86:1 (7e-14 seen); elsewhere a few ulps of the largest terms, up to
/// 1.5e-14 in the exaggerated regime's OA rates. A wrong term in any block
/// shows at 1e-6 or more.
fn residual_bound(block: &dfacs_core::blocks::Block) -> f64 {
    if block.name == "v_s" { 5e-13 } else { 1e-13 }
}

#[test]
fn relative_model_is_the_derivative_of_the_absolute_flow() {
    for regime in [Regime::Realistic, Regime::Exaggerated] {
        let worst = residuals::<DoubleDouble>(regime, 50);
        print_residuals(&format!("double-double, {regime:?}"), &worst);
        for (b, (e, i)) in blocks::X.iter().zip(&worst) {
            assert!(
                *e <= residual_bound(b),
                "{}: x[{i}] residual {e:e} of its block, bound {:e}",
                b.name,
                residual_bound(b)
            );
        }
    }
}
